// Sweeps: created with all their jobs in one transaction, idempotent by
// request_id, counted per state, listed, and cancelled as a whole.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <functional>
#include <string>
#include <vector>

#include "store/job_store.h"
#include "store_test_support.h"

namespace gyrocomp::server::store {
namespace {

using ::testing::ElementsAre;

void ExpectStoreError(StoreErrorCode code, const std::function<void()>& call) {
  try {
    call();
    ADD_FAILURE() << "no StoreError";
  } catch (const StoreError& error) {
    EXPECT_EQ(error.code(), code) << error.what();
  }
}

class SweepsTest : public testing::StoreTest {
 protected:
  std::unique_ptr<JobStore> store_ = Open();
};

TEST_F(SweepsTest, CreatesTheSweepAndOneQueuedJobPerPoint) {
  const CreateSweepResult result =
      store_->CreateSweep("req-s", "sweep spec", {"p0", "p1", "p2"}, 3);
  ASSERT_TRUE(result.created);
  const Sweep& sweep = result.sweep;
  EXPECT_EQ(sweep.id, "job-0000");
  EXPECT_EQ(sweep.request_id, "req-s");
  EXPECT_EQ(sweep.spec, "sweep spec");
  EXPECT_EQ(sweep.created_ms, now_ms_);
  EXPECT_THAT(sweep.job_ids, ElementsAre("job-0001", "job-0002", "job-0003"));
  EXPECT_EQ(sweep.counts, (JobCounts{3, 0, 0, 0, 0}));
  EXPECT_FALSE(sweep.finished());
  for (std::size_t i = 0; i < 3; ++i) {
    const Job job = *store_->GetJob(sweep.job_ids[i]);
    EXPECT_EQ(job.sweep_id, sweep.id);
    EXPECT_EQ(job.spec, "p" + std::to_string(i));
    EXPECT_EQ(job.state, JobState::kQueued);
    EXPECT_EQ(job.priority, 3);
  }
  const std::optional<Sweep> loaded = store_->GetSweep(sweep.id);
  ASSERT_TRUE(loaded);
  EXPECT_EQ(loaded->job_ids, sweep.job_ids);
  EXPECT_EQ(loaded->counts, sweep.counts);
  EXPECT_EQ(store_->GetSweep("nope"), std::nullopt);
}

TEST_F(SweepsTest, IsIdempotentByRequestId) {
  const Sweep first = store_->CreateSweep("req-s", "spec", {"a", "b"}).sweep;
  const CreateSweepResult retry = store_->CreateSweep("req-s", "spec", {"a", "b"});
  EXPECT_FALSE(retry.created);
  EXPECT_EQ(retry.sweep.id, first.id);
  EXPECT_EQ(retry.sweep.job_ids, first.job_ids);
  EXPECT_EQ(Query("SELECT count(*) FROM jobs"), 2);
  EXPECT_EQ(Query("SELECT count(*) FROM sweeps"), 1);
  EXPECT_TRUE(store_->CreateSweep("", "spec", {"a"}).created);
  EXPECT_TRUE(store_->CreateSweep("", "spec", {"a"}).created);
}

TEST_F(SweepsTest, NeedsAtLeastOnePoint) {
  ExpectStoreError(StoreErrorCode::kInvalidArgument, [&] { store_->CreateSweep("r", "s", {}); });
}

TEST_F(SweepsTest, IsCreatedInOneTransaction) {
  // The third point's id collides with the first's: the insert fails midway and
  // nothing of the sweep may remain.
  store_.reset();
  JobStoreOptions options = Options();
  const std::vector<std::string> ids = {"sweep", "point-a", "point-b", "point-a", "point-d"};
  std::size_t calls = 0;
  options.new_id = [&] { return ids.at(calls++); };
  store_ = std::make_unique<JobStore>(path_, options);
  EXPECT_THROW(store_->CreateSweep("req", "spec", {"a", "b", "c", "d"}), SqliteError);
  EXPECT_EQ(Query("SELECT count(*) FROM sweeps"), 0);
  EXPECT_EQ(Query("SELECT count(*) FROM jobs"), 0);
}

TEST_F(SweepsTest, CountsFollowTheJobs) {
  const Sweep sweep = store_->CreateSweep("", "spec", {"a", "b", "c", "d", "e"}).sweep;
  const auto& ids = sweep.job_ids;
  store_->TransitionJob(ids[0], JobState::kQueued, JobState::kRunning);
  store_->TransitionJob(ids[1], JobState::kQueued, JobState::kRunning);
  store_->TransitionJob(ids[1], JobState::kRunning, JobState::kSucceeded);
  store_->TransitionJob(ids[2], JobState::kQueued, JobState::kRunning);
  store_->TransitionJob(ids[2], JobState::kRunning, JobState::kFailed, "diverged");
  store_->TransitionJob(ids[3], JobState::kQueued, JobState::kCancelled);
  EXPECT_EQ(store_->GetSweep(sweep.id)->counts, (JobCounts{1, 1, 1, 1, 1}));
  EXPECT_EQ(store_->GetSweep(sweep.id)->counts.total(), 5);
}

TEST_F(SweepsTest, JobsCanBeListedBySweep) {
  const Sweep one = store_->CreateSweep("", "spec", {"a", "b", "c"}).sweep;
  store_->CreateJob("", "alone");
  const Sweep two = store_->CreateSweep("", "spec", {"d"}).sweep;
  std::vector<std::string> ids;
  ListJobsQuery query = testing::JobsQuery(2, std::nullopt, one.id);
  do {
    const JobPage page = store_->ListJobs(query);
    for (const Job& job : page.jobs) ids.push_back(job.id);
    query.page_token = page.next_page_token;
  } while (!query.page_token.empty());
  std::sort(ids.begin(), ids.end());
  EXPECT_EQ(ids, one.job_ids);
  EXPECT_EQ(store_->ListJobs(testing::JobsQuery(0, std::nullopt, two.id)).jobs.size(), 1u);
  EXPECT_EQ(store_->ListJobs({}).jobs.size(), 5u);
}

TEST_F(SweepsTest, ListsSweepsInPages) {
  std::vector<std::string> created;
  for (int i = 0; i < 5; ++i) {
    now_ms_ += 1;
    created.push_back(store_->CreateSweep("", "spec", {"a", "b"}).sweep.id);
  }
  std::vector<std::string> listed;
  ListSweepsQuery query{2, ""};
  int pages = 0;
  do {
    const SweepPage page = store_->ListSweeps(query);
    for (const Sweep& sweep : page.sweeps) {
      listed.push_back(sweep.id);
      EXPECT_EQ(sweep.counts.queued, 2);
      EXPECT_EQ(sweep.job_ids.size(), 2u);
    }
    query.page_token = page.next_page_token;
    ++pages;
  } while (!query.page_token.empty());
  EXPECT_EQ(listed, created);
  EXPECT_EQ(pages, 3);
  // A jobs token is not a sweeps token.
  const std::string jobs_token = store_->ListJobs(testing::JobsQuery(1)).next_page_token;
  ExpectStoreError(StoreErrorCode::kInvalidArgument, [&] {
    store_->ListSweeps(ListSweepsQuery{0, jobs_token});
  });
}

TEST_F(SweepsTest, CancellingASweepCancelsItsUnfinishedJobs) {
  const Sweep sweep = store_->CreateSweep("", "spec", {"a", "b", "c", "d"}).sweep;
  const Job other = store_->CreateJob("", "not in the sweep").job;
  const auto& ids = sweep.job_ids;
  store_->TransitionJob(ids[0], JobState::kQueued, JobState::kRunning);
  store_->TransitionJob(ids[1], JobState::kQueued, JobState::kRunning);
  store_->TransitionJob(ids[1], JobState::kRunning, JobState::kSucceeded);

  const Sweep cancelled = store_->CancelSweep(sweep.id);
  // The queued points are cancelled now; the running one is asked to stop.
  EXPECT_EQ(cancelled.counts, (JobCounts{0, 1, 1, 0, 2}));
  EXPECT_TRUE(store_->GetJob(ids[0])->cancel_requested);
  EXPECT_FALSE(store_->GetJob(ids[1])->cancel_requested);  // finished: untouched
  EXPECT_EQ(store_->GetJob(other.id)->state, JobState::kQueued);
  EXPECT_EQ(store_->NextQueued()->id, other.id);
  // Its runner stops it; then the sweep is finished.
  store_->TransitionJob(ids[0], JobState::kRunning, JobState::kCancelled);
  EXPECT_TRUE(store_->GetSweep(sweep.id)->finished());
  EXPECT_EQ(store_->CancelSweep(sweep.id).counts, store_->GetSweep(sweep.id)->counts);
  ExpectStoreError(StoreErrorCode::kNotFound, [&] { store_->CancelSweep("nope"); });
}

TEST_F(SweepsTest, AJobCanJoinAnExistingSweep) {
  const Sweep sweep = store_->CreateSweep("", "spec", {"a"}).sweep;
  const Job extra = store_->CreateJob("", "b", 0, sweep.id).job;
  EXPECT_EQ(extra.sweep_id, sweep.id);
  EXPECT_THAT(store_->GetSweep(sweep.id)->job_ids, ElementsAre(sweep.job_ids[0], extra.id));
  ExpectStoreError(StoreErrorCode::kNotFound,
                   [&] { store_->CreateJob("", "c", 0, std::string("nope")); });
}

TEST_F(SweepsTest, FindSweepByRequestIdFindsWithoutCreating) {
  EXPECT_EQ(store_->FindSweepByRequestId("sweep-req"), std::nullopt);
  EXPECT_EQ(store_->FindSweepByRequestId(""), std::nullopt);
  const Sweep sweep = store_->CreateSweep("sweep-req", "s", {"a", "b"}).sweep;
  const std::optional<Sweep> found = store_->FindSweepByRequestId("sweep-req");
  ASSERT_TRUE(found);
  EXPECT_EQ(found->id, sweep.id);
  EXPECT_EQ(found->job_ids, sweep.job_ids);
  EXPECT_EQ(found->counts.queued, 2);
}

}  // namespace
}  // namespace gyrocomp::server::store
