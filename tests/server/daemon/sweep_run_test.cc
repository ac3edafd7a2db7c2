// A sweep of six small jobs runs to completion on two workers: every point
// succeeds with its own pressure and speed, and the sweep reports done.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "daemon_fixture.h"

namespace gyrocomp::server::daemon::testing {
namespace {

using SweepRunTest = DaemonTest;

TEST_F(SweepRunTest, SixPointsRunToCompletionOnTwoWorkers) {
  options_.runner.workers = 2;
  StartDaemon();
  v1::SubmitSweepRequest request;
  *request.mutable_spec()->mutable_base() = TinySpec(0.02, 0.002);
  for (double p : {10.0, 20.0}) request.mutable_spec()->add_pressures_kpa(p);
  for (double n : {30.0, 60.0, 100.0}) request.mutable_spec()->add_speeds_rpm(n);
  request.set_request_id("sweep-run");
  v1::Sweep sweep;
  {
    grpc::ClientContext context;
    const grpc::Status status = stub_->SubmitSweep(&context, request, &sweep);
    ASSERT_TRUE(status.ok()) << status.error_message();
  }
  ASSERT_EQ(sweep.job_ids_size(), 6);

  // Wait for the whole sweep, watching that no more than two run at once.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  v1::Sweep now;
  std::int64_t most_running = 0;
  while (std::chrono::steady_clock::now() < deadline) {
    v1::GetSweepRequest get;
    get.set_sweep_id(sweep.id());
    grpc::ClientContext context;
    ASSERT_TRUE(stub_->GetSweep(&context, get, &now).ok());
    most_running = std::max(most_running, now.counts().running());
    if (now.done()) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ASSERT_TRUE(now.done()) << "sweep did not finish";
  EXPECT_EQ(now.counts().succeeded(), 6);
  EXPECT_LE(most_running, 2);

  // Each point ran its own parameters: pressure outermost, then speed.
  const double pressures[] = {10, 10, 10, 20, 20, 20};
  const double speeds[] = {30, 60, 100, 30, 60, 100};
  for (int k = 0; k < 6; ++k) {
    v1::Job job;
    ASSERT_TRUE(GetJob(sweep.job_ids(k), &job).ok());
    EXPECT_EQ(job.state(), v1::Job::SUCCEEDED) << k;
    EXPECT_DOUBLE_EQ(job.spec().gyratory().pressure_kpa(), pressures[k]);
    EXPECT_DOUBLE_EQ(job.spec().gyratory().speed_rpm(), speeds[k]);
    v1::GetResultRequest result_request;
    result_request.set_job_id(sweep.job_ids(k));
    v1::JobResult result;
    grpc::ClientContext context;
    ASSERT_TRUE(stub_->GetResult(&context, result_request, &result).ok());
    ASSERT_GT(result.gyratory().samples_size(), 1);
    // The plate carries the point's pressure at the end of the run.
    const auto& last = result.gyratory().samples(result.gyratory().samples_size() - 1);
    EXPECT_NEAR(last.pressure() / (pressures[k] * 1e3), 1.0, 0.2) << k;
  }
}

}  // namespace
}  // namespace gyrocomp::server::daemon::testing
