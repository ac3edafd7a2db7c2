// A scene split over ranks (core/engine/domain.h) gives one rank's bits:
// each rank holds whole layers of cells in the whole scene's order, so
// every particle sums the same forces in the same order. The ranks here are
// threads of this process (local_communicator.h); tests/mpi runs the same
// over MPI processes.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <memory>
#include <functional>
#include <mutex>
#include <string>

#include "gyrocomp/core/byte_stream.h"
#include "gyrocomp/core/gyratory_scene.h"
#include "gyrocomp/core/local_communicator.h"
#include "gyrocomp/core/random.h"
#include "gyrocomp/core/simulation.h"

namespace gyrocomp::core {
namespace {

struct Column {
  bool wet = false;
  int steps = 1500;
  double lid_pressure = 2e4;  // Pa on the servo lid
  Vec3 drift;                 // added to every velocity (carries pairs across the cuts)
};

// A tall column of spheres in a box on a jittered lattice, falling onto a
// frictional floor under a servo lid: many layers of cells, rebuilds,
// particles crossing the cuts, walls on every rank.
std::unique_ptr<Simulation> MakeColumn(const Column& c, Communicator* comm) {
  Material m{"m", 5e7, 0.25, 2650.0, 0.4, 0.6};
  EngineConfig config;
  config.time_step = 2e-6;
  config.gravity = {0, 0, -9.81};
  config.communicator = comm;
  if (c.wet) {
    config.lubrication.viscosity = 0.1;
    config.lubrication.cutoff_min = 1e-5;
    config.lubrication.cutoff_max = 1e-3;
  }
  auto sim = std::make_unique<Simulation>(std::vector<Material>{m}, config);
  Random random(7);
  const double r = 1e-3, spacing = 2.2e-3;
  const int nx = 6, ny = 6, nz = 28;
  std::int64_t id = 0;
  for (int k = 0; k < nz; ++k) {
    for (int j = 0; j < ny; ++j) {
      for (int i = 0; i < nx; ++i) {
        const Vec3 x{(i + 0.5) * spacing + 1e-4 * random.Uniform(-1, 1),
                     (j + 0.5) * spacing + 1e-4 * random.Uniform(-1, 1),
                     (k + 0.5) * spacing + 1e-4 * random.Uniform(-1, 1)};
        const Vec3 v{0.05 * random.Uniform(-1, 1), 0.05 * random.Uniform(-1, 1),
                     0.05 * random.Uniform(-1, 1)};
        sim->AddParticle(id++, r * (0.9 + 0.2 * random.Uniform(0, 1)), 0, x, v + c.drift);
      }
    }
  }
  const double L = nx * spacing;
  sim->AddWall(MakePlane({0, 0, 0}, {0, 0, 1}, 0, 0.4));
  sim->AddWall(MakePlane({0, 0, 0}, {1, 0, 0}, 0, 0.4));
  sim->AddWall(MakePlane({L, 0, 0}, {-1, 0, 0}, 0, 0.4));
  sim->AddWall(MakePlane({0, 0, 0}, {0, 1, 0}, 0, 0.4));
  sim->AddWall(MakePlane({0, L, 0}, {0, -1, 0}, 0, 0.4));
  Wall lid = MakePlane({0, 0, nz * spacing + 1e-3}, {0, 0, -1}, 0, 0.4);
  ServoControl servo;
  servo.target_pressure = c.lid_pressure;
  servo.area = L * L;
  servo.mass = 0.01;
  lid.servo = servo;
  sim->AddWall(lid);
  sim->Initialize();
  return sim;
}

// The engine's state without the bytes of its settings' structs, which
// are written whole, padding and all (the padding is not the state's).
std::string StateOf(const Simulation& sim) {
  ByteWriter out;
  sim.SaveState(out);
  std::string state = out.Take();
  const std::size_t settings = 4 * sizeof(double);
  state.erase(settings, sizeof(GuardConfig) + sizeof(LubricationParams));
  return state;
}

// The whole state of `c` after its steps on one rank, and on `ranks` ranks
// (each rank's copy of the gathered state, which must agree).
std::string OneRank(const Column& c) {
  auto sim = MakeColumn(c, nullptr);
  for (int s = 0; s < c.steps; ++s) sim->Step();
  return StateOf(*sim);
}

struct SplitRun {
  std::string state;
  std::size_t min_owned = SIZE_MAX;  // the fewest particles a rank owned at the end
  std::uint64_t builds = 0;
};

SplitRun Ranks(const Column& c, int ranks) {
  SplitRun out;
  std::mutex mutex;
  RunOnLocalRanks(ranks, [&](Communicator& comm) {
    auto sim = MakeColumn(c, &comm);
    EXPECT_TRUE(sim->split());
    for (int s = 0; s < c.steps; ++s) sim->Step();
    const std::string state = StateOf(*sim);
    std::lock_guard<std::mutex> lock(mutex);
    if (comm.rank() == 0) out.state = state;
    EXPECT_EQ(state, StateOf(*sim)) << "a second gather differs";
    out.min_owned = std::min(out.min_owned, sim->owned_end() - sim->owned_begin());
    out.builds = sim->neighbor_list().build_count();
  });
  return out;
}

TEST(SplitScene, DryColumnOnTwoAndThreeRanksIsOneRankBitForBit) {
  Column c;
  const std::string one = OneRank(c);
  for (const int ranks : {2, 3}) {
    const SplitRun split = Ranks(c, ranks);
    EXPECT_GT(split.min_owned, 100u) << ranks << " ranks: a rank with almost nothing";
    EXPECT_GT(split.builds, 3u);
    EXPECT_TRUE(split.state == one) << ranks << " ranks";
  }
}

TEST(SplitScene, WetColumnOnTwoRanksIsOneRankBitForBit) {
  Column c;
  c.wet = true;
  c.steps = 800;
  EXPECT_TRUE(Ranks(c, 2).state == OneRank(c));
}

// The gyratory protocol's tiny run (gyratory_scene_test.cc's) on two ranks:
// every sample, the gyration table and the histograms are one rank's bits.
GyratorySpec Tiny() {
  GyratorySpec s;
  s.particle_count = 200;
  s.mold_diameter = 16e-3;
  s.stiffness_scale = 0.005;
  s.pressure = 1e4;
  s.gyration_speed = 100.0 / 60.0;
  s.tilt = 1.25 * kDegree;
  s.duration = 0.06;
  s.sample_interval = 0.002;
  s.settle_energy_ratio = 1e-4;
  s.load_time = 0.005;
  s.histogram_times = {0.03};
  return s;
}

bool SameSamples(const std::vector<CompactionSample>& a, const std::vector<CompactionSample>& b) {
  return a.size() == b.size() &&
         std::memcmp(a.data(), b.data(), a.size() * sizeof(CompactionSample)) == 0;
}

// Each rank's result of `spec` on `ranks` ranks (with `hooks` on every rank).
std::vector<GyratoryResult> GyratoryOnRanks(const GyratorySpec& spec, int ranks,
                                            const std::function<GyratoryHooks()>& hooks = {},
                                            const std::string* resume = nullptr) {
  std::vector<GyratoryResult> out(static_cast<std::size_t>(ranks));
  RunOnLocalRanks(ranks, [&](Communicator& comm) {
    GyratoryHooks h = hooks ? hooks() : GyratoryHooks{};
    h.communicator = &comm;
    out[static_cast<std::size_t>(comm.rank())] = RunGyratory(spec, h, resume);
  });
  return out;
}

TEST(SplitScene, TheGyratoryTinyRunOnTwoRanksIsOneRankBitForBit) {
  const GyratoryResult one = RunGyratory(Tiny());
  ASSERT_FALSE(one.failure.has_value());
  const std::vector<GyratoryResult> two = GyratoryOnRanks(Tiny(), 2);
  for (const GyratoryResult& r : two) {
    ASSERT_FALSE(r.failure.has_value()) << r.failure->message;
    EXPECT_TRUE(SameSamples(r.samples, one.samples));
    EXPECT_EQ(r.stop_reason, one.stop_reason);
    ASSERT_EQ(r.histograms.size(), one.histograms.size());
    for (std::size_t h = 0; h < r.histograms.size(); ++h) {
      EXPECT_EQ(r.histograms[h].counts, one.histograms[h].counts);
    }
    EXPECT_EQ(r.statistics.neighbor_builds, one.statistics.neighbor_builds);
  }
}

// Interrupted on two ranks at a checkpoint mid-way through stage IV, the
// run resumes from it on two ranks and on one and ends as the whole run
// did: a split run's checkpoint is one rank's state.
TEST(SplitScene, ACheckpointOfTwoRanksResumesOnTwoRanksOrOne) {
  const GyratoryResult one = RunGyratory(Tiny());
  std::string checkpoint;
  std::mutex mutex;
  GyratoryOnRanks(Tiny(), 2, [&] {
    auto polls = std::make_shared<int>(0);
    GyratoryHooks h;
    h.checkpoint_due = [polls] { return ++*polls == 6; };
    h.on_checkpoint = [&](std::string state, std::size_t) {
      std::lock_guard<std::mutex> lock(mutex);
      checkpoint = std::move(state);
    };
    h.cancelled = [polls] { return *polls >= 6; };
    return h;
  });
  ASSERT_FALSE(checkpoint.empty());
  const GyratoryResult on_one = RunGyratory(Tiny(), {}, &checkpoint);
  EXPECT_TRUE(SameSamples(on_one.samples, one.samples));
  for (const GyratoryResult& r : GyratoryOnRanks(Tiny(), 2, {}, &checkpoint)) {
    EXPECT_TRUE(SameSamples(r.samples, one.samples));
  }
}

}  // namespace
}  // namespace gyrocomp::core
