// Progress computed once: the fraction done that GetJob, ListJobs and
// WatchJob report is the one the runner computed as it took each sample
// (progress_tracker.h), and it equals what the readers computed before
// schema version 5 from the spec and the stored samples: the fraction
// towards the first stop criterion, a solid-fraction target counted from
// phi at sample 0. For a running job, a finished one, one resumed after a
// restart, and a store written by a gyrocompd before version 5.
#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <vector>

#include "daemon/sample_proto.h"
#include "daemon_fixture.h"
#include "gyratory_output.h"
#include "gyrocomp/core/gyratory_scene.h"
#include "spec_conversion.h"
#include "store/schema.h"
#include "store/sqlite_db.h"

namespace gyrocomp::server::daemon::testing {
namespace {

// 101 samples; a target the run never reaches, so that the solid-fraction
// criterion is computed at every sample (and would win, were phi at sample
// 0 lost: phi / 0.7 is far above t / duration early on).
v1::JobSpec ProgressSpec() {
  v1::JobSpec spec = TinySpec(0.1, 0.001);
  spec.mutable_gyratory()->set_target_solid_fraction(0.7);
  return spec;
}

// The fraction done at sample `index` as the readers computed it before:
// the spec converted, phi at sample 0.
double Expected(const v1::JobSpec& spec, const v1::GyratoryResult& result, int index) {
  return FractionDone(FromProto(spec.gyratory()), SampleFromProto(result.samples(index)),
                      result.samples(0).solid_fraction());
}

struct WatchedSample {
  std::int64_t index;
  double fraction_done;
};

std::vector<WatchedSample> WatchSamples(v1::CompactionService::Stub& stub, const std::string& id,
                                        std::int64_t from, std::int64_t stop_after = -1) {
  std::vector<WatchedSample> samples;
  v1::WatchJobRequest request;
  request.set_job_id(id);
  request.set_from_sample(from);
  grpc::ClientContext context;
  auto reader = stub.WatchJob(&context, request);
  v1::JobEvent event;
  while (reader->Read(&event)) {
    if (!event.has_sample()) continue;
    samples.push_back({event.sample().index(), event.sample().fraction_done()});
    if (stop_after >= 0 && event.sample().index() >= stop_after) {
      context.TryCancel();
      break;
    }
  }
  reader->Finish();
  return samples;
}

class ProgressTest : public DaemonTest {
 protected:
  v1::Job Listed(const std::string& id) {
    v1::ListJobsRequest request;
    v1::ListJobsResponse response;
    grpc::ClientContext context;
    EXPECT_TRUE(stub_->ListJobs(&context, request, &response).ok());
    for (const v1::Job& job : response.jobs()) {
      if (job.id() == id) return job;
    }
    ADD_FAILURE() << "job " << id << " not listed";
    return {};
  }

  // Every watched sample's fraction done is the one computed from `result`.
  static void ExpectWatched(const std::vector<WatchedSample>& watched, const v1::JobSpec& spec,
                            const v1::GyratoryResult& result) {
    ASSERT_FALSE(watched.empty());
    for (const WatchedSample& sample : watched) {
      ASSERT_LT(sample.index, result.samples_size());
      EXPECT_EQ(sample.fraction_done, Expected(spec, result, static_cast<int>(sample.index)))
          << "sample " << sample.index;
    }
  }
};

TEST_F(ProgressTest, ARunningAndThenFinishedJobReportsTheFractionDoneOfItsSamples) {
  options_.runner.workers = 1;
  const v1::JobSpec spec = ProgressSpec();
  StartDaemon();
  const std::string id = Submit(spec).id();
  const v1::Job running =
      WaitFor(id, [](const v1::Job& j) { return j.progress().samples() >= 20; });
  const v1::Job listed = Listed(id);
  const std::vector<WatchedSample> live = WatchSamples(*stub_, id, 0, /*stop_after=*/15);
  const v1::GyratoryResult partial = Result(id).gyratory();  // every sample stored so far

  if (running.state() == v1::Job::RUNNING) {
    const auto last = static_cast<int>(running.progress().samples() - 1);
    ASSERT_LT(last, partial.samples_size());
    EXPECT_GT(running.progress().fraction_done(), 0.0);
    EXPECT_LT(running.progress().fraction_done(), 1.0);
    EXPECT_EQ(running.progress().fraction_done(), Expected(spec, partial, last));
    EXPECT_EQ(running.progress().solid_fraction(), partial.samples(last).solid_fraction());
  }
  if (listed.state() == v1::Job::RUNNING) {
    const auto last = static_cast<int>(listed.progress().samples() - 1);
    EXPECT_EQ(listed.progress().fraction_done(), Expected(spec, partial, last));
  }
  ExpectWatched(live, spec, partial);

  const v1::Job done = WaitFor(id, Finished);
  ASSERT_EQ(done.state(), v1::Job::SUCCEEDED) << done.failure_reason();
  EXPECT_EQ(done.progress().fraction_done(), 1.0);
  EXPECT_EQ(Listed(id).progress().fraction_done(), 1.0);
  const v1::GyratoryResult result = Result(id).gyratory();
  const std::vector<WatchedSample> all = WatchSamples(*stub_, id, 0);
  EXPECT_EQ(static_cast<int>(all.size()), result.samples_size());
  ExpectWatched(all, spec, result);
  ExpectWatched(WatchSamples(*stub_, id, 40), spec, result);
}

TEST_F(ProgressTest, AJobResumedAfterARestartReportsTheSameFractionDone) {
  options_.runner.workers = 1;
  options_.runner.checkpoint_interval_s = 0.2;
  const v1::JobSpec spec = ProgressSpec();
  StartDaemon();
  const std::string id = Submit(spec).id();
  WaitFor(id, [](const v1::Job& j) { return j.progress().samples() >= 30; });
  StopDaemon();

  StartDaemon();
  v1::Job recovered;
  ASSERT_TRUE(GetJob(id, &recovered).ok());
  const v1::Job done = WaitFor(id, Finished);
  ASSERT_EQ(done.state(), v1::Job::SUCCEEDED) << done.failure_reason();
  // A resumed run's samples are the uninterrupted run's, bit for bit (resume_test.cc).
  const v1::GyratoryResult result = Result(id).gyratory();
  if (recovered.state() != v1::Job::SUCCEEDED) {
    const auto last = static_cast<int>(recovered.progress().samples() - 1);
    ASSERT_GE(last, 0);
    EXPECT_EQ(recovered.progress().fraction_done(), Expected(spec, result, last));
  }
  // The samples after the checkpoint were taken again by the second daemon,
  // with phi at sample 0 read back from the store.
  const std::vector<WatchedSample> all = WatchSamples(*stub_, id, 0);
  EXPECT_EQ(static_cast<int>(all.size()), result.samples_size());
  ExpectWatched(all, spec, result);
}

// What a gyrocompd before schema version 5 left: samples without a fraction
// done. The new daemon fills it in at start, as the readers computed it.
TEST_F(ProgressTest, AStoreFromBeforeVersionFiveGetsTheFractionDoneOfItsSamples) {
  const v1::JobSpec spec = ProgressSpec();
  const core::GyratoryResult run = core::RunGyratory(FromProto(spec.gyratory()));
  ASSERT_GT(run.samples.size(), 20u);
  v1::GyratoryResult result;
  for (const core::CompactionSample& sample : run.samples) {
    *result.add_samples() = SampleToProto(sample);
  }
  {
    store::Database db(options_.database_path);
    store::MigrateTo(db, 4);
    auto insert_job = db.Prepare(
        "INSERT INTO jobs (id, state, spec, created_ms, finished_ms, samples_count, sequence, "
        "failure_reason) VALUES (:id, :state, :spec, 1000, 2000, :count, :sequence, :reason)");
    auto insert_sample =
        db.Prepare("INSERT INTO samples (job_id, sample_index, data) VALUES (:id, :index, :data)");
    const std::string spec_bytes = spec.SerializeAsString();
    // A finished job with every sample, and one cancelled after 12.
    const struct {
      const char* id;
      const char* state;
      int count;
    } jobs[] = {{"done", "SUCCEEDED", result.samples_size()}, {"cancelled", "CANCELLED", 12}};
    int sequence = 0;
    for (const auto& job : jobs) {
      insert_job->BindText(":id", job.id);
      insert_job->BindText(":state", job.state);
      insert_job->BindBlob(":spec", spec_bytes);
      insert_job->BindInt64(":count", job.count);
      insert_job->BindInt64(":sequence", ++sequence);
      insert_job->BindText(":reason", std::string(job.state) == "CANCELLED" ? "cancelled" : "");
      insert_job->Run();
      insert_job->Reset();
      for (int i = 0; i < job.count; ++i) {
        insert_sample->BindText(":id", job.id);
        insert_sample->BindInt64(":index", i);
        insert_sample->BindBlob(":data", result.samples(i).SerializeAsString());
        insert_sample->Run();
        insert_sample->Reset();
      }
    }
    db.Execute("UPDATE sequences SET value = 2 WHERE name = 'jobs'");
  }
  StartDaemon();

  v1::Job cancelled;
  ASSERT_TRUE(GetJob("cancelled", &cancelled).ok());
  EXPECT_EQ(cancelled.progress().samples(), 12);
  EXPECT_EQ(cancelled.progress().solid_fraction(), result.samples(11).solid_fraction());
  EXPECT_GT(cancelled.progress().fraction_done(), 0.0);
  EXPECT_EQ(cancelled.progress().fraction_done(), Expected(spec, result, 11));
  EXPECT_EQ(Listed("cancelled").progress().fraction_done(), Expected(spec, result, 11));
  ExpectWatched(WatchSamples(*stub_, "cancelled", 3), spec, result);
  const std::vector<WatchedSample> all = WatchSamples(*stub_, "done", 0);
  EXPECT_EQ(static_cast<int>(all.size()), result.samples_size());
  ExpectWatched(all, spec, result);
}

}  // namespace
}  // namespace gyrocomp::server::daemon::testing
