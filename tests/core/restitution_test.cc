// Damped normal impacts: the measured restitution equals the spec's e for e
// from 0.1 to 1 and impact speeds over three decades, within 1% for every
// impact: with a resolved contact, and at the time step the engine chooses
// wherever in a step the contact begins (the onset phase, swept over a step).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "gyrocomp/core/restitution.h"
#include "gyrocomp/core/timestep.h"
#include "impact_harness.h"

namespace gyrocomp::core::testing {
namespace {

TEST(RestitutionCalibration, InvertsTheClampedLaw) {
  for (double e : {0.05, 0.1, 0.2, 0.3, 0.5, 0.7, 0.9, 0.99}) {
    const double b = DampingFactorForRestitution(e);
    EXPECT_NEAR(ClampedHertzRestitution(b), e, 1e-5) << "e = " << e;
  }
  EXPECT_EQ(DampingFactorForRestitution(1.0), 0.0);
  EXPECT_NEAR(ClampedHertzRestitution(0.0), 1.0, 1e-6);
}

TEST(RestitutionCalibration, TsujiRelationOverestimatesWithTheClamp) {
  // The reason for calibrating: with the clamp, Tsuji's b rebounds too fast.
  for (double e : {0.1, 0.3, 0.5, 0.7}) {
    const double measured = ClampedHertzRestitution(TsujiDampingFactor(e));
    EXPECT_GT(measured, e * 1.01) << "e = " << e;
  }
}

struct Case {
  double restitution;
  double speed;
  bool wall;
};

std::vector<Case> Cases() {
  std::vector<Case> out;
  for (double e : {0.1, 0.2, 0.3, 0.4, 0.5, 0.7, 0.9, 1.0}) {
    for (double v : {0.01, 0.1, 1.0, 10.0}) {
      for (bool wall : {false, true}) out.push_back({e, v, wall});
    }
  }
  return out;
}

std::string Name(const ::testing::TestParamInfo<Case>& test_info) {
  const Case& c = test_info.param;
  return "e" + std::to_string(static_cast<int>(c.restitution * 100)) + "_v" +
         std::to_string(static_cast<int>(c.speed * 1000)) + "mm_s_" + (c.wall ? "wall" : "pair");
}

ImpactSetup MakeSetup(const Case& c) {
  ImpactSetup s;
  s.material = Letter();
  s.material.restitution = c.restitution;
  s.velocity = {0, 0, -c.speed};
  s.against_wall = c.wall;
  return s;
}

class ResolvedRestitution : public ::testing::TestWithParam<Case> {};

TEST_P(ResolvedRestitution, EqualsSpecWithinOnePercent) {
  const Case& c = GetParam();
  ImpactSetup s = MakeSetup(c);
  s.steps_per_contact = 400.0;
  const ImpactResult r = RunImpact(s);
  const double e = r.velocity_after.z / c.speed;
  EXPECT_NEAR(e / c.restitution, 1.0, 0.01) << "measured e = " << e;
}

INSTANTIATE_TEST_SUITE_P(RestitutionsSpeeds, ResolvedRestitution, ::testing::ValuesIn(Cases()),
                         Name);

class ChosenStepRestitution : public ::testing::TestWithParam<Case> {};

// The onset phases swept: a fine grid over the step, and both ends of it,
// where the error peaks (just after a step boundary) and turns (about 0.82).
std::vector<double> OnsetPhases() {
  std::vector<double> out = {1e-6, 1e-3, 0.999, 1.0 - 1e-6};
  const int grid = 40;
  for (int k = 0; k < grid; ++k) out.push_back((k + 0.5) / grid);
  return out;
}

TEST_P(ChosenStepRestitution, EqualsSpecWithinOnePercentAtEveryOnsetPhase) {
  const Case& c = GetParam();
  ImpactSetup s = MakeSetup(c);
  TimeStepInputs in;
  in.min_radius = s.radius;
  in.materials = {s.material};
  if (c.wall) in.walls = {{s.material, false}};
  in.impact_speed = c.wall ? c.speed : 2.0 * c.speed;
  s.dt = ChooseTimeStep(in).time_step;
  double worst = 0.0, worst_phase = 0.0;
  for (double phase : OnsetPhases()) {
    s.onset_phase = phase;
    const double error = RunImpact(s).velocity_after.z / c.speed / c.restitution - 1.0;
    if (std::abs(error) > std::abs(worst)) {
      worst = error;
      worst_phase = phase;
    }
  }
  EXPECT_LT(std::abs(worst), 0.01) << "worst e / e_spec - 1 = " << worst << " at onset phase "
                                   << worst_phase << " (dt " << s.dt << ")";
}

INSTANTIATE_TEST_SUITE_P(RestitutionsSpeeds, ChosenStepRestitution, ::testing::ValuesIn(Cases()),
                         Name);

// Below e = 0.45 the impact bound takes more steps per contact; at and
// above it the step is the 40-step one, bit for bit (e = 0.5 costs nothing).
TEST(StepsPerImpact, GrowAsTheRestitutionFalls) {
  EXPECT_EQ(StepsPerImpact(1.0), kStepsPerContact);
  EXPECT_EQ(StepsPerImpact(0.5), kStepsPerContact);
  EXPECT_EQ(StepsPerImpact(0.45), kStepsPerContact);
  EXPECT_NEAR(StepsPerImpact(0.3), 57.6, 0.1);
  EXPECT_NEAR(StepsPerImpact(0.2), 83.0, 0.1);
  EXPECT_NEAR(StepsPerImpact(0.1), 154.9, 0.1);
  TimeStepInputs in;
  in.min_radius = 1e-3;
  in.materials = {Letter()};
  in.impact_speed = 10.0;
  const double e_star = EffectiveYoungsModulus(Letter(), Letter());
  const double m_star = 0.5 * 2650.0 * 4.0 / 3.0 * std::numbers::pi * 1e-9;
  const double forty = HertzContactDuration(e_star, 0.5e-3, m_star, 10.0) / 40.0;
  for (double e : {0.45, 0.5, 0.9, 1.0}) {
    in.materials[0].restitution = e;
    EXPECT_DOUBLE_EQ(ChooseTimeStep(in).impact, forty) << e;
  }
  in.materials[0].restitution = 0.1;
  EXPECT_NEAR(ChooseTimeStep(in).impact, forty * 40.0 / 154.9, 1e-3 * forty);
}

}  // namespace
}  // namespace gyrocomp::core::testing
