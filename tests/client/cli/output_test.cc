// What gyrocomp prints: the progress line (terminal and log forms, ETA from
// the injected clock), tables, one-line errors and the exit-code mapping,
// the fits table.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <limits>
#include <sstream>

#include "errors.h"
#include "fits_table.h"
#include "format.h"
#include "progress_bar.h"
#include "io/result_csv.h"
#include "table.h"

namespace gyrocomp::cli {
namespace {

using ::testing::ContainsRegex;
using ::testing::HasSubstr;
using ::testing::Not;
using ::testing::StartsWith;

TEST(ProgressBar, OffATerminalItPrintsOneLinePerTenthOfTheRun) {
  std::ostringstream out;
  double now = 0;
  ProgressBar bar(out, /*terminal=*/false, [&now] { return now; });
  for (int i = 0; i <= 100; ++i) {
    now = i * 0.1;
    bar.Update({i / 100.0, 0.5 + i * 1e-3, i * 0.01, i * 1e-3});
  }
  bar.Finish();
  const std::string text = out.str();
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 11) << text;
  EXPECT_THAT(text, Not(HasSubstr("\r")));
  EXPECT_THAT(text, HasSubstr("100%  phi 0.6000  gyr 1.00"));
}

TEST(ProgressBar, OnATerminalItRedrawsOneLineAndEndsIt) {
  std::ostringstream out;
  double now = 0;
  ProgressBar bar(out, /*terminal=*/true, [&now] { return now; });
  bar.Update({0.0, 0.5, 0, 0});
  now = 1;
  bar.Update({0.5, 0.55, 0.5, 0.01});
  bar.Finish();
  const std::string text = out.str();
  EXPECT_THAT(text, HasSubstr("\r"));
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 1);
  EXPECT_THAT(text, HasSubstr(" 50%  phi 0.5500"));
}

TEST(ProgressBar, TheEtaComesFromTheWallClockRate) {
  std::ostringstream out;
  double now = 10;
  ProgressBar bar(out, /*terminal=*/false, [&now] { return now; });
  bar.Update({0.2, 0.5, 0, 0});
  EXPECT_THAT(bar.Line({0.2, 0.5, 0, 0}), HasSubstr("ETA --"));
  now = 20;  // 0.2 -> 0.4 in 10 s: 0.6 left takes 30 s
  bar.Update({0.4, 0.5, 0, 0});
  EXPECT_THAT(bar.Line({0.4, 0.5, 0, 0}), HasSubstr("ETA 30s"));
}

TEST(Table, ColumnsAreAlignedWithoutTrailingSpaces) {
  Table table({"ID", "STATE"});
  table.AddRow({"a", "QUEUED"});
  table.AddRow({"longer-id", "RUNNING"});
  EXPECT_EQ(table.ToString(),
            "ID         STATE\n"
            "a          QUEUED\n"
            "longer-id  RUNNING\n");
}

TEST(Errors, MultiLineServerMessagesBecomeOneLineAndCodesMapToExitCodes) {
  EXPECT_EQ(OneLine("invalid spec (2 violations):\na = 0: allowed > 0\nb = 1: allowed < 1\n"),
            "invalid spec (2 violations): a = 0: allowed > 0; b = 1: allowed < 1");
  const CliError e =
      RpcError("cannot submit", grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, "x\ny"));
  EXPECT_EQ(e.code(), kRefused);
  EXPECT_STREQ(e.what(), "cannot submit: INVALID_ARGUMENT: x; y");
  EXPECT_EQ(ExitCodeFor(grpc::StatusCode::NOT_FOUND), kNotFound);
  EXPECT_EQ(ExitCodeFor(grpc::StatusCode::UNAVAILABLE), kUnavailable);
  EXPECT_EQ(ExitCodeFor(grpc::StatusCode::DEADLINE_EXCEEDED), kUnavailable);
  EXPECT_EQ(ExitCodeFor(grpc::StatusCode::RESOURCE_EXHAUSTED), kRefused);
  EXPECT_EQ(ExitCodeFor(grpc::StatusCode::UNAUTHENTICATED), kRefused);
  EXPECT_EQ(ExitCodeFor(grpc::StatusCode::FAILED_PRECONDITION), kRefused);
  EXPECT_EQ(ExitCodeFor(grpc::StatusCode::INTERNAL), kError);
}

TEST(Format, StatesParseInAnyCaseAndScenesSummariseWithDefaults) {
  EXPECT_EQ(ParseState("running"), v1::Job::RUNNING);
  EXPECT_EQ(ParseState("Cancelled"), v1::Job::CANCELLED);
  EXPECT_EQ(ParseState("canceled"), v1::Job::CANCELLED);
  EXPECT_EQ(ParseState("done"), std::nullopt);
  EXPECT_EQ(ParseState(""), std::nullopt);
  v1::JobSpec spec;
  spec.mutable_gyratory()->set_particle_count(150);
  spec.mutable_gyratory()->set_viscosity_cp(0);
  // A spec alone: what it sets (the client restates none of core's defaults).
  EXPECT_EQ(SceneSummary(spec), "gyratory N=150 0cP");
  // A job: its effective spec, the defaults filled in by the server.
  v1::Job job;
  *job.mutable_spec() = spec;
  v1::GyratoryScene* effective = job.mutable_effective_spec()->mutable_gyratory();
  *effective = spec.gyratory();
  effective->set_pressure_kpa(100);
  effective->set_speed_rpm(30);
  EXPECT_EQ(SceneSummary(job), "gyratory N=150 100kPa 30rpm 0cP");
  EXPECT_EQ(FormatDuration(187), "3m07s");
  EXPECT_EQ(FormatDuration(42), "42s");
}

TEST(ResultCsv, TheCurveHasAHeaderWithUnitsAndExactNumbers) {
  v1::GyratoryResult result;
  v1::CompactionSample* s = result.add_samples();
  s->set_t(0.1);
  s->set_height(0.0075);
  s->set_solid_fraction(0.6123456789012345);
  s->set_pressure(10000);
  const std::string csv = result_csv::CurveCsv(result);
  EXPECT_THAT(csv, HasSubstr("t_s,t_hat,t_tilde,gyrations,height_mm,solid_fraction,"
                             "visco_plastic_solid_fraction,pressure_kpa,"));
  // The shortest text that strtod reads back as the same double.
  EXPECT_THAT(csv, HasSubstr("\n0.1,0,0,0,"));
  EXPECT_THAT(csv, HasSubstr(",0.6123456789012345,,10,"));
  EXPECT_EQ(std::strtod(result_csv::Exact(0.6123456789012345).c_str(), nullptr),
            0.6123456789012345);
  v1::GyrationRow* g = result.add_gyrations();
  g->set_gyration(1);
  EXPECT_THAT(result_csv::GyrationsCsv(result),
              HasSubstr("gyration,t_s,height_mm,solid_fraction,air_voids_percent\n1,0,"));
}

// A fit whose solver failed in a window of points has NaN parameters and
// scores (0 in results stored before that): its row shows "-" for them,
// never "nan" or an RMSE of 0 that would read as a perfect fit.
TEST(FitsTable, AWindowWithTooFewPointsIsNotFittedRatherThanFailed) {
  v1::CompactionFit fit;
  fit.set_law("log_linear");
  fit.set_message("too few points: 1 in the window for 2 parameters (need at least 4)");
  fit.set_points(1);
  EXPECT_THAT(FitStatus(fit), StartsWith("not fitted (too few points"));
  fit.set_message("the solver failed from all 8 starts");
  EXPECT_THAT(FitStatus(fit), StartsWith("failed (the solver"));
  fit.set_identifiable(true);
  EXPECT_EQ(FitStatus(fit), "yes");
}

TEST(FitsTable, AFitWithoutASolutionShowsDashesNotNumbers) {
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  v1::CompactionFits fits;
  v1::CompactionFit* good = fits.add_laws();
  good->set_law("log_linear");
  good->set_converged(true);
  good->set_rmse(8.06e-5);
  good->set_r_squared(0.7509);
  good->set_aic(-1786.9);
  good->set_points(95);
  good->set_window_start(0.012);
  good->set_window_end(0.2);
  good->add_parameters()->set_name("a");
  good->mutable_parameters(0)->set_value(0.5647);
  good->mutable_parameters(0)->set_standard_error(3e-5);
  fits.set_best("log_linear");
  for (const double score : {kNaN, 0.0}) {  // as fitted now, and as stored before
    v1::CompactionFit* failed = fits.add_laws();
    failed->set_law("stretched_exponential");
    failed->set_converged(false);
    failed->set_message("the solver failed from all 8 starts");
    failed->set_rmse(score);
    failed->set_r_squared(score);
    failed->set_aic(score);
    failed->set_points(95);
    failed->set_window_start(0.012);
    failed->set_window_end(0.2);
    v1::FitParameter* p = failed->add_parameters();
    p->set_name("phi_f");
    p->set_value(kNaN);
    p->set_standard_error(std::numeric_limits<double>::infinity());
  }
  const std::string text = FitsTable(fits);
  EXPECT_THAT(text, HasSubstr("log_linear *"));
  EXPECT_THAT(text, HasSubstr("a=0.5647 +- 3e-05"));
  EXPECT_THAT(text, HasSubstr("0.7509"));
  EXPECT_THAT(text, Not(HasSubstr("nan")));
  EXPECT_THAT(text, Not(HasSubstr("phi_f")));
  EXPECT_THAT(text, Not(HasSubstr("0.0000")));
  std::istringstream lines(text);
  std::string line;
  int failed_rows = 0;
  while (std::getline(lines, line)) {
    if (line.rfind("stretched_exponential", 0) != 0) continue;
    ++failed_rows;
    EXPECT_THAT(line,
                ContainsRegex("t \\[s\\] +- +- +- +- +95 +0\\.012\\.\\.0\\.2 +failed \\(the solver"));
  }
  EXPECT_EQ(failed_rows, 2);
}

}  // namespace
}  // namespace gyrocomp::cli
