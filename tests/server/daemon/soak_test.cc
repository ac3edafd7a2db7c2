// The soak test: kill -9 cycles of a real gyrocompd process while jobs are
// queued and running, a sweep is queued and submits are in flight (a client
// that retries each submit with its request_id until it is acknowledged).
// Afterwards every acknowledged job and sweep point exists exactly once,
// has SUCCEEDED, and its curve is bit-identical to an uninterrupted run of
// the same spec (core::RunGyratory in this process). About 20 s, under 40 s
// on a loaded 2-core machine (docs/daemon.md, "The soak test").
#include <gmock/gmock.h>
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <future>
#include <iostream>
#include <map>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "daemon_fixture.h"
#include "daemon_process.h"
#include "gyrocomp/core/analysis/compaction_analysis.h"
#include "gyrocomp/core/gyratory_scene.h"
#include "spec_conversion.h"

namespace gyrocomp::server::daemon::testing {
namespace {

using Clock = std::chrono::steady_clock;

// The two specs every job runs: 26 samples of stage IV at 10 or 20 kPa.
v1::JobSpec SoakSpec(double pressure_kpa) {
  v1::JobSpec spec = TinySpec(0.05, 0.002);
  spec.mutable_gyratory()->set_pressure_kpa(pressure_kpa);
  return spec;
}

// The samples and gyration rows of an uninterrupted run, as the daemon
// stores them (the runner's conversion, with the analysis).
std::vector<std::string> ReferenceCurve(const v1::JobSpec& spec) {
  const core::GyratorySpec core_spec = FromProto(spec.gyratory());
  const core::GyratoryResult result = core::RunGyratory(core_spec);
  const core::analysis::CompactionAnalysis analysis =
      core::analysis::AnalyzeCompaction(core_spec, result);
  return CurveRows(ToProto(result, &analysis));
}

class SoakTest : public DaemonTest {
 protected:
  std::vector<std::string> Args(int port) const {
    return {
        "--listen", "127.0.0.1:" + std::to_string(port), "--data-dir", dir_.string(), "--workers",
        "2",        "--checkpoint-interval-s",           "0.2"};
  }
};

TEST_F(SoakTest, KillNineCyclesLoseNothingAcknowledgedAndKeepCurvesBitIdentical) {
  const std::map<double, v1::JobSpec> specs = {{10, SoakSpec(10)}, {20, SoakSpec(20)}};
  // Computed beside the daemon, on the other core.
  auto reference_10 = std::async(std::launch::async, ReferenceCurve, specs.at(10));
  auto reference_20 = std::async(std::launch::async, ReferenceCurve, specs.at(20));

  int port = 0;
  auto daemon = std::make_unique<Process>(Args(0), dir_ / "daemon0.log");
  port = daemon->Port();
  ASSERT_GT(port, 0);
  channel_ =
      grpc::CreateChannel("127.0.0.1:" + std::to_string(port), grpc::InsecureChannelCredentials());
  stub_ = v1::CompactionService::NewStub(channel_);

  // Submits that wait for a daemon (wait_for_ready) and are retried with
  // their request_id until one is acknowledged.
  std::mutex mutex;
  std::map<std::string, double> acknowledged;  // job id -> pressure
  std::string sweep_id;
  auto submit_until_acknowledged =
      [&](const std::function<grpc::Status(grpc::ClientContext*)>& call) {
        for (int attempt = 0; attempt < 200; ++attempt) {
          grpc::ClientContext context;
          context.set_wait_for_ready(true);
          context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(3));
          if (call(&context).ok()) return true;
          std::this_thread::sleep_for(std::chrono::milliseconds(50));
        }
        return false;
      };
  auto submitter = std::async(std::launch::async, [&] {
    v1::SubmitSweepRequest sweep_request;
    *sweep_request.mutable_spec()->mutable_base() = SoakSpec(10);
    sweep_request.mutable_spec()->add_pressures_kpa(10);
    sweep_request.mutable_spec()->add_pressures_kpa(20);
    sweep_request.set_request_id("soak-sweep");
    v1::Sweep sweep;
    const bool sweep_ok = submit_until_acknowledged([&](grpc::ClientContext* context) {
      return stub_->SubmitSweep(context, sweep_request, &sweep);
    });
    EXPECT_TRUE(sweep_ok);
    {
      std::lock_guard lock(mutex);
      sweep_id = sweep.id();
    }
    for (int k = 0; k < 6; ++k) {
      const double pressure = k % 2 == 0 ? 10 : 20;
      v1::SubmitJobRequest request;
      *request.mutable_spec() = specs.at(pressure);
      request.set_request_id("soak-job-" + std::to_string(k));
      v1::Job job;
      const bool ok = submit_until_acknowledged(
          [&](grpc::ClientContext* context) { return stub_->SubmitJob(context, request, &job); });
      EXPECT_TRUE(ok) << request.request_id();
      if (ok) {
        std::lock_guard lock(mutex);
        acknowledged[job.id()] = pressure;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(700));
    }
  });

  // kill -9 at intervals around a job's length (stages I-III have no
  // checkpoint, so a kill there reruns them; later ones resume).
  const auto start = Clock::now();
  int kills = 0;
  for (double seconds : {1.5, 2.5, 1.0, 3.0, 2.0, 1.2, 2.2, 1.7}) {
    std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
    daemon->Signal(SIGKILL);
    EXPECT_EQ(daemon->Wait(), -SIGKILL);
    ++kills;
    daemon =
        std::make_unique<Process>(Args(port), dir_ / ("daemon" + std::to_string(kills) + ".log"));
    ASSERT_EQ(daemon->Port(), port);
  }
  submitter.get();

  std::map<std::string, double> expected;  // every acknowledged job and sweep point
  {
    std::lock_guard lock(mutex);
    expected = acknowledged;
    ASSERT_EQ(expected.size(), 6u);
    v1::GetSweepRequest request;
    request.set_sweep_id(sweep_id);
    v1::Sweep sweep;
    grpc::ClientContext context;
    ASSERT_TRUE(stub_->GetSweep(&context, request, &sweep).ok());
    ASSERT_EQ(sweep.job_ids_size(), 2);
    expected[sweep.job_ids(0)] = 10;
    expected[sweep.job_ids(1)] = 20;
  }
  for (const auto& [id, pressure] : expected) {
    const v1::Job job = WaitFor(id, Finished, 90);
    EXPECT_EQ(job.state(), v1::Job::SUCCEEDED) << id << ": " << job.failure_reason();
  }
  const double soak_seconds = std::chrono::duration<double>(Clock::now() - start).count();
  RecordProperty("soak_seconds", std::to_string(soak_seconds));

  // Nothing doubled by the retries: the store holds exactly these jobs.
  v1::ListJobsRequest list;
  list.set_page_size(100);
  v1::ListJobsResponse listed;
  {
    grpc::ClientContext context;
    ASSERT_TRUE(stub_->ListJobs(&context, list, &listed).ok());
  }
  std::set<std::string> stored;
  for (const v1::Job& job : listed.jobs()) stored.insert(job.id());
  std::set<std::string> wanted;
  for (const auto& [id, pressure] : expected) wanted.insert(id);
  EXPECT_EQ(stored, wanted);

  const std::map<double, std::vector<std::string>> references = {{10, reference_10.get()},
                                                                 {20, reference_20.get()}};
  for (const auto& [id, pressure] : expected) {
    SCOPED_TRACE(id);
    const v1::JobResult result = Result(id);
    const std::vector<std::string> curve = CurveRows(result.gyratory());
    const std::vector<std::string>& reference = references.at(pressure);
    ASSERT_EQ(result.gyratory().samples_size(), 26);
    ASSERT_EQ(curve.size(), reference.size());
    for (std::size_t i = 0; i < curve.size(); ++i) {
      ASSERT_EQ(curve[i], reference[i]) << "row " << i << " (samples, then gyration rows)";
    }
  }
  // The kills landed while there was work: some run resumed from a checkpoint.
  std::string logs;
  for (int i = 0; i <= kills; ++i) logs += ReadLog(dir_ / ("daemon" + std::to_string(i) + ".log"));
  EXPECT_THAT(logs, ::testing::HasSubstr("was RUNNING when the daemon stopped"));
  int resumed = 0;
  for (std::size_t at = logs.find("resuming from its checkpoint"); at != std::string::npos;
       at = logs.find("resuming from its checkpoint", at + 1)) {
    ++resumed;
  }
  std::cout << "soak: " << kills << " kills, " << resumed << " resumes from a checkpoint, "
            << soak_seconds << " s\n";
  daemon->Signal(SIGTERM);
  EXPECT_EQ(daemon->Wait(), 0);
}

}  // namespace
}  // namespace gyrocomp::server::daemon::testing
