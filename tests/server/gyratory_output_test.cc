// The gyratory outputs of gyrocomp-sim: the CSV tables read back to the
// result's numbers, the progress printer does not flood, and the summary
// says what a person looks for.
#include "csv_reader.h"
#include "gyratory_output.h"
#include "io/result_csv.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

namespace gyrocomp::server {
namespace {

using ::testing::ContainsRegex;
using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::Not;

using testing::Csv;
using testing::Number;
using testing::ParseCsv;

v1::GyratoryResult SomeResult() {
  v1::GyratoryResult r;
  r.set_status(v1::GyratoryResult::SUCCEEDED);
  r.set_stop_reason("duration");
  for (int k = 0; k < 3; ++k) {
    v1::CompactionSample* s = r.add_samples();
    s->set_t(0.01 * k);
    s->set_t_hat(0.99 * k);
    s->set_t_tilde(1.1 * k);
    s->set_gyrations(0.005 * k);
    s->set_height(0.03 - 1e-5 * k);
    s->set_solid_fraction(0.58 + 0.001 / 3.0 * k);  // not short in decimal
    s->set_visco_plastic_solid_fraction(0.578 + 0.001 * k);
    s->set_pressure(1e5 + 10.0 * k);
    s->set_pressure_rms(1e3);
    s->set_coordination(4.5);
    s->set_kinetic_energy(1e-6);
    s->set_max_overlap_ratio(0.004);
    s->set_core_solid_fraction(0.6 + 0.001 / 7.0 * k);
  }
  for (int k = 0; k < 2; ++k) {
    v1::GyrationRow* g = r.add_gyrations();
    g->set_gyration(k);
    g->set_t(2.0 * k);
    g->set_height(0.03 - 1e-4 * k);
    g->set_solid_fraction(0.58 + 0.01 * k);
    g->set_air_voids_percent(100.0 * (1.0 - g->solid_fraction()));
  }
  return r;
}

TEST(CurveCsvTest, HasTheDocumentedColumnsAndReadsBackExactly) {
  const v1::GyratoryResult result = SomeResult();
  const auto rows = ParseCsv(result_csv::CurveCsv(result));
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_THAT(rows[0],
              ElementsAre("t_s", "t_hat", "t_tilde", "gyrations", "height_mm", "solid_fraction",
                          "visco_plastic_solid_fraction", "pressure_kpa", "pressure_rms_kpa",
                          "coordination", "kinetic_energy_j", "max_overlap_ratio",
                          "core_solid_fraction"));
  for (int k = 0; k < 3; ++k) {
    const auto& row = rows[static_cast<std::size_t>(k) + 1];
    const v1::CompactionSample& s = result.samples(k);
    ASSERT_EQ(row.size(), 13u);
    EXPECT_EQ(Number(row[0]), s.t());
    EXPECT_EQ(Number(row[1]), s.t_hat());
    EXPECT_EQ(Number(row[2]), s.t_tilde());
    EXPECT_EQ(Number(row[3]), s.gyrations());
    EXPECT_EQ(Number(row[4]), s.height() * 1e3);
    EXPECT_EQ(Number(row[5]), s.solid_fraction());  // exactly, not to a few digits
    EXPECT_EQ(Number(row[6]), s.visco_plastic_solid_fraction());
    EXPECT_EQ(Number(row[7]), s.pressure() * 1e-3);
    EXPECT_EQ(Number(row[8]), s.pressure_rms() * 1e-3);
    EXPECT_EQ(Number(row[9]), s.coordination());
    EXPECT_EQ(Number(row[10]), s.kinetic_energy());
    EXPECT_EQ(Number(row[11]), s.max_overlap_ratio());
    EXPECT_EQ(Number(row[12]), s.core_solid_fraction());
  }
}

TEST(CurveCsvTest, AnUnanalysedSampleHasAnEmptyViscoPlasticCell) {
  v1::GyratoryResult result = SomeResult();
  result.mutable_samples(1)->clear_visco_plastic_solid_fraction();
  const auto rows = ParseCsv(result_csv::CurveCsv(result));
  EXPECT_EQ(rows[2][6], "");
  EXPECT_EQ(rows[2].size(), 13u);
}

TEST(CurveCsvTest, ASampleWithoutACoreHasAnEmptyCoreCell) {
  v1::GyratoryResult result = SomeResult();
  result.mutable_samples(1)->clear_core_solid_fraction();
  const auto rows = ParseCsv(result_csv::CurveCsv(result));
  EXPECT_EQ(rows[2][12], "");
  EXPECT_NE(rows[1][12], "");
}

TEST(GyrationsCsvTest, HasTheDocumentedColumns) {
  const v1::GyratoryResult result = SomeResult();
  const auto rows = ParseCsv(result_csv::GyrationsCsv(result));
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_THAT(rows[0],
              ElementsAre("gyration", "t_s", "height_mm", "solid_fraction", "air_voids_percent"));
  EXPECT_EQ(rows[2][0], "1");
  EXPECT_EQ(Number(rows[2][1]), result.gyrations(1).t());
  EXPECT_EQ(Number(rows[2][2]), result.gyrations(1).height() * 1e3);
  EXPECT_EQ(Number(rows[2][3]), result.gyrations(1).solid_fraction());
  EXPECT_EQ(Number(rows[2][4]), result.gyrations(1).air_voids_percent());
}

TEST(FractionDoneTest, FollowsTheCriterionThatIsSet) {
  core::GyratorySpec spec;
  core::CompactionSample sample;
  sample.time = 0.5;
  sample.gyrations = 0.25;
  sample.solid_fraction = 0.60;
  spec.duration = 2.0;
  EXPECT_DOUBLE_EQ(FractionDone(spec, sample, 0.58), 0.25);
  spec.duration = 0.0;
  spec.gyrations = 0.5;
  EXPECT_DOUBLE_EQ(FractionDone(spec, sample, 0.58), 0.5);
  spec.gyrations = 0.0;
  spec.target_solid_fraction = 0.62;
  EXPECT_DOUBLE_EQ(FractionDone(spec, sample, 0.58), 0.5);
}

TEST(FractionDoneTest, TheNearestCriterionWinsAndTheFractionIsClamped) {
  core::GyratorySpec spec;
  spec.duration = 10.0;
  spec.gyrations = 1.0;
  core::CompactionSample sample;
  sample.time = 1.0;
  sample.gyrations = 0.5;
  EXPECT_DOUBLE_EQ(FractionDone(spec, sample, 0.5), 0.5);
  sample.gyrations = 3.0;
  EXPECT_DOUBLE_EQ(FractionDone(spec, sample, 0.5), 1.0);
  // Already denser than the target at the start.
  spec = core::GyratorySpec();
  spec.target_solid_fraction = 0.55;
  sample.solid_fraction = 0.6;
  EXPECT_DOUBLE_EQ(FractionDone(spec, sample, 0.6), 1.0);
}

TEST(ProgressPrinterTest, PrintsASampleAtMostOncePerInterval) {
  core::GyratorySpec spec;
  spec.duration = 1.0;
  double now = 100.0;
  std::ostringstream out;
  ProgressPrinter printer(
      spec, out, [&] { return now; }, 1.0);
  const core::GyratoryHooks hooks = printer.Hooks();
  core::CompactionSample sample;
  sample.solid_fraction = 0.58;
  sample.pressure = 99.5e3;
  // 50 samples in 0.5 s of wall time: nothing yet.
  for (int k = 0; k < 50; ++k) {
    now += 0.01;
    sample.time = 0.01 * k;
    hooks.on_sample(sample);
  }
  EXPECT_EQ(out.str(), "");
  // 0.6 s more: one line, for the sample that crossed the second.
  for (int k = 50; k < 110; ++k) {
    now += 0.01;
    sample.time = 0.01 * k;
    sample.gyrations = 0.5 * sample.time;
    hooks.on_sample(sample);
  }
  const std::string text = out.str();
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 1) << text;
  EXPECT_THAT(text, HasSubstr("phi 0.5800"));
  EXPECT_THAT(text, HasSubstr("99.5 kPa"));
  EXPECT_THAT(text, HasSubstr("% done"));
  EXPECT_THAT(text, HasSubstr("gyrations"));
}

TEST(ProgressPrinterTest, PrintsEveryStage) {
  core::GyratorySpec spec;
  std::ostringstream out;
  ProgressPrinter printer(spec, out, [] { return 0.0; });
  printer.Hooks().on_stage({"fill", 0.0, 0.25, 0.0, 0.1, ""});
  printer.Hooks().on_stage({"settle", 0.4, 0.57, 1e-9, 3.5, "kinetic energy below 1e-06 N m g d"});
  printer.Hooks().on_stage({"tilt", 0.42, 0.575, 1e-9, 0.2, ""});
  const std::string text = out.str();
  EXPECT_THAT(text, HasSubstr("stage settle done"));
  EXPECT_THAT(text, HasSubstr("(kinetic energy below 1e-06 N m g d)"));
  EXPECT_THAT(text, HasSubstr("stage tilt done"));
  // The stretches without samples are announced.
  EXPECT_THAT(text, HasSubstr("settling under gravity (at most 3 s simulated"));
  EXPECT_THAT(text, HasSubstr("loading to 100 kPa and gyrating at 30 rpm"));
  EXPECT_THAT(text, Not(HasSubstr("()")));
}

TEST(SummaryTest, NamesTheStopTheFitsTheTimeScalesAndTheCorrection) {
  v1::GyratoryResult result = SomeResult();
  v1::CompactionFits* fits = result.mutable_fits();
  for (const char* law : {"mehta", "knight", "stretched_exponential", "log_linear"}) {
    v1::CompactionFit* f = fits->add_laws();
    f->set_law(law);
    f->set_converged(std::string(law) != "log_linear");
    f->set_r_squared(0.987654);
  }
  fits->mutable_laws(3)->set_message("too few points");
  fits->set_best("knight");
  result.mutable_time_scales()->set_shear_time(36.5);
  result.mutable_elastic()->set_delta_phi(1.5e-3);
  const std::string text = Summary(result);
  EXPECT_THAT(text, HasSubstr("stopped: duration"));
  EXPECT_THAT(text, HasSubstr("final phi = 0.5807"));
  EXPECT_THAT(text, HasSubstr("stretched_exponential"));
  EXPECT_THAT(text, HasSubstr("R^2 = 0.98765"));
  EXPECT_THAT(text, HasSubstr("failed: too few points"));
  // The fit that found no solution shows no R^2 (0 here, as older results
  // stored it; NaN now).
  EXPECT_THAT(text, ContainsRegex("log_linear +R\\^2 = - +failed"));
  EXPECT_THAT(text, ContainsRegex("knight +R\\^2 = 0.98765 +identified"));
  EXPECT_THAT(text, HasSubstr("best law: knight"));
  EXPECT_THAT(text, HasSubstr("tau_s = 36.5 s"));
  EXPECT_THAT(text, HasSubstr("tau_v"));
  EXPECT_THAT(text, HasSubstr("tau_i"));
  EXPECT_THAT(text, HasSubstr("I_v"));
  EXPECT_THAT(text, HasSubstr("delta_phi_e = 0.0015"));
}

}  // namespace
}  // namespace gyrocomp::server
