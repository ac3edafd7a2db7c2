// The threaded force pass: the same forces as one thread (to rounding),
// bit-identical results run after run and for any team size, and the blocks
// of work shared out among the members.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <thread>

#include "parallel/block_claims.h"
#include "parallel/fluid_load.h"
#include "gyrocomp/core/random.h"
#include "gyrocomp/core/simulation.h"
#include "gyrocomp/core/thread_team.h"
#include "parallel/zeroed_buffer.h"
#include "scene_fixtures.h"

namespace gyrocomp::core::testing {
namespace {

std::unique_ptr<Simulation> Lattice(int threads) {
  Material m{"m", 1e7, 0.25, 2650.0, 0.4, 0.6};
  EngineConfig config;
  config.time_step = 2e-7;
  config.threads = threads;
  config.min_pairs_per_thread = 0;  // the team even for this small lattice
  config.lubrication = {0.1, 2e-3, 2e-4, false};
  auto sim = std::make_unique<Simulation>(std::vector<Material>{m}, config);
  Random rng(11);
  const double r = 1e-3, spacing = 1.99 * r;
  std::int64_t id = 0;
  for (int ix = 0; ix < 9; ++ix)
    for (int iy = 0; iy < 9; ++iy)
      for (int iz = 0; iz < 9; ++iz) {
        const Vec3 x{ix * spacing, iy * spacing, iz * spacing};
        const Vec3 v{rng.Uniform(-0.05, 0.05), rng.Uniform(-0.05, 0.05), rng.Uniform(-0.05, 0.05)};
        sim->AddParticle(id++, r * rng.Uniform(0.97, 1.03), 0, x, v, {0, rng.Uniform(-9, 9), 0});
      }
  sim->AddWall(MakePlane({0, 0, -1e-3}, {0, 0, 1}, 0, 0.3));
  sim->AddWall(MakeCylinder({8e-3, 8e-3, 0}, {0, 0, 1}, 9.5e-3, 0, 0.3));
  sim->Initialize();
  return sim;
}

TEST(ThreadTeam, RunsEveryMemberAndMeetsAtTheBarrier) {
  ThreadTeam team(3);
  std::vector<int> before(3, 0), after(3, 0);
  for (int round = 0; round < 100; ++round) {
    team.Run([&](int m) {
      before[m] = round;
      team.Sync(m);
      // Everyone has written `before` for this round.
      for (int k = 0; k < 3; ++k) after[m] += before[k] == round ? 1 : 0;
    });
  }
  for (int m = 0; m < 3; ++m) EXPECT_EQ(after[m], 300);
}

// The waits are counted where they happen: a member held up before the
// barrier makes the others wait there, and member 0 held up after it makes
// the workers wait for the next run.
TEST(ThreadTeam, CountsEachMembersWaits) {
  using std::chrono::milliseconds;
  ThreadTeam team(2);
  team.Run([&](int m) {
    if (m == 1) std::this_thread::sleep_for(milliseconds(50));
    team.Sync(m);
    if (m == 0) std::this_thread::sleep_for(milliseconds(50));
  });
  team.Run([](int) {});
  const std::vector<TeamWaits> waits = team.waits();
  ASSERT_EQ(waits.size(), 2u);
  EXPECT_GE(waits[0].barrier_ns, 40'000'000);
  EXPECT_LT(waits[1].barrier_ns, 40'000'000);
  EXPECT_GE(waits[1].run_ns, 40'000'000);  // member 0's sleep after the barrier
}

// Every block is worked exactly once per run, whoever claims it; a member
// held up at the start finds the others have done its own group.
TEST(BlockClaims, EveryBlockOnceAndASlowMemberIsHelped) {
  constexpr int kMembers = 3;
  constexpr std::size_t kBlocks = 10;
  ThreadTeam team(kMembers);
  BlockClaims claims;
  for (int round = 0; round < 50; ++round) {
    std::vector<std::atomic<int>> worked(kBlocks);
    std::vector<int> by(kBlocks, -1);
    claims.Reset(kBlocks, kMembers);
    const bool hold_up = round % 10 == 0;
    team.Run([&](int m) {
      if (hold_up && m == 0) std::this_thread::sleep_for(std::chrono::milliseconds(200));
      claims.ForEach(m, [&](std::size_t b) {
        worked[b].fetch_add(1);
        by[b] = m;
      });
    });
    for (std::size_t b = 0; b < kBlocks; ++b) EXPECT_EQ(worked[b].load(), 1) << round << " " << b;
    if (hold_up) {
      // Member 0's own group is blocks 0..2 (10 * 1 / 3 = 3).
      for (std::size_t b = 0; b < 3; ++b) EXPECT_NE(by[b], 0) << round << " " << b;
    }
  }
}

// One member alone: its own group upwards, then the rest, in order.
TEST(BlockClaims, AMemberGoesUpOrDownFromItsGroup) {
  BlockClaims claims;
  std::vector<std::size_t> order;
  claims.Reset(6, 2);
  claims.ForEach(0, [&](std::size_t b) { order.push_back(b); });
  EXPECT_EQ(order, (std::vector<std::size_t>{0, 1, 2, 3, 4, 5}));
  order.clear();
  claims.Reset(6, 2);
  claims.ForEach(1, [&](std::size_t b) { order.push_back(b); });
  EXPECT_EQ(order, (std::vector<std::size_t>{5, 4, 3, 2, 1, 0}));
}

TEST(ZeroedBuffer, StartsZeroAndKeepsItsEntriesUntilTheSizeChanges) {
  ZeroedBuffer buffer;
  buffer.Resize(100000);
  ASSERT_EQ(buffer.size(), 100000u);
  for (std::size_t i = 0; i < buffer.size(); i += 997) {
    EXPECT_EQ(buffer.data()[i].x, 0.0);
    EXPECT_EQ(buffer.data()[i].z, 0.0);
  }
  buffer.data()[5] = {1.0, 2.0, 3.0};
  buffer.Resize(100000);
  EXPECT_EQ(buffer.data()[5].y, 2.0);
  buffer.Resize(7);
  EXPECT_EQ(buffer.data()[5].y, 0.0);
}

// The vector loops add a whole FluidLoad with aligned 64-byte loads and
// stores: every size must give a 64-byte aligned, zero array.
TEST(ZeroedBuffer, FluidLoadsAreAlignedToTheirCacheLineAndZero) {
  for (std::size_t n : {1u, 3u, 100u, 5000u, 100000u}) {
    ZeroedArray<FluidLoad> loads;
    loads.Resize(n);
    ASSERT_EQ(loads.size(), n);
    EXPECT_EQ(reinterpret_cast<std::uintptr_t>(loads.data()) % 64, 0u) << n;
    for (std::size_t i = 0; i < n; i += 1 + n / 16) {
      const FluidLoad& f = loads.data()[i];
      EXPECT_EQ(f.force.x, 0.0);
      EXPECT_EQ(f.force_pad, 0.0);
      EXPECT_EQ(f.torque.z, 0.0);
      EXPECT_EQ(f.torque_pad, 0.0);
    }
    loads.data()[n - 1].torque.z = 4.0;  // the last entry is in the allocation
    EXPECT_EQ(loads.data()[n - 1].torque.z, 4.0);
  }
}

TEST(ThreadedForces, EqualOneThreadToRounding) {
  auto one = Lattice(1);
  auto two = Lattice(2);
  const Particles& a = one->particles();
  const Particles& b = two->particles();
  ASSERT_EQ(a.size(), b.size());
  double scale = 0.0;
  for (const Vec3& f : a.force) scale = std::max(scale, Norm(f));
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a.id[i], b.id[i]);
    EXPECT_NEAR(Norm(a.force[i] - b.force[i]), 0.0, 1e-12 * scale) << i;
    EXPECT_NEAR(Norm(a.torque[i] - b.torque[i]), 0.0, 1e-9 * scale * 1e-3) << i;
  }
  for (std::size_t w = 0; w < one->walls().size(); ++w) {
    EXPECT_NEAR(one->walls()[w].normal_load, two->walls()[w].normal_load,
                1e-12 * (one->walls()[w].normal_load + 1e-30));
    EXPECT_EQ(one->walls()[w].contacts, two->walls()[w].contacts);
  }
  EXPECT_EQ(one->sliding_contacts(), two->sliding_contacts());
  EXPECT_DOUBLE_EQ(one->last_max_overlap_ratio(), two->last_max_overlap_ratio());
}

TEST(ThreadedForces, TwoThreadEngineRunsAreBitIdentical) {
  auto a = Lattice(2);
  auto b = Lattice(2);
  ASSERT_TRUE(a->threads_active());
  for (int step = 0; step < 200; ++step) {
    a->Step();
    b->Step();
  }
  const Particles& pa = a->particles();
  const Particles& pb = b->particles();
  EXPECT_EQ(std::memcmp(pa.position.data(), pb.position.data(), pa.size() * sizeof(Vec3)), 0);
  EXPECT_EQ(std::memcmp(pa.velocity.data(), pb.velocity.data(), pa.size() * sizeof(Vec3)), 0);
}

// The blocks of rows depend on the particle count alone and each has its
// own buffers, so two, three or four members give the same bits, though
// they claim the blocks differently every step.
TEST(ThreadedForces, AnyTeamSizeGivesTheSameBits) {
  auto two = Lattice(2);
  ASSERT_TRUE(two->threads_active());
  for (int step = 0; step < 150; ++step) two->Step();
  const Particles& p2 = two->particles();
  const std::size_t bytes = p2.size() * sizeof(Vec3);
  for (const int threads : {3, 4}) {
    auto other = Lattice(threads);
    ASSERT_TRUE(other->threads_active());
    for (int step = 0; step < 150; ++step) other->Step();
    const Particles& p = other->particles();
    ASSERT_EQ(p.size(), p2.size());
    EXPECT_EQ(std::memcmp(p.position.data(), p2.position.data(), bytes), 0) << threads;
    EXPECT_EQ(std::memcmp(p.velocity.data(), p2.velocity.data(), bytes), 0) << threads;
    EXPECT_EQ(std::memcmp(p.force.data(), p2.force.data(), bytes), 0) << threads;
    EXPECT_EQ(std::memcmp(p.torque.data(), p2.torque.data(), bytes), 0) << threads;
    for (std::size_t w = 0; w < two->walls().size(); ++w) {
      const double a = two->walls()[w].normal_load, b = other->walls()[w].normal_load;
      EXPECT_EQ(std::memcmp(&a, &b, sizeof(double)), 0) << threads << " wall " << w;
    }
    EXPECT_EQ(other->sliding_contacts(), two->sliding_contacts());
    EXPECT_EQ(other->last_max_overlap_ratio(), two->last_max_overlap_ratio());
  }
}

// A wet run restored from a checkpoint continues with the bits of the run
// that went on: its first pass starts from fresh force and lubrication
// buffers, the other's from buffers it has used for 60 steps, so a buffer
// left holding a pass's forces would show here (on one thread and on two).
TEST(ThreadedForces, AWetRunRestoredMidwayContinuesBitIdentically) {
  for (const int threads : {1, 2}) {
    auto a = Lattice(threads);
    ASSERT_EQ(a->threads_active(), threads > 1);
    for (int step = 0; step < 60; ++step) a->Step();
    ByteWriter out;
    a->SaveState(out);
    auto b = Lattice(threads);
    ByteReader in(out.bytes());
    b->RestoreState(in);
    for (int step = 0; step < 40; ++step) {
      a->Step();
      b->Step();
    }
    const Particles& pa = a->particles();
    const Particles& pb = b->particles();
    const std::size_t bytes = pa.size() * sizeof(Vec3);
    EXPECT_EQ(std::memcmp(pa.position.data(), pb.position.data(), bytes), 0) << threads;
    EXPECT_EQ(std::memcmp(pa.velocity.data(), pb.velocity.data(), bytes), 0) << threads;
    EXPECT_EQ(std::memcmp(pa.force.data(), pb.force.data(), bytes), 0) << threads;
    EXPECT_EQ(std::memcmp(pa.torque.data(), pb.torque.data(), bytes), 0) << threads;
  }
}

// A short list runs on one thread (min_pairs_per_thread): the particles'
// data would move between cores each step for little work.
TEST(ThreadedForces, ASmallSceneRunsOnOneThread) {
  Material m{"m", 1e7, 0.25, 2650.0, 0.4, 0.6};
  EngineConfig config;
  config.threads = 2;
  Simulation sim({m}, config);
  for (int k = 0; k < 100; ++k) sim.AddParticle(k, 1e-3, 0, {k * 2.5e-3, 0, 0});
  sim.Initialize();
  EXPECT_FALSE(sim.threads_active());
  config.min_pairs_per_thread = 0;
  Simulation forced({m}, config);
  for (int k = 0; k < 100; ++k) forced.AddParticle(k, 1e-3, 0, {k * 2.5e-3, 0, 0});
  forced.Initialize();
  EXPECT_TRUE(forced.threads_active());
}

// Through the scene spec: at this size the list is short enough that the
// run takes one thread, so this checks that a spec asking for two threads
// runs and repeats; the team's own determinism is the test above.
TEST(ThreadedForces, TwoThreadRunsAreBitIdentical) {
  FreeSceneSpec s = SettlingBox(8);
  s.threads = 2;
  const FreeSceneResult a = RunFreeScene(s);
  const FreeSceneResult b = RunFreeScene(s);
  ASSERT_FALSE(a.failure.has_value());
  ASSERT_EQ(a.final_state.size(), b.final_state.size());
  for (std::size_t k = 0; k < a.final_state.size(); ++k) {
    EXPECT_EQ(std::memcmp(&a.final_state[k].position, &b.final_state[k].position, sizeof(Vec3)), 0);
  }
  // And close to the one-thread run (same physics, other summation order).
  s.threads = 1;
  const FreeSceneResult c = RunFreeScene(s);
  EXPECT_NEAR(a.walls.back().pressure, c.walls.back().pressure, 0.05 * c.walls.back().pressure + 1.0);
}

}  // namespace
}  // namespace gyrocomp::core::testing
