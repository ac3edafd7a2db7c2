// The same spec and seed give bit-identical results; another seed does not.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "scene_fixtures.h"

namespace gyrocomp::core::testing {
namespace {

bool BitIdentical(const Vec3& a, const Vec3& b) { return std::memcmp(&a, &b, sizeof(Vec3)) == 0; }

void ExpectIdentical(const FreeSceneResult& a, const FreeSceneResult& b) {
  ASSERT_EQ(a.final_state.size(), b.final_state.size());
  for (std::size_t k = 0; k < a.final_state.size(); ++k) {
    EXPECT_TRUE(BitIdentical(a.final_state[k].position, b.final_state[k].position)) << k;
    EXPECT_TRUE(BitIdentical(a.final_state[k].velocity, b.final_state[k].velocity)) << k;
    EXPECT_TRUE(BitIdentical(a.final_state[k].angular_velocity, b.final_state[k].angular_velocity));
  }
  ASSERT_EQ(a.trajectory.size(), b.trajectory.size());
  for (std::size_t k = 0; k < a.trajectory.size(); ++k) {
    EXPECT_TRUE(BitIdentical(a.trajectory[k].position, b.trajectory[k].position)) << k;
  }
  ASSERT_EQ(a.walls.size(), b.walls.size());
  for (std::size_t w = 0; w < a.walls.size(); ++w) {
    EXPECT_TRUE(BitIdentical(a.walls[w].load, b.walls[w].load));
    EXPECT_TRUE(BitIdentical(a.walls[w].point, b.walls[w].point));
  }
  EXPECT_EQ(a.statistics.steps, b.statistics.steps);
  EXPECT_EQ(a.statistics.neighbor_builds, b.statistics.neighbor_builds);
}

TEST(Determinism, SameSeedIsBitIdentical) {
  const FreeSceneResult a = RunFreeScene(SettlingBox(42));
  const FreeSceneResult b = RunFreeScene(SettlingBox(42));
  ASSERT_FALSE(a.failure.has_value()) << a.failure->message;
  EXPECT_GT(a.statistics.neighbor_builds, 1u);
  EXPECT_GT(a.contacts.particle_contacts, 0);
  ExpectIdentical(a, b);
}

TEST(Determinism, AnotherSeedGivesAnotherPacking) {
  const FreeSceneResult a = RunFreeScene(SettlingBox(42));
  const FreeSceneResult b = RunFreeScene(SettlingBox(43));
  ASSERT_EQ(a.final_state.size(), b.final_state.size());
  EXPECT_FALSE(BitIdentical(a.final_state[0].position, b.final_state[0].position));
}

TEST(FreeScene, TrajectorySamplesAtTheRequestedInterval) {
  const FreeSceneResult r = RunFreeScene(SettlingBox(1));
  // t = 0, then every 5 ms to 30 ms: 7 samples of 3 particles.
  ASSERT_EQ(r.trajectory.size(), 21u);
  // Samples fall on steps: within half a step of the requested times.
  const double dt = r.statistics.time_step.time_step;
  for (std::size_t k = 0; k < r.trajectory.size(); ++k) {
    EXPECT_NEAR(r.trajectory[k].time, 0.005 * static_cast<double>(k / 3), 0.5 * dt + 1e-15);
  }
  EXPECT_EQ(r.final_state.size(), 80u);
  EXPECT_GT(r.statistics.ns_per_particle_step, 0.0);
  // A 2 cm fall onto a soft floor: the impact limit binds.
  EXPECT_EQ(r.statistics.time_step.binding, "impact");
}

// Rows fall on steps, so an interval shorter than the step cannot have a
// row of its own: each step is sampled once, never twice at the same time.
TEST(FreeScene, TrajectoryIntervalShorterThanTheStepGivesOneRowPerStep) {
  for (double fraction : {0.3, 0.999, 1.0, 1.7}) {
    FreeSceneSpec spec = TwoSpheres(0.5);
    spec.time_step = 1e-6;
    spec.duration = 2e-4;
    spec.output.trajectory_interval = fraction * spec.time_step;
    const FreeSceneResult r = RunFreeScene(spec);
    ASSERT_FALSE(r.failure.has_value());
    const std::size_t ids = spec.output.trajectory_particles.size();
    ASSERT_EQ(r.trajectory.size() % ids, 0u);
    for (std::size_t k = ids; k < r.trajectory.size(); ++k) {
      const double before = r.trajectory[k - ids].time;
      ASSERT_GT(r.trajectory[k].time, before + 0.5 * spec.time_step)
          << "interval " << fraction << " dt, row " << k;
    }
    const auto rows = static_cast<std::int64_t>(r.trajectory.size() / ids);
    if (fraction <= 1.0) {
      EXPECT_EQ(rows, r.statistics.steps + 1) << fraction;  // the start, then every step
    } else {
      EXPECT_LT(rows, r.statistics.steps) << fraction;
    }
    EXPECT_NEAR(r.trajectory.back().time, spec.duration, 0.5 * spec.time_step);
  }
}

TEST(FreeScene, CancellationStopsTheRun) {
  int polls = 0;
  const FreeSceneResult r = RunFreeScene(SettlingBox(1), [&] { return ++polls >= 3; });
  EXPECT_TRUE(r.cancelled);
  EXPECT_FALSE(r.failure.has_value());
  EXPECT_EQ(polls, 3);
  EXPECT_LT(r.statistics.simulated_time, SettlingBox(1).duration);
}

TEST(FreeScene, TwoSpheresReboundWithTheRestitution) {
  const FreeSceneResult r = RunFreeScene(TwoSpheres(0.5));
  ASSERT_FALSE(r.failure.has_value());
  ASSERT_EQ(r.trajectory.size(), 4u);  // start and end, two particles
  EXPECT_NEAR(r.trajectory[2].velocity.x / -0.5, 0.5, 0.02);
  EXPECT_NEAR(r.trajectory[3].velocity.x / 0.5, 0.5, 0.02);
}

// The spec's `rigid` reaches the walls: a sphere thrown on a rigid floor
// sinks in 2^(-2/5) as deep as on an elastic floor of its material (E*
// twice as large), the step shrinks to resolve it, and both rebound with e.
TEST(FreeScene, RigidPlaneStiffensTheContact) {
  auto drop = [](bool rigid) {
    FreeSceneSpec s;
    s.materials = {Material{}};
    ParticleSpec p;
    p.radius = 1e-3;
    p.position = {0, 0, 1.01e-3};
    p.velocity = {0, 0, -1.0};
    s.particles = {p};
    PlaneSpec floor;
    floor.rigid = rigid;
    s.planes = {floor};
    s.impact_speed = 1.0;
    s.duration = 4e-5;
    s.output.trajectory_particles = {0};
    s.output.trajectory_interval = 1e-8;  // every step
    return RunFreeScene(s);
  };
  auto peak_overlap = [](const FreeSceneResult& r) {
    double peak = 0.0;
    for (const ParticleState& row : r.trajectory) peak = std::max(peak, 1e-3 - row.position.z);
    return peak;
  };
  const FreeSceneResult elastic = drop(false);
  const FreeSceneResult rigid = drop(true);
  ASSERT_FALSE(elastic.failure.has_value());
  ASSERT_FALSE(rigid.failure.has_value());
  EXPECT_NEAR(peak_overlap(rigid) / peak_overlap(elastic), std::pow(2.0, -0.4), 0.005);
  EXPECT_LT(rigid.statistics.time_step.impact, elastic.statistics.time_step.impact);
  EXPECT_NEAR(rigid.trajectory.back().velocity.z, 0.5, 0.005);
  EXPECT_NEAR(elastic.trajectory.back().velocity.z, 0.5, 0.005);
}

}  // namespace
}  // namespace gyrocomp::core::testing
