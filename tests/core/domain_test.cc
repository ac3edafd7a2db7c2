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
#include "gyrocomp/core/free_scene.h"
#include "gyrocomp/core/gyratory_scene.h"
#include "gyrocomp/core/local_communicator.h"
#include "gyrocomp/core/observables.h"
#include "gyrocomp/core/random.h"
#include "gyrocomp/core/simulation.h"
#include "scene_fixtures.h"
#include "split_runs.h"
#include "split_scenes.h"

namespace gyrocomp::core {
namespace {

using testing::Column;
using testing::GyratoryOnRanks;
using testing::OneRank;
using testing::Ranks;
using testing::ExpectSameRun;
using testing::SameSamples;
using testing::SplitRun;
using testing::Tiny;

// The column settles and the cuts move with it: particles change rank
// under a contact and carry their histories (the state differs if a
// rebuild drops the histories it should send: checked).
TEST(SplitScene, DryColumnOnTwoAndThreeRanksIsOneRankBitForBit) {
  Column c;
  c.steps = 3000;
  c.drift = {0, 0, -0.3};  // falling onto the floor: the layers below fill
  const std::string one = OneRank(c);
  for (const int ranks : {2, 3}) {
    const SplitRun split = Ranks(c, ranks);
    EXPECT_GT(split.min_owned, 100u) << ranks << " ranks: a rank with almost nothing";
    EXPECT_GT(split.builds, 3u);
    EXPECT_GT(split.crossed_in_contact, 10) << ranks << " ranks";
    EXPECT_TRUE(split.state == one) << ranks << " ranks";
  }
}

TEST(SplitScene, WetColumnOnTwoRanksIsOneRankBitForBit) {
  Column c;
  c.wet = true;
  c.steps = 800;
  EXPECT_TRUE(Ranks(c, 2).state == OneRank(c));
}

// The guards' energy on a split scene is summed rank after rank in place:
// the same bits as MeasureEnergies over the gathered whole, and as one
// rank's, every few hundred steps while the column falls, dry and wet.
TEST(SplitScene, WholeEnergiesAreTheGatheredWholesBitForBit) {
  for (const bool wet : {false, true}) {
    Column c;
    c.wet = wet;
    c.drift = {0, 0, -0.3};
    std::vector<Energies> one;
    {
      auto sim = MakeColumn(c, nullptr);
      for (int s = 1; s <= 900; ++s) {
        sim->Step();
        if (s % 300 == 0) one.push_back(sim->WholeEnergies());
      }
    }
    std::mutex mutex;
    RunOnLocalRanks(2, [&](Communicator& comm) {
      auto sim = MakeColumn(c, &comm);
      for (int s = 1; s <= 900; ++s) {
        sim->Step();
        if (s % 300 != 0) continue;
        const Energies split = sim->WholeEnergies();
        const Energies gathered = MeasureEnergies(sim->Whole());
        std::lock_guard<std::mutex> lock(mutex);
        EXPECT_GT(split.elastic, 0.0);
        EXPECT_EQ(std::memcmp(&split, &gathered, sizeof(Energies)), 0) << wet << " step " << s;
        EXPECT_EQ(std::memcmp(&split, &one[static_cast<std::size_t>(s / 300 - 1)], sizeof(Energies)),
                  0)
            << wet << " step " << s;
      }
    });
  }
}

TEST(SplitScene, TheGyratoryTinyRunOnTwoRanksIsOneRankBitForBit) {
  const GyratoryResult one = RunGyratory(Tiny());
  ASSERT_FALSE(one.failure.has_value());
  const std::vector<GyratoryResult> two = GyratoryOnRanks(Tiny(), 2);
  for (const GyratoryResult& r : two) ExpectSameRun(r, one);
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

bool SameStates(const std::vector<ParticleState>& a, const std::vector<ParticleState>& b) {
  return a.size() == b.size() &&
         std::memcmp(a.data(), b.data(), a.size() * sizeof(ParticleState)) == 0;
}

// The free scenes' physics on two ranks: a settling box (walls, servo lid,
// rebuilds) and a head-on impact along z between spheres that start on
// different ranks give one rank's trajectories and final states, bit for bit.
FreeSceneResult FreeOnRanks(const FreeSceneSpec& spec, int ranks) {
  std::vector<FreeSceneResult> out(static_cast<std::size_t>(ranks));
  RunOnLocalRanks(ranks, [&](Communicator& comm) {
    out[static_cast<std::size_t>(comm.rank())] = RunFreeScene(spec, {}, {}, &comm);
  });
  for (const FreeSceneResult& r : out) {
    EXPECT_TRUE(SameStates(r.final_state, out[0].final_state)) << "ranks disagree";
  }
  return out[0];
}

TEST(SplitScene, FreeScenesOnTwoRanksAreOneRankBitForBit) {
  FreeSceneSpec box = testing::SettlingBox(3);
  FreeSceneSpec impact = testing::TwoSpheres(1.0);
  // Along z, 6 mm apart: in different layers of cells, so on different ranks.
  impact.particles[0].position = {0, 0, -4e-3};
  impact.particles[1].position = {0, 0, 4e-3};
  impact.particles[0].velocity = {0, 0, 1.0};
  impact.particles[1].velocity = {0, 0, -1.0};
  impact.duration = 4e-3;
  impact.output.final_state = true;
  for (const FreeSceneSpec& spec : {box, impact}) {
    const FreeSceneResult one = RunFreeScene(spec);
    ASSERT_FALSE(one.failure.has_value());
    const FreeSceneResult two = FreeOnRanks(spec, 2);
    ASSERT_FALSE(two.failure.has_value()) << two.failure->message;
    EXPECT_TRUE(SameStates(two.trajectory, one.trajectory));
    EXPECT_TRUE(SameStates(two.final_state, one.final_state));
    EXPECT_EQ(two.statistics.neighbor_builds, one.statistics.neighbor_builds);
  }
  // The spheres met and bounced back.
  const FreeSceneResult one = RunFreeScene(impact);
  EXPECT_LT(one.final_state[0].velocity.z, 0.0);
  EXPECT_GT(one.final_state[1].velocity.z, 0.0);
}

}  // namespace
}  // namespace gyrocomp::core
