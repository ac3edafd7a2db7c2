// Stability stress tests (issue 6, item 4): the letter's extremes and time
// steps that are deliberately too large, at a small size. Each run must
// either finish stable -- every sample finite, phi plausible, the largest
// overlap under the guard, the plate pressure near sigma_n, the kinetic
// energy small -- or be stopped by a guard that names its reason. Never a
// NaN, never a silently wrong curve. The slow cases (real stiffness, the
// full-size default job) are in bench/stability/; results in bench/RESULTS-history.md.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <set>
#include <string>

#include "gyrocomp/core/gyratory_scene.h"
#include "gyrocomp/core/validation.h"

namespace gyrocomp::core {
namespace {

// 200 spheres in an 8 d mold, softened 20x as the default job is, at the
// default job's 100 kPa, 30 rpm, 0.25 deg and 100 cP; a short protocol
// (settling to KE < 1e-3 N m g d or for at most 0.1 s, a 5 ms tilt, a 5 ms load ramp, 20 ms of
// stage IV) so that a case takes a few seconds.
GyratorySpec Small() {
  GyratorySpec s;
  s.particle_count = 200;
  s.mold_diameter = 16e-3;
  s.stiffness_scale = 0.05;
  s.pressure = 1e5;
  s.gyration_speed = 0.5;
  s.tilt = 0.25 * kDegree;
  s.lubrication.viscosity = 0.1;
  s.rayleigh_fraction = 0.2;
  s.duration = 0.02;
  s.load_time = 0.005;
  s.sample_interval = 5e-4;
  s.settle_energy_ratio = 1e-3;
  s.settle_max_time = 0.1;
  s.tilt_time = 0.005;
  return s;
}

bool AllFinite(const CompactionSample& c) {
  for (double v : {c.time, c.t_hat, c.t_tilde, c.gyrations, c.height, c.solid_fraction,
                   c.pressure, c.pressure_rms, c.coordination, c.kinetic_energy,
                   c.max_overlap_ratio}) {
    if (!std::isfinite(v)) return false;
  }
  return true;
}

// What a case did, for the log (and bench/RESULTS-history.md).
void Report(const std::string& label, const GyratorySpec& s, const GyratoryResult& r) {
  const CompactionSample last = r.samples.empty() ? CompactionSample{} : r.samples.back();
  std::printf("[stability] %-28s %-8s dt %.3g s (%s), %lld steps, phi %.4f, p/sigma %.4f, "
              "max overlap/R %.4f, KE %.3g J%s%s\n",
              label.c_str(), r.failure ? "STOPPED" : "stable", r.statistics.time_step.time_step,
              r.statistics.time_step.binding.c_str(),
              static_cast<long long>(r.statistics.steps), last.solid_fraction,
              last.pressure / s.pressure, last.max_overlap_ratio, last.kinetic_energy,
              r.failure ? ": " : "", r.failure ? r.failure->message.c_str() : "");
}

// Either stable and sane, or stopped by a guard with its reason; never NaN.
// Returns true when the run finished.
// `pressure_tolerance`: of the mean plate pressure over the second half of
// stage IV, relative to sigma_n.
bool ExpectStableOrStopped(const std::string& label, const GyratorySpec& s,
                           const GyratoryResult& r, double pressure_tolerance = 0.03) {
  Report(label, s, r);
  // Whatever happened, every sample the result carries is finite (a failed
  // run's partial curve included): no NaN reaches a caller.
  for (const CompactionSample& c : r.samples) {
    EXPECT_TRUE(AllFinite(c)) << label << ": a non-finite sample at t = " << c.time;
  }
  if (r.failure) {
    static const std::set<std::string> kGuards = {"non_finite", "overlap", "particle_lost",
                                                  "energy_growth", "kinetic_energy", "time_step"};
    EXPECT_TRUE(kGuards.count(r.failure->guard)) << label << ": guard " << r.failure->guard;
    EXPECT_NE(r.failure->message.find(r.failure->guard), std::string::npos)
        << label << ": the message does not name its guard: " << r.failure->message;
    EXPECT_TRUE(r.stop_reason.empty()) << label;
    return false;
  }
  EXPECT_EQ(r.stop_reason, "duration") << label;
  EXPECT_GT(r.samples.size(), 10u) << label;
  if (r.samples.empty()) return true;
  EXPECT_NEAR(r.samples.back().time, s.duration, r.statistics.time_step.time_step) << label;
  const double work_scale = s.pressure * std::numbers::pi * 0.25 * s.mold_diameter *
                            s.mold_diameter * r.samples.back().height;
  double pressure_sum = 0.0;
  int pressure_count = 0;
  for (const CompactionSample& c : r.samples) {
    // A random packing of spheres under gyration: between loose and dense
    // (a loose packing of 200 spheres in an 8 d mold can start near 0.44).
    EXPECT_GT(c.solid_fraction, 0.40) << label << " at t = " << c.time;
    EXPECT_LT(c.solid_fraction, 0.72) << label << " at t = " << c.time;
    EXPECT_LT(c.max_overlap_ratio, s.guards.max_overlap_ratio) << label << " at t = " << c.time;
    EXPECT_GE(c.kinetic_energy, 0.0) << label;
    if (c.time >= *s.load_time + 0.5 * (s.duration - *s.load_time)) {
      // Quasi-static after the ramp: the kinetic energy is a tiny part of
      // the work scale sigma A H, and the plate carries sigma_n.
      EXPECT_LT(c.kinetic_energy, 1e-3 * work_scale) << label << " at t = " << c.time;
      pressure_sum += c.pressure;
      ++pressure_count;
    }
  }
  EXPECT_GT(pressure_count, 0) << label;
  if (pressure_count > 0) {
    std::printf("[stability] %-28s mean p/sigma over the second half %.4f\n", label.c_str(),
                pressure_sum / pressure_count / s.pressure);
    EXPECT_NEAR(pressure_sum / pressure_count / s.pressure, 1.0, pressure_tolerance) << label;
  }
  return true;
}

GyratoryResult RunValid(const GyratorySpec& s) {
  const std::vector<Violation> v = ValidateGyratory(s);
  EXPECT_TRUE(v.empty()) << FormatViolations(v);
  return RunGyratory(s);
}

// The baseline, run once: the large-step cases compare their curve with it.
const GyratoryResult& Baseline() {
  static const GyratoryResult result = RunGyratory(Small());
  return result;
}

TEST(Stability, BaselineIsStable) {
  EXPECT_TRUE(ExpectStableOrStopped("baseline 100 kPa 100 cP", Small(), Baseline()));
}

// The letter's extremes.
TEST(Stability, Dry1000KpaAtTheDefaultSofteningIsStoppedOrStable) {
  // 1 MPa on E = 1.5 GPa: the mean contact overlaps by about 2.7% of r and
  // the strongest several times that, so the overlap guard may stop it.
  GyratorySpec s = Small();
  s.pressure = 1e6;
  s.lubrication.viscosity = 0.0;
  ExpectStableOrStopped("1000 kPa dry, E x0.05", s, RunValid(s));
}

TEST(Stability, Dry1000KpaStiffEnoughIsStable) {
  // E x0.3 (9 GPa): the mean overlap under 1 MPa is about 0.8% of r.
  GyratorySpec s = Small();
  s.pressure = 1e6;
  s.lubrication.viscosity = 0.0;
  s.stiffness_scale = 0.3;
  EXPECT_TRUE(ExpectStableOrStopped("1000 kPa dry, E x0.3", s, RunValid(s)));
}

TEST(Stability, TenKpaIn1000CpIsStable) {
  GyratorySpec s = Small();
  s.pressure = 1e4;
  s.lubrication.viscosity = 1.0;
  // The specimen creeps in the viscous fluid long after the ramp. With the
  // servo's damper alone the mean over the second half was 0.855 of sigma_n
  // (its c v / A bias); with its integral term (walls.h, ServoControl)
  // 1.013: 2%, not 3%, so that the bias cannot come back unseen.
  EXPECT_TRUE(ExpectStableOrStopped("10 kPa 1000 cP", s, RunValid(s), 0.02));
}

TEST(Stability, HundredRpmIsStable) {
  GyratorySpec s = Small();
  s.gyration_speed = 100.0 / 60.0;
  EXPECT_TRUE(ExpectStableOrStopped("100 rpm", s, RunValid(s)));
}

TEST(Stability, TiltOf125DegreesIsStable) {
  GyratorySpec s = Small();
  s.tilt = 1.25 * kDegree;
  EXPECT_TRUE(ExpectStableOrStopped("1.25 deg", s, RunValid(s)));
}

// Time steps that are too large: a multiple of the automatic stage-IV step,
// set as time_step (which then also drives stages I-III).
void RunTooLargeStep(double factor) {
  ASSERT_FALSE(Baseline().failure.has_value());
  GyratorySpec s = Small();
  s.time_step = factor * Baseline().statistics.time_step.time_step;
  const GyratoryResult r = RunValid(s);
  char label[64];
  std::snprintf(label, sizeof label, "time_step %gx automatic", factor);
  if (ExpectStableOrStopped(label, s, r) && !r.samples.empty()) {
    // Stable is not enough: the curve must still be the baseline's within
    // the spread of packings (a different step settles a different packing).
    EXPECT_NEAR(r.samples.back().solid_fraction, Baseline().samples.back().solid_fraction, 0.02)
        << label << ": a stable but wrong curve";
  }
}

TEST(Stability, TwiceTheAutomaticStep) { RunTooLargeStep(2.0); }
// At 5x nothing blew up: the run reached its end with a "hot" packing
// (kinetic energy 6e-5 J at the end against 4e-9 J at the automatic step)
// and a final phi 0.018 above the baseline's -- a silently wrong curve that
// no runtime guard saw. So a hand-set step beyond kMaxTimeStepOverAutomatic
// times the automatic one is stopped before it is used, naming the limit.
TEST(Stability, FiveTimesTheAutomaticStepIsStoppedBeforeItIsUsed) {
  ASSERT_FALSE(Baseline().failure.has_value());
  GyratorySpec s = Small();
  s.time_step = 5.0 * Baseline().statistics.time_step.time_step;
  const GyratoryResult r = RunValid(s);
  EXPECT_FALSE(ExpectStableOrStopped("time_step 5x automatic", s, r));
  ASSERT_TRUE(r.failure.has_value());
  EXPECT_EQ(r.failure->guard, "time_step");
  EXPECT_NE(r.failure->message.find("set time_step <="), std::string::npos) << r.failure->message;
}
TEST(Stability, TwentyTimesTheAutomaticStepIsStopped) {
  ASSERT_FALSE(Baseline().failure.has_value());
  GyratorySpec s = Small();
  s.time_step = 20.0 * Baseline().statistics.time_step.time_step;
  const GyratoryResult r = RunValid(s);
  EXPECT_FALSE(ExpectStableOrStopped("time_step 20x automatic", s, r));
}

TEST(Stability, TheLargestAllowedRayleighFractionIsCappedByTheLoadedContacts) {
  // rayleigh_fraction 1 is allowed; the loaded-contact bound then binds.
  GyratorySpec s = Small();
  s.rayleigh_fraction = 1.0;
  const GyratoryResult r = RunValid(s);
  EXPECT_TRUE(ExpectStableOrStopped("rayleigh_fraction 1", s, r));
  EXPECT_NE(r.statistics.time_step.binding, "rayleigh");
}

TEST(Stability, OutOfRangeStepsAreRefusedNamingTheField) {
  GyratorySpec s = Small();
  s.rayleigh_fraction = 1.5;
  s.time_step = 2e-3;
  const std::string text = FormatViolations(ValidateGyratory(s));
  EXPECT_NE(text.find("rayleigh_fraction"), std::string::npos) << text;
  EXPECT_NE(text.find("time_step"), std::string::npos) << text;
  s = Small();
  s.rayleigh_fraction = 0.0;
  EXPECT_NE(FormatViolations(ValidateGyratory(s)).find("rayleigh_fraction"), std::string::npos);
}

}  // namespace
}  // namespace gyrocomp::core
