// Samples in batches (no gaps, no duplicates), results replaceable while a
// job runs, checkpoints replaced atomically, and the truncate-on-resume that
// keeps a resumed run from duplicating samples.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <functional>
#include <string>
#include <vector>

#include "store/job_store.h"
#include "store_test_support.h"

namespace gyrocomp::server::store {
namespace {

using ::testing::HasSubstr;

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

std::vector<Bytes> Samples(int first, int count) {
  std::vector<Bytes> samples;
  for (int i = first; i < first + count; ++i) samples.push_back("sample " + std::to_string(i));
  return samples;
}

class SamplesTest : public testing::StoreTest {
 protected:
  std::unique_ptr<JobStore> store_ = Open();
  Job job_ = StartedJob(*store_);
};

TEST_F(SamplesTest, AppendsBatchesAndReadsThemBack) {
  EXPECT_EQ(store_->AppendSamples(job_.id, 0, Samples(0, 4)), 4);
  EXPECT_EQ(store_->AppendSamples(job_.id, 4, Samples(4, 3)), 7);
  EXPECT_EQ(store_->AppendSamples(job_.id, 7, {}), 7);  // an empty batch is harmless
  EXPECT_EQ(store_->GetJob(job_.id)->samples_count, 7);
  EXPECT_EQ(store_->ReadSamples(job_.id, 0, 100), Samples(0, 7));
  EXPECT_EQ(store_->ReadSamples(job_.id, 2, 3), Samples(2, 3));
  EXPECT_EQ(store_->ReadSamples(job_.id, 5, 100), Samples(5, 2));
  EXPECT_TRUE(store_->ReadSamples(job_.id, 7, 100).empty());
}

TEST_F(SamplesTest, BinaryAndEmptySamplesSurvive) {
  const std::vector<Bytes> samples = {std::string("\0\x01\xff", 3), "", std::string(70000, 'x')};
  store_->AppendSamples(job_.id, 0, samples);
  EXPECT_EQ(store_->ReadSamples(job_.id, 0, 10), samples);
}

TEST_F(SamplesTest, RefusesAGap) {
  store_->AppendSamples(job_.id, 0, Samples(0, 3));
  ExpectStoreError(
      StoreErrorCode::kFailedPrecondition,
      [&] { store_->AppendSamples(job_.id, 5, Samples(5, 2)); }, "a gap");
  EXPECT_EQ(store_->GetJob(job_.id)->samples_count, 3);
  EXPECT_EQ(Query("SELECT count(*) FROM samples"), 3);
}

TEST_F(SamplesTest, RefusesADuplicate) {
  store_->AppendSamples(job_.id, 0, Samples(0, 3));
  ExpectStoreError(
      StoreErrorCode::kFailedPrecondition,
      [&] { store_->AppendSamples(job_.id, 2, Samples(2, 2)); }, "a duplicate");
  EXPECT_EQ(store_->ReadSamples(job_.id, 0, 10), Samples(0, 3));
}

TEST_F(SamplesTest, OnlyARunningJobTakesSamples) {
  const Job queued = store_->CreateJob("", "spec").job;
  ExpectStoreError(
      StoreErrorCode::kFailedPrecondition, [&] { store_->AppendSamples(queued.id, 0, {"s"}); },
      "only while it is RUNNING");
  store_->TransitionJob(job_.id, JobState::kRunning, JobState::kSucceeded);
  ExpectStoreError(StoreErrorCode::kFailedPrecondition,
                   [&] { store_->AppendSamples(job_.id, 0, {"s"}); });
  ExpectStoreError(StoreErrorCode::kNotFound, [&] { store_->AppendSamples("nope", 0, {"s"}); });
}

TEST_F(SamplesTest, ReadSamplesChecksItsArguments) {
  ExpectStoreError(StoreErrorCode::kInvalidArgument, [&] { store_->ReadSamples(job_.id, -1, 1); });
  ExpectStoreError(StoreErrorCode::kInvalidArgument, [&] { store_->ReadSamples(job_.id, 0, 0); });
  ExpectStoreError(StoreErrorCode::kNotFound, [&] { store_->ReadSamples("nope", 0, 1); });
}

TEST_F(SamplesTest, ResultIsReplaceableWhileRunningAndFinalAfter) {
  EXPECT_EQ(store_->GetResult(job_.id), std::nullopt);
  store_->PutResult(job_.id, "partial");
  EXPECT_EQ(store_->GetResult(job_.id), "partial");
  store_->PutResult(job_.id, "final");
  EXPECT_EQ(store_->GetResult(job_.id), "final");
  EXPECT_EQ(Query("SELECT count(*) FROM results"), 1);
  store_->TransitionJob(job_.id, JobState::kRunning, JobState::kSucceeded);
  ExpectStoreError(
      StoreErrorCode::kFailedPrecondition, [&] { store_->PutResult(job_.id, "late"); },
      "is SUCCEEDED");
  EXPECT_EQ(store_->GetResult(job_.id), "final");
  ExpectStoreError(StoreErrorCode::kNotFound, [&] { store_->GetResult("nope"); });
  ExpectStoreError(StoreErrorCode::kNotFound, [&] { store_->PutResult("nope", "r"); });
}

TEST_F(SamplesTest, CheckpointIsReplacedAtomically) {
  EXPECT_EQ(store_->GetCheckpoint(job_.id), std::nullopt);
  store_->AppendSamples(job_.id, 0, Samples(0, 5));
  store_->PutCheckpoint(job_.id, "state at 3", 3);
  EXPECT_EQ(store_->GetCheckpoint(job_.id), (Checkpoint{"state at 3", 3, now_ms_}));
  now_ms_ += 60'000;
  store_->PutCheckpoint(job_.id, std::string(100000, 'z'), 5);
  EXPECT_EQ(store_->GetCheckpoint(job_.id), (Checkpoint{std::string(100000, 'z'), 5, now_ms_}));
  EXPECT_EQ(Query("SELECT count(*) FROM checkpoints"), 1);
}

TEST_F(SamplesTest, CheckpointCannotRunAheadOfTheSamples) {
  store_->AppendSamples(job_.id, 0, Samples(0, 2));
  ExpectStoreError(
      StoreErrorCode::kInvalidArgument, [&] { store_->PutCheckpoint(job_.id, "s", 3); },
      "append samples before checkpointing");
  ExpectStoreError(StoreErrorCode::kInvalidArgument,
                   [&] { store_->PutCheckpoint(job_.id, "s", -1); });
  const Job queued = store_->CreateJob("", "spec").job;
  ExpectStoreError(StoreErrorCode::kFailedPrecondition,
                   [&] { store_->PutCheckpoint(queued.id, "s", 0); });
  ExpectStoreError(StoreErrorCode::kNotFound, [&] { store_->GetCheckpoint("nope"); });
}

// The resume protocol: a run checkpoints at sample 6, emits 4 more, crashes;
// resumed from the checkpoint it drops samples 6..9 and emits them again.
TEST_F(SamplesTest, ResumeTruncatesToTheCheckpointSoNoSampleIsDuplicated) {
  store_->AppendSamples(job_.id, 0, Samples(0, 6));
  store_->PutCheckpoint(job_.id, "state at 6", 6);
  store_->AppendSamples(job_.id, 6, Samples(6, 4));

  EXPECT_EQ(store_->RecoverAfterCrash(), std::vector<std::string>{job_.id});
  store_->TransitionJob(job_.id, JobState::kQueued, JobState::kRunning);
  const std::optional<Checkpoint> checkpoint = store_->GetCheckpoint(job_.id);
  ASSERT_TRUE(checkpoint);
  store_->TruncateSamples(job_.id, checkpoint->samples_count);
  EXPECT_EQ(store_->GetJob(job_.id)->samples_count, 6);
  EXPECT_EQ(store_->ReadSamples(job_.id, 0, 100), Samples(0, 6));

  // The resumed run re-emits from 6; the old numbering is refused.
  ExpectStoreError(StoreErrorCode::kFailedPrecondition,
                   [&] { store_->AppendSamples(job_.id, 10, Samples(10, 1)); });
  std::vector<Bytes> again = Samples(6, 5);
  again[0] = "sample 6, recomputed";
  EXPECT_EQ(store_->AppendSamples(job_.id, 6, again), 11);
  std::vector<Bytes> expected = Samples(0, 6);
  expected.insert(expected.end(), again.begin(), again.end());
  EXPECT_EQ(store_->ReadSamples(job_.id, 0, 100), expected);
}

// Each sample keeps its fraction done; the job's row keeps the last one's
// bytes and fraction, through appends and a truncation, so reading a job
// reads no sample.
TEST_F(SamplesTest, TheJobRowKeepsTheLastSampleAndItsFractionDone) {
  EXPECT_EQ(store_->GetJob(job_.id)->last_sample, "");
  EXPECT_EQ(store_->GetJob(job_.id)->fraction_done, std::nullopt);
  store_->AppendSamplesWithProgress(job_.id, 0, {{"s0", 0.0}, {"s1", 0.25}, {"s2", 0.5}});
  EXPECT_EQ(store_->GetJob(job_.id)->last_sample, "s2");
  EXPECT_EQ(store_->GetJob(job_.id)->fraction_done, 0.5);
  EXPECT_EQ(store_->ReadSamplesWithProgress(job_.id, 1, 10),
            (std::vector<Sample>{{"s1", 0.25}, {"s2", 0.5}}));
  EXPECT_EQ(store_->ReadSamples(job_.id, 1, 10), (std::vector<Bytes>{"s1", "s2"}));

  store_->TruncateSamples(job_.id, 2);
  EXPECT_EQ(store_->GetJob(job_.id)->last_sample, "s1");
  EXPECT_EQ(store_->GetJob(job_.id)->fraction_done, 0.25);
  store_->TruncateSamples(job_.id, 0);
  EXPECT_EQ(store_->GetJob(job_.id)->last_sample, "");
  EXPECT_EQ(store_->GetJob(job_.id)->fraction_done, std::nullopt);

  // Samples appended without a fraction done are the ones to fill in.
  store_->AppendSamples(job_.id, 0, {"u0", "u1"});
  EXPECT_EQ(store_->GetJob(job_.id)->last_sample, "u1");
  EXPECT_EQ(store_->GetJob(job_.id)->fraction_done, std::nullopt);
  EXPECT_EQ(store_->JobsWithUnknownProgress(), std::vector<std::string>{job_.id});
  store_->FillProgress(job_.id, 0, {0.1, 0.2});
  EXPECT_EQ(store_->GetJob(job_.id)->fraction_done, 0.2);
  EXPECT_TRUE(store_->JobsWithUnknownProgress().empty());
  ExpectStoreError(StoreErrorCode::kNotFound, [&] { store_->FillProgress("nope", 0, {0.5}); });
}

TEST_F(SamplesTest, TruncateChecksItsArguments) {
  store_->AppendSamples(job_.id, 0, Samples(0, 4));
  store_->PutCheckpoint(job_.id, "state", 3);
  ExpectStoreError(
      StoreErrorCode::kInvalidArgument, [&] { store_->TruncateSamples(job_.id, 5); }, "it has 4");
  ExpectStoreError(StoreErrorCode::kInvalidArgument, [&] { store_->TruncateSamples(job_.id, -1); });
  ExpectStoreError(
      StoreErrorCode::kFailedPrecondition, [&] { store_->TruncateSamples(job_.id, 2); },
      "checkpoint covers 3");
  store_->TruncateSamples(job_.id, 4);  // to the current count: a no-op
  store_->TruncateSamples(job_.id, 3);
  EXPECT_EQ(store_->ReadSamples(job_.id, 0, 10), Samples(0, 3));
  store_->TransitionJob(job_.id, JobState::kRunning, JobState::kSucceeded);
  ExpectStoreError(
      StoreErrorCode::kFailedPrecondition, [&] { store_->TruncateSamples(job_.id, 3); }, "final");
  ExpectStoreError(StoreErrorCode::kNotFound, [&] { store_->TruncateSamples("nope", 0); });
}

}  // namespace
}  // namespace gyrocomp::server::store
