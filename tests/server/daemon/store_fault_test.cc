// A store that fails under a running job (a full disk: the sample flush
// fails, then so does marking the job FAILED) must not leave the job
// RUNNING with no owner. The fault is injected into the real SQLite store
// (DatabaseOptions::write_fault fails every write transaction as a full
// disk does) while reads keep working, as they do on a full disk.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <atomic>
#include <chrono>
#include <future>
#include <memory>
#include <thread>

#include "daemon_fixture.h"
#include "store/sqlite_db.h"

namespace gyrocomp::server::daemon::testing {
namespace {

using ::testing::HasSubstr;

class StoreFaultTest : public DaemonTest {
 protected:
  void SetUp() override {
    DaemonTest::SetUp();
    options_.runner.workers = 1;
    options_.runner.sample_batch = 5;
    options_.runner.store_retry_max_s = 0.2;
    options_.store.database.write_fault = [full = full_] {
      if (*full) throw store::SqliteError(SQLITE_FULL, "database or disk is full", "(injected)");
    };
  }

  std::shared_ptr<std::atomic<bool>> full_ = std::make_shared<std::atomic<bool>>(false);
};

// Reads a watch to its end; returns the final state it reported.
v1::Job::State WatchToTheEnd(v1::CompactionService::Stub& stub, const std::string& id) {
  v1::WatchJobRequest request;
  request.set_job_id(id);
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(60));
  auto reader = stub.WatchJob(&context, request);
  v1::JobEvent event;
  v1::Job::State last = v1::Job::STATE_UNSPECIFIED;
  while (reader->Read(&event)) {
    if (event.has_state_change()) last = event.state_change().state();
  }
  reader->Finish();
  return last;
}

TEST_F(StoreFaultTest, AJobWhoseStoreFailsEndsFailedOnceTheStoreIsWritableAgain) {
  StartDaemon();
  const std::string id = Submit(TinySpec(0.5, 0.002)).id();
  WaitFor(id, [](const v1::Job& j) { return j.progress().samples() >= 10; });
  auto watch = std::async(std::launch::async, [&] { return WatchToTheEnd(*stub_, id); });

  *full_ = true;
  // The flush fails, the run ends, recording FAILED fails; meanwhile reads
  // work and every write is refused as a full store, not as INTERNAL.
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  v1::Job job;
  ASSERT_TRUE(GetJob(id, &job).ok());
  EXPECT_EQ(job.state(), v1::Job::RUNNING);
  grpc::Status status;
  Submit(TinySpec(), "", &status);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_THAT(status.error_message(), HasSubstr("full"));

  *full_ = false;
  job = WaitFor(id, Finished, 10);
  EXPECT_EQ(job.state(), v1::Job::FAILED);
  EXPECT_THAT(job.failure_reason(), HasSubstr("the job store failed"));
  EXPECT_EQ(watch.get(), v1::Job::FAILED);  // the watch ended, with the final state
  v1::DeleteJobRequest remove;
  remove.set_job_id(id);
  google::protobuf::Empty empty;
  grpc::ClientContext context;
  EXPECT_TRUE(stub_->DeleteJob(&context, remove, &empty).ok());
}

TEST_F(StoreFaultTest, AtShutdownAnUnrecordedFailureIsLeftForTheNextStartToRequeue) {
  StartDaemon();
  const std::string id = Submit(TinySpec(0.5, 0.002)).id();
  WaitFor(id, [](const v1::Job& j) { return j.progress().samples() >= 10; });
  *full_ = true;
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  const auto start = std::chrono::steady_clock::now();
  StopDaemon();  // the retrying worker stops too
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 10);
  *full_ = false;
  StartDaemon();
  const v1::Job job = WaitFor(id, Finished, 30);
  EXPECT_EQ(job.state(), v1::Job::SUCCEEDED);
}

}  // namespace
}  // namespace gyrocomp::server::daemon::testing
