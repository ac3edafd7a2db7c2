// Damped normal impacts: the measured restitution equals the spec's e for e
// from 0.1 to 1 and impact speeds over three decades: within 1% for a
// resolved contact, and at the time step the engine chooses within 1% on
// average over where in a step the contact begins (and 4% for any one impact).
#include <gtest/gtest.h>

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
  for (double e : {0.1, 0.3, 0.5, 0.7, 0.9, 1.0}) {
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

TEST_P(ChosenStepRestitution, EqualsSpecOnAverage) {
  const Case& c = GetParam();
  ImpactSetup s = MakeSetup(c);
  TimeStepInputs in;
  in.min_radius = s.radius;
  in.materials = {s.material};
  in.impact_speed = c.wall ? c.speed : 2.0 * c.speed;
  s.dt = ChooseTimeStep(in).time_step;
  double sum = 0.0;
  const int phases = 10;
  for (int k = 0; k < phases; ++k) {
    s.onset_phase = (k + 0.5) / phases;
    const double e = RunImpact(s).velocity_after.z / c.speed;
    EXPECT_NEAR(e / c.restitution, 1.0, 0.04) << "phase " << s.onset_phase << ": e = " << e;
    sum += e;
  }
  EXPECT_NEAR(sum / phases / c.restitution, 1.0, 0.01) << "mean e = " << sum / phases;
}

INSTANTIATE_TEST_SUITE_P(RestitutionsSpeeds, ChosenStepRestitution, ::testing::ValuesIn(Cases()),
                         Name);

}  // namespace
}  // namespace gyrocomp::core::testing
