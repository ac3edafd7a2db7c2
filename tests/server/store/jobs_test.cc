// Jobs: idempotent create, the state machine (every allowed and refused
// transition), cancellation, deletion with its cascade, the scheduler's
// next-queued order, and paging.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <functional>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include "store/job_store.h"
#include "store_test_support.h"

namespace gyrocomp::server::store {
namespace {

using ::testing::HasSubstr;

constexpr JobState kAllStates[] = {JobState::kQueued, JobState::kRunning, JobState::kSucceeded,
                                   JobState::kFailed, JobState::kCancelled};

void ExpectStoreError(StoreErrorCode code, const std::function<void()>& call,
                      const std::string& message_part = "") {
  try {
    call();
    ADD_FAILURE() << "no StoreError";
  } catch (const StoreError& error) {
    EXPECT_EQ(error.code(), code) << error.what();
    EXPECT_THAT(error.what(), HasSubstr(message_part));
  }
}

class JobsTest : public testing::StoreTest {
 protected:
  // A fresh job brought to `state` by allowed transitions.
  Job JobIn(JobState state) {
    const Job job = store_->CreateJob("", "spec").job;
    switch (state) {
      case JobState::kQueued:
        return job;
      case JobState::kCancelled:
        return store_->TransitionJob(job.id, JobState::kQueued, JobState::kCancelled);
      case JobState::kRunning:
      case JobState::kSucceeded:
      case JobState::kFailed:
        break;
    }
    const Job running = store_->TransitionJob(job.id, JobState::kQueued, JobState::kRunning);
    if (state == JobState::kRunning) return running;
    return store_->TransitionJob(job.id, JobState::kRunning, state, "reason");
  }

  std::unique_ptr<JobStore> store_ = Open();
};

TEST_F(JobsTest, CreateJobStoresEverything) {
  const CreateJobResult result = store_->CreateJob("req-1", "spec bytes", 7);
  EXPECT_TRUE(result.created);
  const Job expected{.id = "job-0000",
                     .request_id = "req-1",
                     .sweep_id = std::nullopt,
                     .state = JobState::kQueued,
                     .priority = 7,
                     .spec = "spec bytes",
                     .failure_reason = "",
                     .created_ms = now_ms_,
                     .started_ms = std::nullopt,
                     .finished_ms = std::nullopt,
                     .cancel_requested = false,
                     .samples_count = 0,
                     .sequence = 1,
                     .last_sample = "",
                     .fraction_done = std::nullopt};
  EXPECT_EQ(result.job, expected);
  EXPECT_EQ(store_->GetJob("job-0000"), expected);
  EXPECT_EQ(store_->GetJob("no-such-job"), std::nullopt);
}

TEST_F(JobsTest, CreateJobIsIdempotentByRequestId) {
  const Job first = store_->CreateJob("req-1", "spec", 1).job;
  store_->TransitionJob(first.id, JobState::kQueued, JobState::kRunning);
  now_ms_ += 1000;
  // A retry (even a sloppy one with another spec) returns the job as it is.
  const CreateJobResult retry = store_->CreateJob("req-1", "other spec", 9);
  EXPECT_FALSE(retry.created);
  EXPECT_EQ(retry.job.id, first.id);
  EXPECT_EQ(retry.job.spec, "spec");
  EXPECT_EQ(retry.job.priority, 1);
  EXPECT_EQ(retry.job.state, JobState::kRunning);
  EXPECT_EQ(Query("SELECT count(*) FROM jobs"), 1);
  EXPECT_EQ(next_id_, 1);  // no id spent on the retry
}

TEST_F(JobsTest, EmptyRequestIdAlwaysCreates) {
  EXPECT_TRUE(store_->CreateJob("", "a").created);
  EXPECT_TRUE(store_->CreateJob("", "a").created);
  EXPECT_EQ(Query("SELECT count(*) FROM jobs"), 2);
  EXPECT_EQ(store_->GetJob("job-0000")->request_id, "");
}

TEST_F(JobsTest, EveryTransitionIsAllowedOrRefusedAsTheStateMachineSays) {
  const std::set<std::pair<JobState, JobState>> allowed = {
      {JobState::kQueued, JobState::kRunning},    {JobState::kQueued, JobState::kCancelled},
      {JobState::kRunning, JobState::kSucceeded}, {JobState::kRunning, JobState::kFailed},
      {JobState::kRunning, JobState::kCancelled}, {JobState::kRunning, JobState::kQueued}};
  for (const JobState from : kAllStates) {
    for (const JobState to : kAllStates) {
      SCOPED_TRACE(std::string(JobStateName(from)) + " -> " + std::string(JobStateName(to)));
      EXPECT_EQ(IsAllowedTransition(from, to), allowed.contains({from, to}));
      const Job job = JobIn(from);
      if (allowed.contains({from, to})) {
        EXPECT_EQ(store_->TransitionJob(job.id, from, to, "reason").state, to);
        EXPECT_EQ(store_->GetJob(job.id)->state, to);
      } else {
        ExpectStoreError(
            StoreErrorCode::kFailedPrecondition,
            [&] { store_->TransitionJob(job.id, from, to, "reason"); }, "is not allowed");
        EXPECT_EQ(store_->GetJob(job.id)->state, from);
      }
    }
  }
}

TEST_F(JobsTest, TransitionChecksTheCurrentState) {
  const Job job = store_->CreateJob("", "spec").job;
  // Two workers race for one queued job: the second loses cleanly.
  store_->TransitionJob(job.id, JobState::kQueued, JobState::kRunning);
  ExpectStoreError(
      StoreErrorCode::kFailedPrecondition,
      [&] { store_->TransitionJob(job.id, JobState::kQueued, JobState::kRunning); },
      "is RUNNING, not QUEUED");
  ExpectStoreError(StoreErrorCode::kNotFound,
                   [&] { store_->TransitionJob("nope", JobState::kQueued, JobState::kRunning); });
}

TEST_F(JobsTest, TransitionsStampTimesAndReasons) {
  const Job job = store_->CreateJob("", "spec").job;
  now_ms_ += 10;
  const Job running = store_->TransitionJob(job.id, JobState::kQueued, JobState::kRunning);
  EXPECT_EQ(running.started_ms, now_ms_);
  EXPECT_EQ(running.finished_ms, std::nullopt);
  const std::int64_t started = now_ms_;
  now_ms_ += 10;
  // Requeued (crash recovery) and run again: the first start is kept.
  store_->TransitionJob(job.id, JobState::kRunning, JobState::kQueued);
  now_ms_ += 10;
  EXPECT_EQ(store_->TransitionJob(job.id, JobState::kQueued, JobState::kRunning).started_ms,
            started);
  now_ms_ += 10;
  const Job failed =
      store_->TransitionJob(job.id, JobState::kRunning, JobState::kFailed, "overlap > 5%");
  EXPECT_EQ(failed.finished_ms, now_ms_);
  EXPECT_EQ(failed.failure_reason, "overlap > 5%");
  EXPECT_EQ(store_->GetJob(job.id), failed);
}

TEST_F(JobsTest, FailedNeedsAReason) {
  const Job job = JobIn(JobState::kRunning);
  ExpectStoreError(StoreErrorCode::kInvalidArgument,
                   [&] { store_->TransitionJob(job.id, JobState::kRunning, JobState::kFailed); });
  EXPECT_EQ(store_->GetJob(job.id)->state, JobState::kRunning);
}

TEST_F(JobsTest, CancelOfAQueuedJobIsImmediate) {
  const Job job = JobIn(JobState::kQueued);
  now_ms_ += 5;
  const Job cancelled = store_->RequestCancel(job.id);
  EXPECT_EQ(cancelled.state, JobState::kCancelled);
  EXPECT_TRUE(cancelled.cancel_requested);
  EXPECT_EQ(cancelled.finished_ms, now_ms_);
  EXPECT_EQ(store_->GetJob(job.id), cancelled);
  EXPECT_EQ(store_->NextQueued(), std::nullopt);
}

TEST_F(JobsTest, CancelOfARunningJobAsksItsRunner) {
  const Job job = JobIn(JobState::kRunning);
  const Job requested = store_->RequestCancel(job.id);
  EXPECT_EQ(requested.state, JobState::kRunning);
  EXPECT_TRUE(requested.cancel_requested);
  EXPECT_EQ(store_->RequestCancel(job.id), requested);  // asking twice changes nothing
  // The runner sees the flag and stops.
  EXPECT_TRUE(store_->GetJob(job.id)->cancel_requested);
  EXPECT_EQ(store_->TransitionJob(job.id, JobState::kRunning, JobState::kCancelled).state,
            JobState::kCancelled);
}

TEST_F(JobsTest, CancelOfAFinishedJobChangesNothing) {
  for (const JobState state : {JobState::kSucceeded, JobState::kFailed, JobState::kCancelled}) {
    const Job job = JobIn(state);
    EXPECT_EQ(store_->RequestCancel(job.id), job);
  }
  ExpectStoreError(StoreErrorCode::kNotFound, [&] { store_->RequestCancel("nope"); });
}

TEST_F(JobsTest, DeleteRemovesAFinishedJobWithEverythingItProduced) {
  const Job job = JobIn(JobState::kRunning);
  const Job other = JobIn(JobState::kRunning);
  for (const Job* j : {&job, &other}) {
    store_->AppendSamples(j->id, 0, {"s0", "s1", "s2"});
    store_->PutCheckpoint(j->id, "state", 2);
    store_->PutResult(j->id, "result");
    store_->TransitionJob(j->id, JobState::kRunning, JobState::kSucceeded);
  }
  store_->DeleteJob(job.id);
  EXPECT_EQ(store_->GetJob(job.id), std::nullopt);
  const std::string where = " WHERE job_id = '" + job.id + "'";
  EXPECT_EQ(Query("SELECT count(*) FROM samples" + where), 0);
  EXPECT_EQ(Query("SELECT count(*) FROM results" + where), 0);
  EXPECT_EQ(Query("SELECT count(*) FROM checkpoints" + where), 0);
  // The other job is untouched.
  EXPECT_EQ(store_->ReadSamples(other.id, 0, 10).size(), 3u);
  EXPECT_EQ(store_->GetResult(other.id), "result");
  ExpectStoreError(StoreErrorCode::kNotFound, [&] { store_->DeleteJob(job.id); });
}

TEST_F(JobsTest, DeleteRefusesAnUnfinishedJob) {
  for (const JobState state : {JobState::kQueued, JobState::kRunning}) {
    const Job job = JobIn(state);
    ExpectStoreError(
        StoreErrorCode::kFailedPrecondition, [&] { store_->DeleteJob(job.id); },
        "only a finished job can be deleted");
    EXPECT_TRUE(store_->GetJob(job.id));
  }
}

TEST_F(JobsTest, NextQueuedIsTheHighestPriorityThenTheOldest) {
  EXPECT_EQ(store_->NextQueued(), std::nullopt);
  const Job low = store_->CreateJob("", "low", 0).job;
  now_ms_ += 1;
  const Job high_old = store_->CreateJob("", "high old", 5).job;
  now_ms_ += 1;
  const Job high_new = store_->CreateJob("", "high new", 5).job;
  EXPECT_EQ(store_->NextQueued()->id, high_old.id);
  store_->TransitionJob(high_old.id, JobState::kQueued, JobState::kRunning);
  EXPECT_EQ(store_->NextQueued()->id, high_new.id);
  store_->RequestCancel(high_new.id);
  EXPECT_EQ(store_->NextQueued()->id, low.id);
}

// Jobs submitted within one millisecond keep their submission order in the
// queue and in listings, even when their ids sort the other way.
class SameMillisecondTest : public JobsTest {
 protected:
  void SetUp() override {
    store_.reset();
    JobStoreOptions options = Options();
    options.new_id = [this] { return "job-" + std::to_string(900 - next_id_++); };
    store_ = std::make_unique<JobStore>(path_, options);
  }
};

TEST_F(SameMillisecondTest, QueueAndListingsFollowSubmissionOrder) {
  std::vector<std::string> submitted;
  for (int i = 0; i < 5; ++i) submitted.push_back(store_->CreateJob("", "spec", 1).job.id);
  store_->CreateJob("", "low", 0);
  ASSERT_GT(submitted.front(), submitted.back());  // ids sort against submission order
  std::vector<std::string> listed;
  for (const Job& job : store_->ListJobs(testing::JobsQuery(5)).jobs) listed.push_back(job.id);
  EXPECT_EQ(listed, submitted);
  for (const std::string& id : submitted) {
    EXPECT_EQ(store_->NextQueued()->id, id);
    store_->TransitionJob(id, JobState::kQueued, JobState::kRunning);
  }
}

TEST_F(SameMillisecondTest, SequenceNumbersOnlyGrowEvenAfterADelete) {
  const Job first = store_->CreateJob("", "a").job;
  Job second = store_->CreateJob("", "b").job;
  EXPECT_EQ(second.sequence, first.sequence + 1);
  store_->TransitionJob(second.id, JobState::kQueued, JobState::kCancelled);
  store_->DeleteJob(second.id);
  // A reused number would put the new job before a page token naming the old one.
  EXPECT_EQ(store_->CreateJob("", "c").job.sequence, second.sequence + 1);
  const Sweep sweep_one = store_->CreateSweep("", "s", {"p"}).sweep;
  const Sweep sweep_two = store_->CreateSweep("", "s", {"p"}).sweep;
  EXPECT_EQ(sweep_two.sequence, sweep_one.sequence + 1);
  const SweepPage sweeps = store_->ListSweeps({});
  ASSERT_EQ(sweeps.sweeps.size(), 2u);
  EXPECT_EQ(sweeps.sweeps[0].id, sweep_one.id);
}

TEST_F(JobsTest, FindJobByRequestIdFindsWithoutCreating) {
  EXPECT_EQ(store_->FindJobByRequestId("req-1"), std::nullopt);
  EXPECT_EQ(store_->FindJobByRequestId(""), std::nullopt);
  const Job job = store_->CreateJob("req-1", "spec").job;
  store_->CreateJob("", "no request id");
  EXPECT_EQ(store_->FindJobByRequestId("req-1"), job);
  EXPECT_EQ(store_->FindJobByRequestId(""), std::nullopt);  // empty is "none", not a key
  EXPECT_EQ(store_->CountJobs(), 2);
}

TEST_F(JobsTest, CountJobsCountsExactlyByState) {
  for (const JobState state : kAllStates) EXPECT_EQ(store_->CountJobs(state), 0);
  for (int i = 0; i < 3; ++i) JobIn(JobState::kQueued);
  for (int i = 0; i < 2; ++i) JobIn(JobState::kRunning);
  JobIn(JobState::kFailed);
  EXPECT_EQ(store_->CountJobs(JobState::kQueued), 3);
  EXPECT_EQ(store_->CountJobs(JobState::kRunning), 2);
  EXPECT_EQ(store_->CountJobs(JobState::kFailed), 1);
  EXPECT_EQ(store_->CountJobs(JobState::kSucceeded), 0);
  EXPECT_EQ(store_->CountJobs(), 6);
}

class PagingTest : public JobsTest {
 protected:
  // 25 jobs; the clock ticks every third job, so created_ms ties, and ids
  // are handed out in an order unrelated to creation order: listings follow
  // submission order all the same.
  void SetUp() override {
    store_.reset();
    JobStoreOptions options = Options();
    options.new_id = [this] {
      const int n = next_id_++;
      if (n >= 25) return "job-late-" + std::to_string(n);
      return "job-" + std::to_string((n * 7) % 25 + 100);
    };
    store_ = std::make_unique<JobStore>(path_, options);
    for (int i = 0; i < 25; ++i) {
      if (i % 3 == 0) now_ms_ += 1000;
      created_.push_back(store_->CreateJob("", "spec").job);
      if (i % 4 == 0)
        store_->TransitionJob(created_.back().id, JobState::kQueued, JobState::kRunning);
    }
  }

  std::vector<std::string> ListAllIds(ListJobsQuery query, std::vector<std::size_t>* page_sizes) {
    std::vector<std::string> ids;
    do {
      const JobPage page = store_->ListJobs(query);
      page_sizes->push_back(page.jobs.size());
      for (const Job& job : page.jobs) ids.push_back(job.id);
      query.page_token = page.next_page_token;
    } while (!query.page_token.empty() && page_sizes->size() < 100);
    return ids;
  }

  std::vector<Job> created_;
};

TEST_F(PagingTest, PagesThroughAllJobsWithoutGapsOrDuplicates) {
  std::vector<std::size_t> page_sizes;
  const std::vector<std::string> ids = ListAllIds(testing::JobsQuery(10), &page_sizes);
  EXPECT_EQ(page_sizes, (std::vector<std::size_t>{10, 10, 5}));
  std::vector<std::string> expected;
  for (const Job& job : created_) expected.push_back(job.id);
  EXPECT_EQ(ids, expected);  // every job once, in submission order
}

TEST_F(PagingTest, ExactlyFullLastPageHasNoNextToken) {
  std::vector<std::size_t> page_sizes;
  ListAllIds(testing::JobsQuery(5), &page_sizes);
  EXPECT_EQ(page_sizes, (std::vector<std::size_t>{5, 5, 5, 5, 5}));
}

TEST_F(PagingTest, FiltersByState) {
  std::vector<std::string> expected;
  for (const Job& job : created_) {
    if (store_->GetJob(job.id)->state == JobState::kRunning) expected.push_back(job.id);
  }
  ASSERT_EQ(expected.size(), 7u);
  std::vector<std::size_t> page_sizes;
  EXPECT_EQ(ListAllIds(testing::JobsQuery(3, JobState::kRunning), &page_sizes), expected);
  EXPECT_EQ(page_sizes, (std::vector<std::size_t>{3, 3, 1}));
  page_sizes.clear();
  EXPECT_EQ(ListAllIds(testing::JobsQuery(10, JobState::kQueued), &page_sizes).size(), 18u);
  EXPECT_TRUE(store_->ListJobs(testing::JobsQuery(0, JobState::kFailed)).jobs.empty());
}

TEST_F(PagingTest, PagesAreStableWhileJobsComeAndGo) {
  JobPage first = store_->ListJobs(testing::JobsQuery(10));
  // Between pages: a job on the first page is deleted, a new one arrives.
  const Job& seen = first.jobs[3];
  store_->TransitionJob(seen.id, seen.state, JobState::kCancelled);
  store_->DeleteJob(seen.id);
  now_ms_ += 1000;
  const Job late = store_->CreateJob("", "late").job;
  std::vector<std::string> ids;
  for (const Job& job : first.jobs) ids.push_back(job.id);
  std::vector<std::size_t> page_sizes;
  for (const std::string& id :
       ListAllIds(testing::JobsQuery(10, std::nullopt, std::nullopt, first.next_page_token),
                  &page_sizes)) {
    ids.push_back(id);
  }
  std::vector<std::string> expected;
  for (const Job& job : created_) expected.push_back(job.id);
  expected.push_back(late.id);
  EXPECT_EQ(ids, expected);
}

TEST_F(PagingTest, RefusesATokenFromAnotherFilterOrAGarbledOne) {
  const JobPage page = store_->ListJobs(testing::JobsQuery(2, JobState::kQueued));
  ASSERT_FALSE(page.next_page_token.empty());
  ExpectStoreError(StoreErrorCode::kInvalidArgument, [&] {
    store_->ListJobs(testing::JobsQuery(2, std::nullopt, std::nullopt, page.next_page_token));
  });
  ExpectStoreError(StoreErrorCode::kInvalidArgument, [&] {
    store_->ListJobs(testing::JobsQuery(2, JobState::kQueued, "s", page.next_page_token));
  });
  ExpectStoreError(StoreErrorCode::kInvalidArgument, [&] {
    store_->ListJobs(testing::JobsQuery(0, std::nullopt, std::nullopt, "garbage!"));
  });
}

TEST_F(PagingTest, PageSizeDefaultsAndLimits) {
  ExpectStoreError(StoreErrorCode::kInvalidArgument,
                   [&] { store_->ListJobs(testing::JobsQuery(-1)); });
  EXPECT_EQ(store_->ListJobs({}).jobs.size(), 25u);  // default 50
  store_.reset();
  JobStoreOptions options = Options();
  options.default_page_size = 4;
  options.max_page_size = 6;
  JobStore small(path_, options);
  EXPECT_EQ(small.ListJobs({}).jobs.size(), 4u);
  EXPECT_EQ(small.ListJobs(testing::JobsQuery(1000)).jobs.size(), 6u);
}

}  // namespace
}  // namespace gyrocomp::server::store

namespace gyrocomp::server::store {
namespace {

TEST_F(JobsTest, AListingPageStopsBeforeItsSpecsPassTheByteBudget) {
  for (char c = 'a'; c < 'f'; ++c) store_->CreateJob("", std::string(400, c));
  ListJobsQuery query;
  query.max_spec_bytes = 1000;  // two specs of 400 fit, a third does not
  std::vector<std::string> seen;
  for (int page = 0; page < 10; ++page) {
    const JobPage listed = store_->ListJobs(query);
    EXPECT_LE(listed.jobs.size(), 2u);
    for (const Job& job : listed.jobs) seen.push_back(job.spec);
    if (listed.next_page_token.empty()) break;
    query.page_token = listed.next_page_token;
  }
  ASSERT_EQ(seen.size(), 5u);  // every job once, in order
  for (std::size_t i = 0; i < 5; ++i) EXPECT_EQ(seen[i][0], static_cast<char>('a' + i));
  // A spec larger than the budget still gets a page of its own.
  store_->CreateJob("", std::string(5000, 'z'));
  query.page_token.clear();
  query.max_spec_bytes = 100;
  const JobPage first = store_->ListJobs(query);
  EXPECT_EQ(first.jobs.size(), 1u);
}

TEST_F(JobsTest, AnUnknownIdIsQuotedCutShort) {
  const std::string id(10000, 'q');
  ExpectStoreError(
      StoreErrorCode::kNotFound, [&] { store_->RequestCancel(id); }, "(10000 characters)");
  try {
    store_->DeleteJob(id);
  } catch (const StoreError& error) {
    EXPECT_LT(std::string(error.what()).size(), 120u);
  }
}

}  // namespace
}  // namespace gyrocomp::server::store
