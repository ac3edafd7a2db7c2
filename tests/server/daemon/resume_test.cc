// Durability: a daemon stopped mid-job checkpoints it and requeues it; the
// next daemon on the same file resumes it from the checkpoint, and the
// finished curve is the one an uninterrupted run gives, bit for bit.
#include <gtest/gtest.h>

#include "daemon/sample_proto.h"
#include "daemon_fixture.h"
#include "gyrocomp/core/gyratory_scene.h"
#include "spec_conversion.h"

namespace gyrocomp::server::daemon::testing {
namespace {

class ResumeTest : public DaemonTest {};

TEST_F(ResumeTest, ShutdownMidJobThenRestartResumesFromTheCheckpoint) {
  options_.runner.workers = 1;
  options_.runner.checkpoint_interval_s = 0.2;
  const v1::JobSpec spec = TinySpec(0.1, 0.001);
  StartDaemon();
  const v1::Job job = Submit(spec);
  // Well into stage IV, so checkpoints exist and the shutdown takes one more.
  WaitFor(job.id(), [](const v1::Job& j) { return j.progress().samples() >= 30; });
  StopDaemon();

  StartDaemon();
  v1::Job requeued;
  ASSERT_TRUE(GetJob(job.id(), &requeued).ok());
  EXPECT_NE(requeued.state(), v1::Job::FAILED) << requeued.failure_reason();
  const v1::Job done = WaitFor(job.id(), Finished);
  ASSERT_EQ(done.state(), v1::Job::SUCCEEDED) << done.failure_reason();

  v1::GetResultRequest request;
  request.set_job_id(job.id());
  v1::JobResult result;
  grpc::ClientContext context;
  ASSERT_TRUE(stub_->GetResult(&context, request, &result).ok());

  const core::GyratoryResult reference = core::RunGyratory(FromProto(spec.gyratory()));
  ASSERT_EQ(result.gyratory().samples_size(), static_cast<int>(reference.samples.size()));
  for (int i = 0; i < result.gyratory().samples_size(); ++i) {
    const v1::CompactionSample expected =
        SampleToProto(reference.samples[static_cast<std::size_t>(i)]);
    EXPECT_EQ(result.gyratory().samples(i).t(), expected.t()) << "sample " << i;
    EXPECT_EQ(result.gyratory().samples(i).solid_fraction(), expected.solid_fraction())
        << "sample " << i;
  }
}

}  // namespace
}  // namespace gyrocomp::server::daemon::testing
