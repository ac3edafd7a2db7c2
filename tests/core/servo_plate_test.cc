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
