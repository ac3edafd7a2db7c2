// The gyratory protocol end to end at a tiny size, its solid fraction, and
// a golden curve (tests/core/golden/gyratory_tiny.csv) with a stated tolerance.
// Regenerate the golden file on purpose with GYROCOMP_REGENERATE_GOLDEN=1.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <numbers>
#include <optional>
#include <sstream>

#include "gyrocomp/core/analysis/compaction_analysis.h"
#include "gyrocomp/core/gyratory_scene.h"
#include "gyrocomp/core/random.h"
#include "gyrocomp/core/validation.h"
#include "split_scenes.h"

namespace gyrocomp::core {
namespace {

// Tiny and quick: 200 spheres in an 8 d mold, softened so that dt is large,
// at 10 kPa and 100 rpm so something happens within 0.06 s.
using testing::Tiny;

const GyratoryResult& TinyRun() {
  static const GyratoryResult result = RunGyratory(Tiny());
  return result;
}

TEST(SolidFraction, ExactForTheTiltedMold) {
  // Monte Carlo volume of the tilted cylinder between two horizontal planes
  // against pi R^2 H / cos(theta): phi = V_solids / V.
  const double r = 0.01, h = 0.02, tilt = 10.0 * kDegree;
  const Vec3 axis{0.0, -std::sin(tilt), std::cos(tilt)};
  const Vec3 centre{0, 0, 0.5 * h};
  Random rng(3);
  const int n = 400000;
  int inside = 0;
  const double half = 0.012 + h * std::tan(tilt);  // the box holds the section
  for (int k = 0; k < n; ++k) {
    const Vec3 p{rng.Uniform(-half, half), rng.Uniform(-half, half), rng.Uniform(0.0, h)};
    const Vec3 rel = p - centre;
    if (SquaredNorm(rel - axis * Dot(rel, axis)) < r * r) ++inside;
  }
  const double box = 4.0 * half * half * h;
  const double volume = box * inside / n;
  const double se = box * std::sqrt(inside * (1.0 - static_cast<double>(inside) / n)) / n;
  const double solids = 1e-6;
  const double phi = SpecimenSolidFraction(solids, 2 * r, h, tilt);
  EXPECT_NEAR(phi, solids / volume, 3.0 * se * solids / (volume * volume));
  // And it differs from the untilted value by 1/cos(theta).
  EXPECT_NEAR(SpecimenSolidFraction(solids, 2 * r, h, 0.0) / phi, 1.0 / std::cos(tilt), 1e-12);
}

TEST(GyratoryProtocol, TinySpecIsValid) {
  EXPECT_TRUE(ValidateGyratory(Tiny()).empty()) << FormatViolations(ValidateGyratory(Tiny()));
}

TEST(GyratoryProtocol, RunsAllFourStagesWithoutAGuard) {
  const GyratoryResult& r = TinyRun();
  ASSERT_FALSE(r.failure.has_value()) << r.failure->message;
  ASSERT_EQ(r.stages.size(), 4u);
  EXPECT_EQ(r.stages[0].name, "fill");
  EXPECT_EQ(r.stages[1].name, "settle");
  EXPECT_EQ(r.stages[2].name, "tilt");
  EXPECT_EQ(r.stages[3].name, "load_and_gyrate");
  EXPECT_EQ(r.stop_reason, "duration");
  EXPECT_EQ(r.particle_count, 200);
  // The loose packing after settling is denser than the fill.
  EXPECT_GT(r.stages[1].solid_fraction, r.stages[0].solid_fraction);
}

TEST(GyratoryProtocol, SolidFractionRisesAndPressureHolds) {
  const GyratoryResult& r = TinyRun();
  ASSERT_GT(r.samples.size(), 20u);
  const GyratorySpec s = Tiny();
  // phi rises on average: the last quarter is denser than the first sample.
  double late = 0.0;
  const std::size_t quarter = r.samples.size() / 4;
  for (std::size_t k = r.samples.size() - quarter; k < r.samples.size(); ++k) {
    late += r.samples[k].solid_fraction;
  }
  late /= static_cast<double>(quarter);
  EXPECT_GT(late, r.samples.front().solid_fraction + 0.005);
  EXPECT_GT(late, 0.5);
  EXPECT_LT(late, 0.7);
  // After the transient (the second half) the mean plate pressure is within 1%.
  double sum = 0.0;
  int count = 0;
  for (const CompactionSample& c : r.samples) {
    if (c.time < 0.5 * s.duration) continue;
    sum += c.pressure;
    ++count;
  }
  EXPECT_NEAR(sum / count / s.pressure, 1.0, 0.01);
  // Normalised times follow their definitions.
  const CompactionSample& last = r.samples.back();
  EXPECT_NEAR(last.t_hat, last.time * std::sqrt(9.81 / 1e-3), 1e-12);
  EXPECT_NEAR(last.t_tilde, last.time * std::sqrt(1e4 / 2650.0) / 2e-3, 1e-12);
  EXPECT_NEAR(last.gyrations, last.time * 100.0 / 60.0, 1e-12);
  EXPECT_LT(last.max_overlap_ratio, 0.05);
  EXPECT_GT(last.coordination, 3.0);
}

TEST(GyratoryProtocol, GyrationTableAndHistograms) {
  const GyratoryResult& r = TinyRun();
  // 0.06 s at 100 rpm is 0.1 gyration: only gyration 0 is complete.
  ASSERT_EQ(r.gyrations.size(), 1u);
  EXPECT_NEAR(r.gyrations[0].air_voids_percent, 100.0 * (1.0 - r.gyrations[0].solid_fraction), 1e-12);
  ASSERT_EQ(r.histograms.size(), 2u);  // the requested time and the end
  for (const ForceHistogram& h : r.histograms) {
    EXPECT_GT(h.contacts, 100);
    double integral = 0.0;
    for (std::size_t k = 0; k < h.density.size(); ++k) {
      integral += h.density[k] * (h.edges[k + 1] - h.edges[k]);
    }
    EXPECT_NEAR(integral, 1.0, 1e-9);
  }
}

TEST(GyratoryProtocol, TimeScalesFollowTheirDefinitions) {
  const GyratorySpec s = Tiny();
  const TimeScales t = ComputeTimeScales(s);
  const double rate = 2 * std::numbers::pi * s.tilt * s.gyration_speed;
  EXPECT_NEAR(t.shear_rate, rate, 1e-15);
  EXPECT_NEAR(t.shear_time, 1 / rate, 1e-12);
  EXPECT_NEAR(t.viscous_time, 0.1 / 1e4, 1e-18);
  EXPECT_NEAR(t.inertial_time, 2e-3 / std::sqrt(1e4 / 2650.0), 1e-15);
  EXPECT_NEAR(t.viscous_number, 0.1 * rate / 1e4, 1e-18);
  EXPECT_NEAR(t.inertial_number, rate * 2e-3 * std::sqrt(2650.0 / 1e4), 1e-15);
}

TEST(GyratoryProtocol, AnalysisReportsElasticCorrectionAndFits) {
  const GyratoryResult& r = TinyRun();
  const analysis::CompactionAnalysis a = analysis::AnalyzeCompaction(Tiny(), r);
  EXPECT_GT(a.elastic.delta_phi, 0.0);
  EXPECT_LT(a.elastic.overlap_ratio, 0.05);
  ASSERT_EQ(a.visco_plastic.size(), r.samples.size());
  EXPECT_NEAR(a.visco_plastic.back(), r.samples.back().solid_fraction - a.elastic.delta_phi, 1e-15);
  EXPECT_EQ(a.fits.fits.size(), 4u);
  EXPECT_GT(a.fit_start, 0.0);
}

TEST(GyratoryProtocol, CancellationStopsTheRunPromptly) {
  GyratorySpec s = Tiny();
  int polls = 0;
  GyratoryHooks hooks;
  hooks.cancelled = [&] { return ++polls > 50; };
  const GyratoryResult r = RunGyratory(s, hooks);
  EXPECT_EQ(r.stop_reason, "cancelled");
  EXPECT_FALSE(r.failure.has_value());
}

// The time at which phi has made 90% of its rise from t = 0 to t_end.
double KneeTime(const GyratoryResult& r, double t_end) {
  const double phi0 = r.samples.front().solid_fraction;
  double phi_end = phi0;
  for (const CompactionSample& c : r.samples) {
    if (c.time <= t_end) phi_end = c.solid_fraction;
  }
  for (const CompactionSample& c : r.samples) {
    if (c.solid_fraction >= phi0 + 0.9 * (phi_end - phi0)) return c.time;
  }
  return INFINITY;
}

// The knee of phi(t) comes from the packing, not from the load ramp
// (PHYSICS.md section 4): with the automatic ramp (tau_i / 4) phi makes 90%
// of its loading rise within a tau_i of a step load's time (4.5 tau_i
// here), while a ramp of 10 tau_i (the old default of 10 ms is 10 tau_i at
// 10 kPa) delays it by about the ramp (a 2 tau_i ramp, tried, by 2 tau_i).
// Also checks the log-spaced samples on the way.
TEST(GyratoryLoading, AShortRampLeavesTheKneeWhereAStepLoadPutsIt) {
  GyratorySpec s = Tiny();
  const double tau_i = ComputeTimeScales(s).inertial_time;
  s.duration = 40.0 * tau_i;
  s.sample_interval = 0.5 * tau_i;
  s.histogram_times.clear();
  auto knee = [&](std::optional<double> load_time, int per_decade) {
    GyratorySpec run = s;
    run.load_time = load_time;
    run.samples_per_decade = per_decade;
    const GyratoryResult r = RunGyratory(run);
    EXPECT_FALSE(r.failure.has_value()) << r.failure->message;
    if (per_decade > 0) {
      // Log-spaced from 0.1 tau_i while the spacing is below the interval,
      // then uniform (each sample at the first step past its time).
      const double dt = r.statistics.time_step.time_step;
      const std::size_t n = r.samples.size();
      EXPECT_GT(n, 10u);
      if (n > 10) {
        EXPECT_NEAR(r.samples[1].time, 0.1 * tau_i, dt);
        EXPECT_NEAR(r.samples[2].time / r.samples[1].time, std::pow(10.0, 1.0 / per_decade),
                    0.05);
        EXPECT_NEAR(r.samples[n - 2].time - r.samples[n - 3].time, s.sample_interval, dt);
      }
    }
    return KneeTime(r, s.duration) / tau_i;
  };
  const double step = knee(0.0, 0);
  const double automatic = knee(std::nullopt, 5);
  const double slow = knee(10.0 * tau_i, 0);
  EXPECT_NEAR(automatic, step, 1.0) << "knees in tau_i: step " << step << ", automatic "
                                     << automatic << ", 10 tau_i ramp " << slow;
  EXPECT_GT(slow - step, 4.0) << "knees in tau_i: step " << step << ", 10 tau_i ramp " << slow;
  EXPECT_LT(step, analysis::kPostLoadingInertialTimes);
}

// The core region's phi is reported beside the whole specimen's, and in a
// specimen 8 d across it is the denser of the two (the wall layers are loose).
TEST(GyratoryProtocol, ReportsTheCoreSolidFraction) {
  GyratorySpec s = Tiny();
  s.core_margin = 1.0 * s.mean_diameter;  // the tiny specimen is only a few d tall
  s.duration = 0.01;
  s.histogram_times.clear();
  const GyratoryResult r = RunGyratory(s);
  ASSERT_FALSE(r.failure.has_value());
  for (const CompactionSample& c : r.samples) {
    ASSERT_TRUE(std::isfinite(c.core_solid_fraction)) << c.time;
    EXPECT_GT(c.core_solid_fraction, c.solid_fraction) << c.time;
    EXPECT_LT(c.core_solid_fraction, 0.74) << c.time;
  }
  // A margin that leaves no core: NaN, not a number that reads as phi.
  s.core_margin = 0.5 * GyratoryMoldDiameter(s);
  const GyratoryResult none = RunGyratory(s);
  ASSERT_FALSE(none.failure.has_value());
  EXPECT_TRUE(std::isnan(none.samples.back().core_solid_fraction));
}

// The golden curve: phi(t) of the tiny run, fixed seed.
TEST(GyratoryGolden, MatchesTheCommittedCurve) {
  const GyratoryResult& r = TinyRun();
  const std::string path = std::string(GYROCOMP_GOLDEN_DIR) + "/gyratory_tiny.csv";
  if (std::getenv("GYROCOMP_REGENERATE_GOLDEN")) {
    std::ofstream out(path);
    out.precision(17);
    out << "time,solid_fraction,pressure\n";
    for (const CompactionSample& c : r.samples) {
      out << c.time << "," << c.solid_fraction << "," << c.pressure << "\n";
    }
    GTEST_SKIP() << "regenerated " << path;
  }
  std::ifstream in(path);
  ASSERT_TRUE(in) << "missing " << path;
  std::string line;
  std::getline(in, line);
  std::size_t k = 0;
  // Tolerance: the same build gives bit-identical numbers; other compilers
  // or flags may reorder floating-point sums, so allow 1e-6 in phi and
  // 1e-4 relative in pressure before calling it a change of physics.
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    double t, phi, p;
    char comma;
    ss >> t >> comma >> phi >> comma >> p;
    ASSERT_LT(k, r.samples.size());
    EXPECT_NEAR(r.samples[k].time, t, 1e-12) << "row " << k;
    EXPECT_NEAR(r.samples[k].solid_fraction, phi, 1e-6) << "row " << k;
    EXPECT_NEAR(r.samples[k].pressure, p, 1e-4 * std::abs(p) + 1e-6) << "row " << k;
    ++k;
  }
  EXPECT_EQ(k, r.samples.size());
}

}  // namespace
}  // namespace gyrocomp::core

namespace gyrocomp::core {
namespace {

bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// A run stopped right after the checkpoint of its `poll`-th poll (a
// "crash"): the checkpoint and how many samples it holds.
struct Interrupted {
  std::string checkpoint;
  std::size_t samples_at_checkpoint = 0;
};
Interrupted InterruptAtCheckpoint(const GyratorySpec& spec, int poll) {
  Interrupted out;
  int polls = 0;
  GyratoryHooks hooks;
  hooks.checkpoint_due = [&] { return ++polls == poll; };
  hooks.on_checkpoint = [&](std::string state, std::size_t samples) {
    out.checkpoint = std::move(state);
    out.samples_at_checkpoint = samples;
  };
  hooks.cancelled = [&] { return polls >= poll; };
  RunGyratory(spec, hooks);
  return out;
}

// Interrupt the tiny run at a checkpoint mid-way through stage IV, resume
// from it, and finish bit-identical to the uninterrupted run.
TEST(GyratoryCheckpoint, ResumedRunIsBitIdentical) {
  const GyratoryResult& reference = TinyRun();
  const auto [checkpoint, samples_at_checkpoint] = InterruptAtCheckpoint(Tiny(), 40);
  ASSERT_FALSE(checkpoint.empty());
  ASSERT_GT(samples_at_checkpoint, 1u);
  ASSERT_LT(samples_at_checkpoint, reference.samples.size());

  std::vector<CompactionSample> emitted;
  GyratoryHooks resume_hooks;
  resume_hooks.on_sample = [&](const CompactionSample& c) { emitted.push_back(c); };
  const GyratoryResult resumed = RunGyratory(Tiny(), resume_hooks, &checkpoint);
  ASSERT_FALSE(resumed.failure.has_value()) << resumed.failure->message;
  ASSERT_EQ(resumed.samples.size(), reference.samples.size());
  for (std::size_t k = 0; k < reference.samples.size(); ++k) {
    EXPECT_TRUE(SameBits(resumed.samples[k].solid_fraction, reference.samples[k].solid_fraction))
        << "sample " << k;
    EXPECT_TRUE(SameBits(resumed.samples[k].pressure, reference.samples[k].pressure)) << k;
  }
  // Only the samples after the checkpoint are emitted again.
  EXPECT_EQ(emitted.size(), reference.samples.size() - samples_at_checkpoint);
  EXPECT_EQ(resumed.stages.size(), 4u);
  EXPECT_EQ(resumed.statistics.steps, reference.statistics.steps);
  ASSERT_EQ(resumed.histograms.size(), reference.histograms.size());
  EXPECT_EQ(resumed.histograms.back().counts, reference.histograms.back().counts);
}

// The same for a graded fill with rolling resistance: the radii are drawn
// again from the seed at the resume, and the contact model's histories
// (pairs and walls) come back with the engine's state.
TEST(GyratoryCheckpoint, AGradedRunWithRollingResistanceResumesBitIdentically) {
  GyratorySpec spec = Tiny();
  Gradation g;  // the 12.5 mm blend's shape at a tenth of its sizes
  g.sieves = {{1.9e-3, 100}, {1.25e-3, 95}, {0.95e-3, 89}, {0.475e-3, 63}, {0.236e-3, 39}};
  g.cut = 0.6e-3;
  spec.mean_diameter = SimulatedSizes(g).sauter_diameter;
  spec.size_spread = 0.0;
  spec.gradation = g;
  spec.material.rolling_friction = 0.1;
  spec.particle_count = 150;
  spec.stiffness_scale = 0.02;  // the smallest spheres carry the load at 5% overlap otherwise
  spec.settle_max_time = 0.05;
  spec.duration = 0.03;
  spec.histogram_times = {};
  ASSERT_TRUE(ValidateGyratory(spec).empty()) << FormatViolations(ValidateGyratory(spec));
  const GyratoryResult reference = RunGyratory(spec);
  ASSERT_FALSE(reference.failure.has_value()) << reference.failure->message;

  const auto [checkpoint, samples_at_checkpoint] = InterruptAtCheckpoint(spec, 30);
  ASSERT_FALSE(checkpoint.empty());
  ASSERT_GT(samples_at_checkpoint, 1u);
  ASSERT_LT(samples_at_checkpoint, reference.samples.size());

  const GyratoryResult resumed = RunGyratory(spec, GyratoryHooks{}, &checkpoint);
  ASSERT_FALSE(resumed.failure.has_value()) << resumed.failure->message;
  ASSERT_EQ(resumed.samples.size(), reference.samples.size());
  for (std::size_t k = 0; k < reference.samples.size(); ++k) {
    EXPECT_TRUE(SameBits(resumed.samples[k].solid_fraction, reference.samples[k].solid_fraction))
        << "sample " << k;
    EXPECT_TRUE(SameBits(resumed.samples[k].pressure, reference.samples[k].pressure)) << k;
  }
  EXPECT_EQ(resumed.statistics.steps, reference.statistics.steps);
  ASSERT_TRUE(resumed.fines_volume_fraction.has_value());
  EXPECT_TRUE(SameBits(*resumed.fines_volume_fraction, *reference.fines_volume_fraction));
}

// A checkpoint that an earlier build wrote (engine state GENGINE1, before the
// servo plate kept an integral term; golden/gyratory_tiny_checkpoint_v1.bin,
// the tiny run stopped where the test above stops it) still resumes: a job
// running when the daemon is upgraded carries on.
TEST(GyratoryCheckpoint, ResumesACheckpointOfTheFirstEngineLayout) {
  const std::string path = std::string(GYROCOMP_GOLDEN_DIR) + "/gyratory_tiny_checkpoint_v1.bin";
  std::ifstream in(path, std::ios::binary);
  ASSERT_TRUE(in) << "missing " << path;
  const std::string checkpoint((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_NE(checkpoint.find("GENGINE1"), std::string::npos);
  const GyratoryResult& reference = TinyRun();
  const GyratoryResult resumed = RunGyratory(Tiny(), {}, &checkpoint);
  ASSERT_FALSE(resumed.failure.has_value()) << resumed.failure->message;
  ASSERT_EQ(resumed.samples.size(), reference.samples.size());
  // Not the same bits (the earlier build's servo had no integral), the
  // same compaction: the plate holds the pressure and phi ends close.
  const CompactionSample& last = resumed.samples.back();
  EXPECT_NEAR(last.pressure, Tiny().pressure, 0.02 * Tiny().pressure);
  EXPECT_NEAR(last.solid_fraction, reference.samples.back().solid_fraction, 0.003);
}

TEST(GyratoryCheckpoint, RefusesACheckpointOfAnotherSpec) {
  std::string checkpoint;
  int polls = 0;
  GyratoryHooks hooks;
  hooks.checkpoint_due = [&] { return ++polls == 5; };
  hooks.on_checkpoint = [&](std::string state, std::size_t) { checkpoint = std::move(state); };
  hooks.cancelled = [&] { return polls >= 5; };
  RunGyratory(Tiny(), hooks);
  ASSERT_FALSE(checkpoint.empty());
  GyratorySpec other = Tiny();
  other.pressure = 2e4;
  EXPECT_THROW(RunGyratory(other, {}, &checkpoint), std::runtime_error);
  std::string garbage = "not a checkpoint at all";
  EXPECT_THROW(RunGyratory(Tiny(), {}, &garbage), std::runtime_error);
  std::string truncated = checkpoint.substr(0, checkpoint.size() / 2);
  EXPECT_THROW(RunGyratory(Tiny(), {}, &truncated), std::runtime_error);
}

}  // namespace
}  // namespace gyrocomp::core
