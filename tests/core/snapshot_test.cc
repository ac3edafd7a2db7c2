// Snapshots (core/include/gyrocomp/core/snapshot.h): what they hold against
// the state they were taken from, that taking them changes no bit of a run,
// and that a run resumed from a checkpoint takes the same ones again.
#include "gyrocomp/core/snapshot.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <map>
#include <string>

#include "gyrocomp/core/free_scene.h"
#include "gyrocomp/core/gyratory_scene.h"
#include "gyrocomp/core/hertz_mindlin.h"
#include "gyrocomp/core/simulation.h"
#include "gyrocomp/core/validation.h"

namespace gyrocomp::core {
namespace {

TEST(Snapshot, TwoTouchingSpheresAtRest) {
  // No gravity, no motion: the only force is the Hertz contact, so the
  // snapshot's contact force, the force on each sphere and the coordination
  // are known exactly.
  Simulation sim({Material{}}, EngineConfig{});
  const double r = 1e-3, overlap = 2e-6;
  // Added in reverse id order: the snapshot lists them by id.
  sim.AddParticle(7, r, 0, {r - 0.5 * overlap, 0, 0});
  sim.AddParticle(3, r, 0, {-r + 0.5 * overlap, 0, 0});
  sim.AddParticle(9, r, 0, {0, 0, 0.01});  // alone
  sim.Initialize();
  const Snapshot s = CaptureSnapshot(sim);
  ASSERT_EQ(s.id.size(), 3u);
  EXPECT_EQ(s.id, (std::vector<std::int64_t>{3, 7, 9}));
  EXPECT_EQ(s.coordination, (std::vector<int>{1, 1, 0}));
  ASSERT_EQ(s.contacts.size(), 1u);
  EXPECT_EQ(s.contacts[0].first, 0u);
  EXPECT_EQ(s.contacts[0].second, 1u);
  const double expected =
      HertzNormalStiffness(sim.PairParams(0, 0).effective_youngs, 0.5 * r) * std::pow(overlap, 1.5);
  EXPECT_NEAR(s.contacts[0].normal_force, expected, 1e-6 * expected);
  // The force on each sphere is that contact force, pushing them apart.
  EXPECT_NEAR(s.force[0].x, -expected, 1e-6 * expected);
  EXPECT_NEAR(s.force[1].x, expected, 1e-6 * expected);
  EXPECT_EQ(s.force[2].x, 0.0);
  EXPECT_DOUBLE_EQ(s.position[2].z, 0.01);
  EXPECT_TRUE(s.planes.empty());
  EXPECT_TRUE(s.cylinders.empty());
}

TEST(Snapshot, ScheduleIsSortedWithoutRepeatsAndCapped) {
  EXPECT_EQ(SnapshotSchedule({0.3, 0.1, 0.1}, 0.0, 1.0), (std::vector<double>{0.1, 0.3}));
  const std::vector<double> mixed = SnapshotSchedule({0.25}, 0.1, 0.3);
  const std::vector<double> expected = {0.0, 0.1, 0.2, 0.25, 0.3};  // 3 x 0.1 is 0.3 within a bit
  ASSERT_EQ(mixed.size(), expected.size());
  for (std::size_t k = 0; k < mixed.size(); ++k) EXPECT_NEAR(mixed[k], expected[k], 1e-15);
  EXPECT_EQ(SnapshotSchedule({}, 1e-6, 0.0).size(), static_cast<std::size_t>(kMaxSnapshots));
}

// 150 spheres, softened, 0.02 s of gyration: about a second.
GyratorySpec Small() {
  GyratorySpec s;
  s.particle_count = 150;
  s.mold_diameter = 16e-3;
  s.stiffness_scale = 0.005;
  s.pressure = 1e4;
  s.gyration_speed = 100.0 / 60.0;
  s.lubrication.viscosity = 0.0;
  s.duration = 0.02;
  s.sample_interval = 0.002;
  s.settle_energy_ratio = 1e-3;
  s.settle_max_time = 0.1;
  s.load_time = 0.005;
  return s;
}

void ExpectSameSamples(const GyratoryResult& a, const GyratoryResult& b) {
  ASSERT_EQ(a.samples.size(), b.samples.size());
  for (std::size_t k = 0; k < a.samples.size(); ++k) {
    // Bit for bit, NaN core fractions included.
    EXPECT_EQ(std::memcmp(&a.samples[k], &b.samples[k], sizeof(CompactionSample)), 0) << "sample " << k;
  }
}

TEST(Snapshot, GyratoryRunTakesThemWithoutChangingABit) {
  GyratorySpec with = Small();
  with.snapshot_stages = true;
  with.snapshot_interval = 0.01;
  with.snapshot_times = {0.005};
  ASSERT_TRUE(ValidateGyratory(with).empty()) << FormatViolations(ValidateGyratory(with));
  std::vector<Snapshot> snapshots;
  GyratoryHooks hooks;
  hooks.on_snapshot = [&](const Snapshot& s) { snapshots.push_back(s); };
  const GyratoryResult taken = RunGyratory(with, hooks);
  const GyratoryResult plain = RunGyratory(Small());
  ASSERT_FALSE(taken.failure);
  ExpectSameSamples(taken, plain);

  // fill, settle, tilt, then t = 0, 0.005, 0.01, 0.02.
  ASSERT_EQ(snapshots.size(), 7u);
  const std::vector<std::string> stages = {"fill", "settle", "tilt", "load_and_gyrate",
                                           "load_and_gyrate", "load_and_gyrate", "load_and_gyrate"};
  const std::vector<double> scheduled = {0.0, 0.005, 0.01, 0.02};
  const double dt = taken.statistics.time_step.time_step;
  for (std::size_t k = 0; k < snapshots.size(); ++k) {
    const Snapshot& s = snapshots[k];
    EXPECT_EQ(s.index, static_cast<int>(k));
    EXPECT_EQ(s.stage, stages[k]);
    EXPECT_EQ(s.id.size(), 150u);
    ASSERT_EQ(s.planes.size(), 2u);
    ASSERT_EQ(s.cylinders.size(), 1u);
    EXPECT_EQ(s.planes[0].name, "bottom_plate");
    EXPECT_EQ(s.planes[1].name, "top_plate");
    EXPECT_EQ(s.cylinders[0].name, "mold");
    // The mold is drawn between the plates.
    const SnapshotCylinder& mold = s.cylinders[0];
    EXPECT_NEAR((mold.center + mold.axis * mold.bottom).z, s.planes[0].point.z, 1e-9);
    EXPECT_NEAR((mold.center + mold.axis * mold.top).z, s.planes[1].point.z, 1e-9);
    for (std::size_t i = 0; i < s.id.size(); ++i) {
      EXPECT_EQ(s.id[i], static_cast<std::int64_t>(i));
      EXPECT_GT(s.position[i].z, s.planes[0].point.z);
      EXPECT_LT(s.position[i].z, s.planes[1].point.z);
    }
    if (k >= 3) {
      EXPECT_NEAR(s.time, scheduled[k - 3], 0.51 * dt);
      EXPECT_EQ(s.scheduled_time, scheduled[k - 3]);
    }
  }
  // The fill has no contacts; the loaded packing has many, each counted twice in the coordination.
  EXPECT_TRUE(snapshots[0].contacts.empty());
  const Snapshot& loaded = snapshots.back();
  EXPECT_GT(loaded.contacts.size(), 150u);
  int coordination = 0;
  for (int c : loaded.coordination) coordination += c;
  EXPECT_EQ(coordination, 2 * static_cast<int>(loaded.contacts.size()));
  // The sample's coordination number is the same count.
  EXPECT_NEAR(taken.samples.back().coordination, coordination / 150.0, 1e-12);
}

TEST(Snapshot, ResumedRunTakesTheLaterOnesAgainUnderTheSameIndex) {
  GyratorySpec spec = Small();
  spec.snapshot_interval = 0.004;
  std::map<int, Snapshot> straight;
  GyratoryHooks hooks;
  std::string checkpoint;
  bool taken = false;
  hooks.on_snapshot = [&](const Snapshot& s) { straight[s.index] = s; };
  hooks.checkpoint_due = [&] { return !taken && !straight.empty() && straight.rbegin()->second.time > 0.006; };
  hooks.on_checkpoint = [&](std::string state, std::size_t) {
    checkpoint = std::move(state);
    taken = true;
  };
  RunGyratory(spec, hooks);
  ASSERT_TRUE(taken);
  ASSERT_EQ(straight.size(), 6u);  // 0, 0.004, ..., 0.02

  std::map<int, Snapshot> resumed;
  GyratoryHooks again;
  again.on_snapshot = [&](const Snapshot& s) { resumed[s.index] = s; };
  RunGyratory(spec, again, &checkpoint);
  // The checkpoint came after the one at 0.008 was due: 0.012 on are taken again.
  ASSERT_FALSE(resumed.empty());
  EXPECT_EQ(resumed.begin()->first, 3);
  EXPECT_EQ(resumed.rbegin()->first, 5);
  for (const auto& [index, s] : resumed) {
    const Snapshot& t = straight.at(index);
    EXPECT_EQ(s.time, t.time);
    ASSERT_EQ(s.position.size(), t.position.size());
    EXPECT_EQ(std::memcmp(s.position.data(), t.position.data(), s.position.size() * sizeof(Vec3)), 0);
    EXPECT_EQ(s.contacts.size(), t.contacts.size());
  }
}

TEST(Snapshot, FreeSceneTakesThemAtItsTimes) {
  FreeSceneSpec spec;
  spec.materials = {Material{}};
  ParticleSpec a;
  a.radius = 1e-3;
  a.position = {0, 0, 0.01};
  spec.particles = {a};
  PlaneSpec floor;
  spec.planes = {floor};
  spec.gravity = {0, 0, -9.81};
  spec.duration = 0.02;
  spec.output.snapshot_times = {0.01};
  spec.output.snapshot_interval = 0.02;
  ASSERT_TRUE(ValidateFreeScene(spec).empty());
  std::vector<Snapshot> snapshots;
  const FreeSceneResult with =
      RunFreeScene(spec, {}, [&](const Snapshot& s) { snapshots.push_back(s); });
  const FreeSceneResult without = RunFreeScene(spec);
  EXPECT_EQ(with.statistics.steps, without.statistics.steps);
  ASSERT_EQ(snapshots.size(), 3u);  // 0, 0.01, 0.02
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_EQ(snapshots[k].stage, "free_scene");
    EXPECT_NEAR(snapshots[k].time, 0.01 * static_cast<double>(k), 1e-6);
  }
  // Free fall: z = 0.01 - g t^2 / 2 at 0.01 s.
  EXPECT_NEAR(snapshots[1].position[0].z, 0.01 - 0.5 * 9.81 * 1e-4, 1e-6);
  ASSERT_EQ(snapshots[0].planes.size(), 1u);
  EXPECT_EQ(snapshots[0].planes[0].name, "plane[0]");
}

TEST(Snapshot, BadFieldsAreNamedWithTheirRange) {
  GyratorySpec spec = Small();
  spec.snapshot_interval = -1.0;
  spec.snapshot_times = {0.01, NAN};
  const std::string text = FormatViolations(ValidateGyratory(spec));
  EXPECT_NE(text.find("gyratory.snapshot_interval = -1: allowed >= 0 and <= 10000 s (0: none)"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("gyratory.snapshot_times[1] = nan"), std::string::npos) << text;
  spec = Small();
  spec.snapshot_interval = 1e-6;  // 20000 of them in 0.02 s
  const std::string many = FormatViolations(ValidateGyratory(spec));
  EXPECT_NE(many.find("gyratory.snapshot_interval = 1e-06: allowed >= 2e-05 s (at most 1000 snapshots)"),
            std::string::npos)
      << many;

  FreeSceneSpec free;
  free.duration = 1.0;
  free.output.snapshot_interval = 1e-4;
  const std::string text_free = FormatViolations(ValidateFreeScene(free));
  EXPECT_NE(text_free.find("free_scene.output.snapshot_interval = 0.0001: allowed >= duration / 1000"),
            std::string::npos)
      << text_free;
}

}  // namespace
}  // namespace gyrocomp::core
