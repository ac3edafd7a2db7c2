// The stress-controlled plate: on a static packing it must hold the target
// pressure within 1%; the engine's plate force equals the sum of the contact
// forces it exerts.
#include <gtest/gtest.h>

#include <cmath>

#include "gyrocomp/core/insertion.h"
#include "gyrocomp/core/simulation.h"

namespace gyrocomp::core {
namespace {

struct Bed {
  std::unique_ptr<Simulation> sim;
  std::size_t plate = 0;
};

// A box of side L filled at random and settled under gravity; then the lid
// is lowered onto the bed and put under stress control.
Bed MakeBed(double pressure, std::uint64_t seed) {
  const double L = 0.01, r = 1e-3;
  Material m{"soft", 2e8, 0.25, 2650.0, 0.3, 0.5};
  EngineConfig config;
  config.time_step = 2e-6;  // about 0.13 Rayleigh time of the smallest sphere
  config.gravity = {0, 0, -9.81};
  Bed bed;
  bed.sim = std::make_unique<Simulation>(std::vector<Material>{m}, config);
  Random rng(seed);
  InsertionRegion region;
  region.min = {0, 0, 0};
  region.max = {L, L, 3 * L};
  const InsertionResult fill = InsertRandomSpheres(120, 0.8 * r, 1.2 * r, region, rng);
  EXPECT_TRUE(fill.complete);
  double mass = 0.0;
  for (std::size_t k = 0; k < fill.spheres.size(); ++k) {
    bed.sim->AddParticle(static_cast<std::int64_t>(k), fill.spheres[k].radius, 0,
                         fill.spheres[k].position);
    mass += bed.sim->particles().Mass(k);
  }
  bed.sim->AddWall(MakePlane({0, 0, 0}, {0, 0, 1}, 0, 0.3));
  bed.sim->AddWall(MakePlane({0, 0, 0}, {1, 0, 0}, 0, 0.3));
  bed.sim->AddWall(MakePlane({L, 0, 0}, {-1, 0, 0}, 0, 0.3));
  bed.sim->AddWall(MakePlane({0, 0, 0}, {0, 1, 0}, 0, 0.3));
  bed.sim->AddWall(MakePlane({0, L, 0}, {0, -1, 0}, 0, 0.3));
  bed.plate = bed.sim->AddWall(MakePlane({0, 0, 4 * L}, {0, 0, -1}, 0, 0.3));
  bed.sim->Initialize();
  const auto settled = bed.sim->RunUntil(0.15);
  EXPECT_FALSE(settled.has_value()) << settled->message;
  double top = 0.0;
  const Particles& p = bed.sim->particles();
  for (std::size_t i = 0; i < p.size(); ++i) top = std::max(top, p.position[i].z + p.radius[i]);
  Wall& lid = bed.sim->walls()[bed.plate];
  lid.point.z = top;
  lid.servo = ServoControl{pressure, L * L, 5.0 * mass, 1.0};
  return bed;
}

// The law alone (ServoLaw), against M s'' = sigma A - F - c s' + I worked by hand.
ServoControl Control() {
  ServoControl s;
  s.target_pressure = 1e4;  // 1 N on 1e-4 m^2
  s.area = 1e-4;
  s.mass = 0.5;
  s.damping_ratio = 0.5;
  return s;
}

TEST(ServoLaw, AFreePlateAcceleratesUnderTheTargetForce) {
  const ServoState next = ServoLaw(Control(), {0.2, 0.0}, 0.0, 0.0, 1.0, 1e-3);
  EXPECT_DOUBLE_EQ(next.speed, 0.2 + 1e-3 * 1.0 / 0.5);
  EXPECT_EQ(next.integral, 0.0);  // no damper, no bias to take back
}

TEST(ServoLaw, ABalancedPlateIsDampedByTheContactsStiffness) {
  const double k = 2e5, c = 2.0 * 0.5 * std::sqrt(0.5 * k);
  const ServoState next = ServoLaw(Control(), {0.01, 0.0}, 1.0, k, 1.0, 1e-4);
  EXPECT_NEAR(next.speed, 0.01 - 1e-4 * c * 0.01 / 0.5, 1e-15);
  EXPECT_EQ(next.integral, 0.0);  // the load is on target
}

TEST(ServoLaw, TheIntegralTakesUpTheErrorAfterTheRampAndStopsAtTheTarget) {
  ServoControl s = Control();
  s.ramp_start = 0.0;
  s.ramp_time = 0.5;
  const double k = 2e5, c = 2.0 * 0.5 * std::sqrt(0.5 * k);
  // During the ramp: the target grows linearly, the integral rests.
  const ServoState ramping = ServoLaw(s, {0.0, 0.0}, 0.0, k, 0.25, 1e-4);
  EXPECT_DOUBLE_EQ(ramping.speed, 1e-4 * 0.5 / 0.5);
  EXPECT_EQ(ramping.integral, 0.0);
  // After it: a load 0.2 N short adds gain x 0.2 N, gain = dt/2 c / (3 M).
  const ServoState after = ServoLaw(s, {0.0, 0.0}, 0.8, k, 1.0, 1e-4);
  EXPECT_NEAR(after.integral, 1e-4 * c / (kServoIntegralTime * 0.5) * 0.2, 1e-15);
  // Clamped at the target force however long the error lasts.
  ServoState wound{0.0, 0.99};
  for (int i = 0; i < 1000; ++i) wound = ServoLaw(s, {0.0, wound.integral}, 0.0, k, 1.0, 1e-4);
  EXPECT_EQ(wound.integral, 1.0);
}

TEST(ServoLaw, TheWallsKickIsTheLawAlongItsNormal) {
  Wall w = MakePlane({0, 0, 1}, {0, 0, -1}, 0, 0.3);
  w.servo = Control();
  w.velocity = {0, 0, -0.3};  // 0.3 m/s along the normal
  w.normal_load = 0.4;
  w.contact_stiffness = 1e5;
  w.servo_integral = 0.05;
  const ServoState expected = ServoLaw(*w.servo, {0.3, 0.05}, 0.4, 1e5, 2.0, 1e-4);
  ServoHalfKick(w, 2.0, 1e-4);
  EXPECT_EQ(w.velocity.z, -expected.speed);
  EXPECT_EQ(w.velocity.x, 0.0);
  EXPECT_EQ(w.servo_integral, expected.integral);
}

TEST(ServoPlate, HoldsTargetPressureOnAStaticPacking) {
  for (double pressure : {2e3, 2e4}) {
    Bed bed = MakeBed(pressure, 7);
    Simulation& sim = *bed.sim;
    const auto trip = sim.RunUntil(sim.time() + 0.15);
    ASSERT_FALSE(trip.has_value()) << trip->message;
    // Static packing by now: measure the mean over the next 0.05 s.
    double sum = 0.0, travel = sim.walls()[bed.plate].point.z;
    int samples = 0;
    for (int k = 0; k < 500; ++k) {
      ASSERT_FALSE(sim.RunUntil(sim.time() + 1e-4).has_value());
      sum += ServoPressure(sim.walls()[bed.plate]);
      ++samples;
    }
    travel -= sim.walls()[bed.plate].point.z;
    const double mean = sum / samples;
    EXPECT_NEAR(mean / pressure, 1.0, 0.01) << "pressure " << pressure;
    EXPECT_LT(std::abs(travel), 1e-5) << "the plate should be at rest";
    EXPECT_GT(sim.walls()[bed.plate].contacts, 3);
  }
}

TEST(ServoPlate, PlateLoadIsTheSumOfItsContactForces) {
  Bed bed = MakeBed(2e4, 11);
  Simulation& sim = *bed.sim;
  const auto trip = sim.RunUntil(sim.time() + 0.05);
  ASSERT_FALSE(trip.has_value()) << trip->message;
  const Wall& lid = sim.walls()[bed.plate];
  // Newton's third law: the load on the plate is minus what it pushes with.
  EXPECT_NEAR(lid.normal_load, -Dot(lid.load, lid.normal), 1e-9 * lid.normal_load);
  EXPECT_GT(lid.normal_load, 0.0);
}

}  // namespace
}  // namespace gyrocomp::core
