// Guards stop a run with a precise reason instead of returning garbage.
#include <gtest/gtest.h>

#include <cmath>

#include "gyrocomp/core/simulation.h"
#include "gyrocomp/core/timestep.h"
#include "scene_fixtures.h"

namespace gyrocomp::core::testing {
namespace {

TEST(Guards, TooLargeTimeStepTripsAGuardNotANaN) {
  for (double factor : {3.0, 10.0, 100.0}) {
    FreeSceneSpec s = SettlingBox(5);
    s.time_step = factor * RayleighTime(0.8e-3, s.materials[0]);
    const FreeSceneResult r = RunFreeScene(s);
    ASSERT_TRUE(r.failure.has_value()) << "factor " << factor;
    EXPECT_TRUE(r.failure->guard == "overlap" || r.failure->guard == "energy_growth" ||
                r.failure->guard == "non_finite")
        << r.failure->guard;
    EXPECT_GT(r.failure->step, 0);
    EXPECT_NE(r.failure->message.find("step"), std::string::npos);
    EXPECT_LT(r.statistics.steps, static_cast<std::int64_t>(s.duration / s.time_step) + 1);
  }
}

TEST(Guards, OverlapGuardNamesStepTimeValueAndParticle) {
  Material m{"m", 1e7, 0.3, 1000.0, 0.0, 1.0};
  EngineConfig config;
  config.time_step = 1e-6;
  config.guards.check_interval = 1;
  Simulation sim({m}, config);
  sim.AddParticle(0, 1e-3, 0, {0, 0, 0});
  sim.AddParticle(1, 1e-3, 0, {1.8e-3, 0, 0});  // 20% overlap from the start
  sim.Initialize();
  const auto trip = sim.RunUntil(1e-5);
  ASSERT_TRUE(trip.has_value());
  EXPECT_EQ(trip->guard, "overlap");
  EXPECT_EQ(trip->step, 1);
  EXPECT_NEAR(trip->time, 1e-6, 1e-18);
  EXPECT_GT(trip->value, 0.05);
  EXPECT_EQ(trip->limit, 0.05);
  EXPECT_TRUE(trip->particle == 0 || trip->particle == 1);
}

TEST(Guards, OverlapIsCaughtTheStepItHappensNotAtTheNextCheck) {
  Material m{"m", 1e7, 0.3, 1000.0, 0.0, 1.0};
  EngineConfig config;
  config.time_step = 2e-6;
  config.guards.check_interval = 1000;
  Simulation sim({m}, config);
  sim.AddParticle(0, 1e-3, 0, {0, 0, 0}, {5.0, 0, 0});
  sim.AddParticle(1, 1e-3, 0, {2.2e-3, 0, 0}, {-5.0, 0, 0});
  sim.Initialize();
  const auto trip = sim.RunUntil(1e-3);
  ASSERT_TRUE(trip.has_value());
  EXPECT_EQ(trip->guard, "overlap");
  EXPECT_LT(trip->step, 1000);
}

TEST(Guards, LostParticleOutsideTheDomain) {
  Material m;
  EngineConfig config;
  config.time_step = 1e-6;
  config.guards.domain_check = true;
  config.guards.domain_min = {-0.01, -0.01, -0.01};
  config.guards.domain_max = {0.01, 0.01, 0.01};
  Simulation sim({m}, config);
  sim.AddParticle(0, 1e-3, 0, {0, 0, 0}, {100.0, 0, 0});
  sim.Initialize();
  const auto trip = sim.RunUntil(1e-3);
  ASSERT_TRUE(trip.has_value());
  EXPECT_EQ(trip->guard, "particle_lost");
  EXPECT_EQ(trip->particle, 0);
}

TEST(Guards, NonFiniteStateIsCaught) {
  Material m;
  EngineConfig config;
  Simulation sim({m}, config);
  sim.AddParticle(0, 1e-3, 0, {0, 0, 0});
  sim.Initialize();
  sim.particles().velocity[0].x = std::nan("");
  const auto trip = sim.CheckGuards();
  ASSERT_TRUE(trip.has_value());
  EXPECT_EQ(trip->guard, "non_finite");
}

TEST(Guards, KineticEnergyCapForDrivenScenes) {
  Material m;
  EngineConfig config;
  config.guards.kinetic_energy_limit = 1e-9;
  Simulation sim({m}, config);
  sim.AddParticle(0, 1e-3, 0, {0, 0, 0}, {1.0, 0, 0});
  sim.Initialize();
  const auto trip = sim.CheckGuards();
  ASSERT_TRUE(trip.has_value());
  EXPECT_EQ(trip->guard, "kinetic_energy");
}

TEST(Guards, StableSceneTripsNothing) {
  const FreeSceneResult r = RunFreeScene(SettlingBox(5));
  EXPECT_FALSE(r.failure.has_value()) << r.failure->message;
}

}  // namespace
}  // namespace gyrocomp::core::testing
