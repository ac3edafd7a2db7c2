// Durability: after a clean close or a kill -9 mid-run, every RUNNING job is
// QUEUED again with its checkpoint, every queued job is still queued, and no
// finished result is lost.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <string>
#include <vector>

#include "store/job_store.h"
#include "store_test_support.h"

namespace gyrocomp::server::store {
namespace {

class RecoveryTest : public testing::StoreTest {
 protected:
  // What a daemon has in flight: a finished job with its result, a job
  // running with samples and a checkpoint, a job queued behind it.
  void FillAsADaemonWould(JobStore& store) {
    const Job done = StartedJob(store, "done spec");
    store.AppendSamples(done.id, 0, {"d0", "d1"});
    store.PutResult(done.id, "done result");
    store.TransitionJob(done.id, JobState::kRunning, JobState::kSucceeded);
    now_ms_ += 1;
    const Job running = StartedJob(store, "running spec");
    store.AppendSamples(running.id, 0, {"r0", "r1", "r2"});
    store.PutCheckpoint(running.id, "state at 2", 2);
    store.AppendSamples(running.id, 3, {"r3"});
    store.PutResult(running.id, "partial result");
    now_ms_ += 1;
    store.CreateJob("req-queued", "queued spec", 0);
  }

  void ExpectRecovered(JobStore& store) {
    // job-0000 done, job-0001 running, job-0002 queued.
    EXPECT_EQ(store.RecoverAfterCrash(), std::vector<std::string>{"job-0001"});

    const Job done = *store.GetJob("job-0000");
    EXPECT_EQ(done.state, JobState::kSucceeded);
    EXPECT_EQ(store.GetResult(done.id), "done result");
    EXPECT_EQ(store.ReadSamples(done.id, 0, 10), (std::vector<Bytes>{"d0", "d1"}));

    const Job resumed = *store.GetJob("job-0001");
    EXPECT_EQ(resumed.state, JobState::kQueued);
    EXPECT_TRUE(resumed.started_ms);
    EXPECT_EQ(resumed.samples_count, 4);
    ASSERT_TRUE(store.GetCheckpoint(resumed.id));
    EXPECT_EQ(store.GetCheckpoint(resumed.id)->state, "state at 2");
    EXPECT_EQ(store.GetCheckpoint(resumed.id)->samples_count, 2);

    EXPECT_EQ(store.GetJob("job-0002")->state, JobState::kQueued);
    EXPECT_FALSE(store.CreateJob("req-queued", "queued spec").created);
    // The interrupted job is older, so it runs first; then the queued one.
    EXPECT_EQ(store.NextQueued()->id, "job-0001");
    store.TransitionJob("job-0001", JobState::kQueued, JobState::kRunning);
    EXPECT_EQ(store.NextQueued()->id, "job-0002");
    // Nothing is left RUNNING, so a second recovery finds nothing.
    store.TransitionJob("job-0001", JobState::kRunning, JobState::kQueued);
    EXPECT_TRUE(store.RecoverAfterCrash().empty());
  }
};

TEST_F(RecoveryTest, CloseWithoutFinishingThenReopen) {
  FillAsADaemonWould(*Open());
  auto store = Open();
  ExpectRecovered(*store);
}

TEST_F(RecoveryTest, KillNineMidRunThenReopen) {
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    // The daemon: work, then die without closing anything.
    try {
      auto store = Open();
      FillAsADaemonWould(*store);
      raise(SIGKILL);
    } catch (...) {
    }
    _exit(3);  // only reached if the work threw
  }
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL)
      << "the child did not die by SIGKILL (status " << status << ")";
  // The commits are still in the WAL, not yet checkpointed into the file.
  EXPECT_TRUE(std::filesystem::exists(path_ + "-wal"));
  now_ms_ += 10;  // the child's clock advanced in the child only
  next_id_ = 3;   // ... and so did its ids
  auto store = Open();
  ExpectRecovered(*store);
}

TEST_F(RecoveryTest, ACancelRequestedBeforeTheCrashHolds) {
  {
    auto store = Open();
    const Job job = StartedJob(*store);
    store->RequestCancel(job.id);
  }
  auto store = Open();
  EXPECT_TRUE(store->RecoverAfterCrash().empty());
  const Job job = *store->GetJob("job-0000");
  EXPECT_EQ(job.state, JobState::kCancelled);
  EXPECT_TRUE(job.finished_ms);
  EXPECT_EQ(store->NextQueued(), std::nullopt);
}

}  // namespace
}  // namespace gyrocomp::server::store
