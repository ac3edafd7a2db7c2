// Threads within the ranks of a split scene (core/engine/domain_threads.cc):
// R ranks with T >= 2 threads each give one rank's bits with T threads,
// since every rank cuts one rank's blocks of rows and computes its pieces
// of them. The ranks are threads of this process (local_communicator.h).
#include <gtest/gtest.h>

#include <memory>
#include <mutex>
#include <string>
#include <vector>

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

// The column falls onto its floor: rebuilds, particles changing rank under
// a contact, blocks cut across the ranks' cuts.
TEST(SplitThreads, DryColumnOnTwoAndThreeRanksOfTwoThreadsIsOneRankOfTwo) {
  Column c;
  c.steps = 3000;
  c.drift = {0, 0, -0.3};
  c.threads = 2;
  const std::string one = OneRank(c);
  Column serial = c;
  serial.threads = 1;
  EXPECT_FALSE(one == OneRank(serial)) << "two threads sum as one does: the test sees nothing";
  for (const int ranks : {2, 3}) {
    const SplitRun split = Ranks(c, ranks);
    EXPECT_GT(split.builds, 3u);
    EXPECT_GT(split.crossed_in_contact, 10) << ranks << " ranks";
    EXPECT_TRUE(split.state == one) << ranks << " ranks";
  }
}

TEST(SplitThreads, WetColumnOnTwoRanksOfTwoThreadsIsOneRankOfTwo) {
  Column c;
  c.wet = true;
  c.steps = 800;
  c.threads = 2;
  EXPECT_TRUE(Ranks(c, 2).state == OneRank(c));
}

// The gyratory protocol's tiny run with two threads per rank, the team
// running even for its 200 spheres.
// Shorter than the tiny run (a fifth of its steps): a thread team for 200
// spheres spends its steps waiting at barriers, and far longer with more
// threads than cores, as two ranks of two threads have on two.
GyratorySpec TinyOnTwoThreads() {
  GyratorySpec s = Tiny();
  s.threads = 2;
  s.settle_max_time = 0.01;
  s.duration = 0.01;
  s.histogram_times = {0.005};
  return s;
}

GyratoryHooks TeamAlways() {
  GyratoryHooks h;
  h.min_pairs_per_thread = 0;
  return h;
}

// The run on two ranks of two threads is one rank's with two, and so is a
// checkpoint it writes mid-way through stage IV (one rank's state): resumed
// on one rank of two threads, or on two ranks again, it ends as the whole
// run does. One test, so that the slow split run is run once.
TEST(SplitThreads, TheGyratoryTinyRunAndItsCheckpointOnTwoRanksOfTwoThreadsAreOneRankOfTwo) {
  const GyratoryResult one = RunGyratory(TinyOnTwoThreads(), TeamAlways());
  ASSERT_FALSE(one.failure.has_value()) << one.failure->message;
  GyratorySpec serial = TinyOnTwoThreads();
  serial.threads = 1;
  EXPECT_FALSE(SameSamples(one.samples, RunGyratory(serial).samples))
      << "two threads sum as one does: the test sees nothing";
  std::string checkpoint;
  std::mutex mutex;
  const std::vector<GyratoryResult> two = GyratoryOnRanks(TinyOnTwoThreads(), 2, [&] {
    auto polls = std::make_shared<int>(0);
    GyratoryHooks h = TeamAlways();
    h.checkpoint_due = [polls] { return ++*polls == 6; };
    h.on_checkpoint = [&](std::string state, std::size_t) {
      std::lock_guard<std::mutex> lock(mutex);
      checkpoint = std::move(state);
    };
    return h;
  });
  for (const GyratoryResult& r : two) ExpectSameRun(r, one);
  ASSERT_FALSE(checkpoint.empty());
  const GyratoryResult on_one = RunGyratory(TinyOnTwoThreads(), TeamAlways(), &checkpoint);
  EXPECT_TRUE(SameSamples(on_one.samples, one.samples));
  for (const GyratoryResult& r : GyratoryOnRanks(TinyOnTwoThreads(), 2, TeamAlways, &checkpoint)) {
    EXPECT_TRUE(SameSamples(r.samples, one.samples));
  }
}

}  // namespace
}  // namespace gyrocomp::core
