// The time step: Rayleigh time formula, the Hertz helpers against the
// classical closed forms, and the binding limit that is reported.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "gyrocomp/core/timestep.h"

namespace gyrocomp::core {
namespace {

TEST(TimeStep, RayleighTimeOfTheLettersSphere) {
  const Material m;  // 30 GPa, 0.2, 2650
  const double g = 30e9 / 2.4;
  const double expected = std::numbers::pi * 0.8e-3 * std::sqrt(2650.0 / g) / (0.1631 * 0.2 + 0.8766);
  EXPECT_NEAR(RayleighTime(0.8e-3, m), expected, 1e-20);
  EXPECT_NEAR(RayleighTime(0.8e-3, m), 1.2727e-6, 1e-9);
}

TEST(TimeStep, HertzHelpersMatchTheClassicalConstant) {
  // t_c = 2.868 (m*^2 / (R* E*^2 v))^(1/5).
  const double e = 1.5e10, r = 5e-4, m = 5e-6, v = 0.7;
  EXPECT_NEAR(HertzContactDuration(e, r, m, v) / (2.868 * std::pow(m * m / (r * e * e * v), 0.2)),
              1.0, 2e-4);
}

TEST(TimeStep, RayleighBindsForDryScenes) {
  TimeStepInputs in;
  in.min_radius = 0.8e-3;
  in.materials = {Material{}};
  in.impact_speed = 0.1;
  const TimeStepLimits t = ChooseTimeStep(in);
  EXPECT_EQ(t.binding, "rayleigh");
  EXPECT_NEAR(t.time_step, 0.15 * RayleighTime(0.8e-3, Material{}), 1e-20);
  EXPECT_TRUE(std::isinf(t.lubrication));
}

TEST(TimeStep, FastImpactsAndHeavyLoadsAndThickFluidsBind) {
  TimeStepInputs in;
  in.min_radius = 0.8e-3;
  in.materials = {Material{}};
  in.impact_speed = 50.0;
  EXPECT_EQ(ChooseTimeStep(in).binding, "impact");
  in.impact_speed = 0.1;
  in.contact_force = 1e4;
  EXPECT_EQ(ChooseTimeStep(in).binding, "loaded");
  in.contact_force = 0.0;
  in.lubrication = {1e3, 2e-3, 1e-6, false};
  const TimeStepLimits t = ChooseTimeStep(in);
  EXPECT_EQ(t.binding, "lubrication");
  // dt < 2 m* / sum(c), with a factor 2 margin.
  const double r_star = 0.4e-3;
  const double m_star = 0.5 * 2650.0 * 4.0 / 3.0 * std::numbers::pi * std::pow(0.8e-3, 3);
  const double c = 12 * 6 * std::numbers::pi * 1e3 * r_star * r_star / 1e-6;
  EXPECT_NEAR(t.time_step, m_star / c, 1e-6 * m_star / c);
}

// A sphere on a wall: R* = R, m* = m. On a rigid wall E* = E / (1 - nu^2),
// twice the pair's, so its contact lasts 2^(-1/5) of two spheres' at the
// same speed and binds; a wall of the spheres' own material lasts 2^(1/5)
// longer and does not.
TEST(TimeStep, RigidWallsBindTheImpactBound) {
  TimeStepInputs in;
  in.min_radius = 0.8e-3;
  in.materials = {Material{}};
  in.impact_speed = 50.0;
  const double pair = ChooseTimeStep(in).impact;
  in.walls = {{Material{}, false}};
  EXPECT_EQ(ChooseTimeStep(in).impact, pair);
  in.walls = {{Material{}, false}, {Material{}, true}};
  EXPECT_NEAR(ChooseTimeStep(in).impact / pair, std::pow(2.0, -0.2), 1e-12);
  // The wall's restitution mixes with the particle's and sets the steps.
  Material lossy;
  lossy.restitution = 0.1;
  in.walls = {{lossy, true}};
  const double mixed = std::sqrt(0.5 * 0.1);
  EXPECT_NEAR(ChooseTimeStep(in).impact / pair,
              std::pow(2.0, -0.2) * kStepsPerContact / StepsPerImpact(mixed), 1e-12);
}

}  // namespace
}  // namespace gyrocomp::core
