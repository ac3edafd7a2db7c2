// The real gyrocompd in-process on 127.0.0.1 (port 0: a free one), with a
// temporary SQLite file, and a real gRPC client stub.
#pragma once

#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "daemon/daemon.h"
#include "gyrocomp/v1/service.grpc.pb.h"

namespace gyrocomp::server::daemon::testing {

// A tiny gyratory job: ~2 s of wall time on one core, mostly stages I-III;
// stage IV runs at about 0.14 simulated s per wall s.
inline v1::JobSpec TinySpec(double duration = 0.02, double sample_interval = 0.002) {
  v1::JobSpec spec;
  v1::GyratoryScene* g = spec.mutable_gyratory();
  g->set_mean_diameter_mm(2);
  g->set_particle_count(150);
  g->set_mold_diameter_mm(16);
  g->set_speed_rpm(100);
  g->set_pressure_kpa(10);
  g->set_viscosity_cp(0);
  g->set_stiffness_scale(0.005);
  g->set_seed(1);
  g->set_duration(duration);
  g->set_settle_energy_ratio(1e-3);
  g->set_settle_max_time(0.1);
  // 10 ms (the default before 2026-12-18): a quicker load shocks this
  // over-softened packing, stopped before it settled, past the 5% overlap guard.
  g->set_load_time(0.01);
  g->set_sample_interval(sample_interval);
  return spec;
}

// A curve's samples and gyration rows, each as its bytes: two runs with the
// same bits have equal curves.
inline std::vector<std::string> CurveRows(const v1::GyratoryResult& result) {
  std::vector<std::string> curve;
  for (const auto& sample : result.samples()) curve.push_back(sample.SerializeAsString());
  for (const auto& row : result.gyrations()) curve.push_back(row.SerializeAsString());
  return curve;
}

class DaemonTest : public ::testing::Test {
 protected:
  // Every stored snapshot of a job, serialized, in index order.
  std::vector<std::string> Snapshots(const std::string& job_id) {
    v1::ListSnapshotsRequest list;
    list.set_job_id(job_id);
    v1::ListSnapshotsResponse listed;
    grpc::ClientContext context;
    EXPECT_TRUE(stub_->ListSnapshots(&context, list, &listed).ok());
    std::vector<std::string> out;
    for (const auto& info : listed.snapshots()) {
      v1::GetSnapshotRequest get;
      get.set_job_id(job_id);
      get.set_index(info.index());
      v1::Snapshot snapshot;
      grpc::ClientContext c;
      EXPECT_TRUE(stub_->GetSnapshot(&c, get, &snapshot).ok());
      out.push_back(snapshot.SerializeAsString());
    }
    return out;
  }

  // A finished job's stored result.
  v1::JobResult Result(const std::string& job_id) {
    v1::GetResultRequest request;
    request.set_job_id(job_id);
    v1::JobResult result;
    grpc::ClientContext context;
    const grpc::Status status = stub_->GetResult(&context, request, &result);
    EXPECT_TRUE(status.ok()) << status.error_message();
    return result;
  }

  // A finished job's curve (CurveRows).
  std::vector<std::string> Curve(const std::string& job_id) {
    return CurveRows(Result(job_id).gyratory());
  }

  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = std::filesystem::temp_directory_path() /
           ("gyrocompd_test_" + std::to_string(::getpid()) + "_" + info->name());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
    options_.listen = "127.0.0.1:0";
    options_.database_path = (dir_ / "jobs.sqlite").string();
    options_.runner.workers = 2;
  }

  void TearDown() override {
    StopDaemon();
    std::filesystem::remove_all(dir_);
  }

  void StartDaemon() {
    daemon_ = std::make_unique<Daemon>(options_);
    daemon_->Start();
    ASSERT_GT(daemon_->port(), 0);
    channel_ = grpc::CreateChannel("127.0.0.1:" + std::to_string(daemon_->port()),
                                   grpc::InsecureChannelCredentials());
    stub_ = v1::CompactionService::NewStub(channel_);
  }

  void StopDaemon() {
    stub_.reset();
    channel_.reset();
    daemon_.reset();
  }

  v1::Job Submit(const v1::JobSpec& spec, const std::string& request_id = "",
                 grpc::Status* status_out = nullptr) {
    v1::SubmitJobRequest request;
    *request.mutable_spec() = spec;
    request.set_request_id(request_id);
    v1::Job job;
    grpc::ClientContext context;
    const grpc::Status status = stub_->SubmitJob(&context, request, &job);
    if (status_out) {
      *status_out = status;
    } else {
      EXPECT_TRUE(status.ok()) << status.error_message();
    }
    return job;
  }

  grpc::Status GetJob(const std::string& id, v1::Job* job) {
    v1::GetJobRequest request;
    request.set_job_id(id);
    grpc::ClientContext context;
    return stub_->GetJob(&context, request, job);
  }

  // Polls GetJob until `done` holds or `timeout_s` passes; returns the last job.
  v1::Job WaitFor(const std::string& id, const std::function<bool(const v1::Job&)>& done,
                  double timeout_s = 30) {
    const auto deadline =
        std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    v1::Job job;
    while (std::chrono::steady_clock::now() < deadline) {
      const grpc::Status status = GetJob(id, &job);
      EXPECT_TRUE(status.ok()) << status.error_message();
      if (!status.ok() || done(job)) return job;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    ADD_FAILURE() << "job " << id << " timed out in state " << v1::Job::State_Name(job.state());
    return job;
  }

  static bool Finished(const v1::Job& job) {
    return job.state() == v1::Job::SUCCEEDED || job.state() == v1::Job::FAILED ||
           job.state() == v1::Job::CANCELLED;
  }

  std::filesystem::path dir_;
  DaemonOptions options_;
  std::unique_ptr<Daemon> daemon_;
  std::shared_ptr<grpc::Channel> channel_;
  std::unique_ptr<v1::CompactionService::Stub> stub_;
};

}  // namespace gyrocomp::server::daemon::testing
