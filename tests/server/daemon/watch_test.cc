// WatchJob against the real in-process daemon: the snapshot first, every
// sample exactly once in order (stored, then live), the final state last;
// resumable from any index; many watchers at once.
#include <gtest/gtest.h>

#include <cstdint>
#include <thread>
#include <vector>

#include "daemon_fixture.h"

namespace gyrocomp::server::daemon::testing {
namespace {

// What one watch saw.
struct Watched {
  bool first_is_snapshot = false;
  std::vector<std::int64_t> indices;
  std::vector<double> times;
  v1::Job::State final_state = v1::Job::STATE_UNSPECIFIED;
  bool final_is_last = false;
  grpc::Status status;
};

// Watches from `from`; stops after the sample with index `stop_after` (the
// client goes away) when it is >= 0, else reads to the end.
Watched Watch(v1::CompactionService::Stub& stub, const std::string& id, std::int64_t from,
              std::int64_t stop_after = -1) {
  Watched watched;
  v1::WatchJobRequest request;
  request.set_job_id(id);
  request.set_from_sample(from);
  grpc::ClientContext context;
  auto reader = stub.WatchJob(&context, request);
  v1::JobEvent event;
  bool first = true;
  bool after_final = false;
  while (reader->Read(&event)) {
    if (first) watched.first_is_snapshot = event.has_job();
    first = false;
    if (after_final) watched.final_is_last = false;
    if (event.has_sample()) {
      watched.indices.push_back(event.sample().index());
      watched.times.push_back(event.sample().sample().t());
      if (stop_after >= 0 && event.sample().index() >= stop_after) {
        context.TryCancel();
        break;
      }
    }
    if (event.has_state_change()) {
      const v1::Job::State state = event.state_change().state();
      if (state == v1::Job::SUCCEEDED || state == v1::Job::FAILED || state == v1::Job::CANCELLED) {
        watched.final_state = state;
        watched.final_is_last = true;
        after_final = true;
      }
    }
  }
  watched.status = reader->Finish();
  return watched;
}

void ExpectContiguous(const std::vector<std::int64_t>& indices, std::int64_t from,
                      std::int64_t end) {
  ASSERT_EQ(static_cast<std::int64_t>(indices.size()), end - from);
  for (std::size_t i = 0; i < indices.size(); ++i) {
    ASSERT_EQ(indices[i], from + static_cast<std::int64_t>(i)) << "at position " << i;
  }
}

class WatchTest : public DaemonTest {};

// 101 samples over ~0.7 s of stage IV: several store batches and live ones.
v1::JobSpec WatchedSpec() { return TinySpec(0.1, 0.001); }

TEST_F(WatchTest, FromZeroReceivesEverySampleExactlyOnceThenTheFinalState) {
  StartDaemon();
  const v1::Job job = Submit(WatchedSpec());
  const Watched watched = Watch(*stub_, job.id(), 0);
  ASSERT_TRUE(watched.status.ok()) << watched.status.error_message();
  EXPECT_TRUE(watched.first_is_snapshot);
  EXPECT_EQ(watched.final_state, v1::Job::SUCCEEDED);
  EXPECT_TRUE(watched.final_is_last);

  v1::Job done;
  ASSERT_TRUE(GetJob(job.id(), &done).ok());
  EXPECT_GE(done.progress().samples(), 100);
  ExpectContiguous(watched.indices, 0, done.progress().samples());

  // Watching the finished job replays the same from the store.
  const Watched replay = Watch(*stub_, job.id(), 0);
  ExpectContiguous(replay.indices, 0, done.progress().samples());
  EXPECT_EQ(replay.times, watched.times);
  EXPECT_EQ(replay.final_state, v1::Job::SUCCEEDED);
}

TEST_F(WatchTest, ResumedFromAnIndexMissesNothingAndRepeatsNothing) {
  StartDaemon();
  const v1::Job job = Submit(WatchedSpec());
  const Watched before = Watch(*stub_, job.id(), 0, /*stop_after=*/30);
  ASSERT_FALSE(before.indices.empty());
  ExpectContiguous(before.indices, 0, 31);
  const Watched after = Watch(*stub_, job.id(), 31);
  ASSERT_TRUE(after.status.ok()) << after.status.error_message();
  EXPECT_EQ(after.final_state, v1::Job::SUCCEEDED);
  v1::Job done;
  ASSERT_TRUE(GetJob(job.id(), &done).ok());
  ExpectContiguous(after.indices, 31, done.progress().samples());
}

TEST_F(WatchTest, TwentyConcurrentWatchersEachReceiveEverySample) {
  StartDaemon();
  const v1::Job job = Submit(WatchedSpec());
  constexpr int kWatchers = 20;
  std::vector<Watched> watched(kWatchers);
  std::vector<std::thread> threads;
  for (int i = 0; i < kWatchers; ++i) {
    threads.emplace_back(
        [&, i] { watched[static_cast<std::size_t>(i)] = Watch(*stub_, job.id(), 0); });
  }
  for (std::thread& thread : threads) thread.join();
  v1::Job done;
  ASSERT_TRUE(GetJob(job.id(), &done).ok());
  ASSERT_EQ(done.state(), v1::Job::SUCCEEDED);
  for (int i = 0; i < kWatchers; ++i) {
    SCOPED_TRACE("watcher " + std::to_string(i));
    const Watched& w = watched[static_cast<std::size_t>(i)];
    EXPECT_TRUE(w.status.ok()) << w.status.error_message();
    EXPECT_EQ(w.final_state, v1::Job::SUCCEEDED);
    ExpectContiguous(w.indices, 0, done.progress().samples());
  }
}

}  // namespace
}  // namespace gyrocomp::server::daemon::testing
