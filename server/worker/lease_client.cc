#include "lease_client.h"

#include "snapshot_proto.h"
#include "spec_conversion.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <utility>

namespace gyrocomp::server::worker {

namespace {

using SteadyClock = std::chrono::steady_clock;

std::int64_t NowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(SteadyClock::now().time_since_epoch())
      .count();
}

// Worth another try: the daemon is restarting, or busy.
bool Transient(grpc::StatusCode code) {
  return code == grpc::StatusCode::UNAVAILABLE || code == grpc::StatusCode::DEADLINE_EXCEEDED ||
         code == grpc::StatusCode::RESOURCE_EXHAUSTED || code == grpc::StatusCode::ABORTED ||
         code == grpc::StatusCode::INTERNAL;
}

}  // namespace

LeaseClient::LeaseClient(std::shared_ptr<grpc::Channel> channel, std::string token,
                         v1::WorkerIdentity identity)
    : stub_(v1::WorkerService::NewStub(std::move(channel))),
      token_(std::move(token)),
      identity_(std::move(identity)) {}

LeaseClient::~LeaseClient() { EndLease(); }

std::optional<v1::LeaseJobResponse> LeaseClient::Lease(const std::string& granted_lease_id) {
  v1::LeaseJobRequest request;
  *request.mutable_worker() = identity_;
  request.set_granted_lease_id(granted_lease_id);
  v1::LeaseJobResponse response;
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
  if (!token_.empty()) context.AddMetadata("authorization", "Bearer " + token_);
  const grpc::Status status = stub_->LeaseJob(&context, request, &response);
  if (!status.ok()) {
    if (!Transient(status.error_code())) {
      throw FatalError("the daemon refused to lease a job: " + status.error_message());
    }
    return std::nullopt;
  }
  if (response.lease_id().empty()) return std::nullopt;
  lease_.set_lease_id(response.lease_id());
  lease_.set_job_id(response.job_id());
  ttl_s_ = response.lease_ttl_s() > 0 ? response.lease_ttl_s() : 30;
  cancel_requested_ = false;
  lost_ = false;
  last_ok_ns_ = NowNs();
  {
    std::lock_guard lock(mutex_);
    heartbeating_ = true;
  }
  heartbeat_ = std::thread([this] { HeartbeatLoop(); });
  return response;
}

bool LeaseClient::Retry(const std::function<grpc::Status(grpc::ClientContext*)>& call) {
  double delay_s = 0.1;
  while (!lost_) {
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(20));
    if (!token_.empty()) context.AddMetadata("authorization", "Bearer " + token_);
    const grpc::Status status = call(&context);
    if (status.ok()) {
      last_ok_ns_ = NowNs();
      return true;
    }
    if (status.error_code() == grpc::StatusCode::FAILED_PRECONDITION) {
      spdlog::warn("job {}: {}", lease_.job_id(), status.error_message());
      lost_ = true;
      break;
    }
    if (!Transient(status.error_code())) {
      throw FatalError("the daemon refused a report on job " + lease_.job_id() + ": " +
                       status.error_message());
    }
    // Out of reach longer than the lease lasts: the daemon has ended it.
    if (1e-9 * static_cast<double>(NowNs() - last_ok_ns_) > ttl_s_) {
      spdlog::warn(
          "job {}: the daemon has been out of reach for over {} s (the lease's life): "
          "dropping the job ({})",
          lease_.job_id(), ttl_s_, status.error_message());
      lost_ = true;
      break;
    }
    std::this_thread::sleep_for(std::chrono::duration<double>(delay_s));
    delay_s = std::min(2 * delay_s, 2.0);
  }
  return false;
}

void LeaseClient::Update(const v1::LeaseStatus& status) {
  if (status.cancel_requested()) cancel_requested_ = true;
}

void LeaseClient::Samples(std::int64_t first_index, const std::vector<std::string>& samples) {
  v1::ReportSamplesRequest request;
  *request.mutable_lease() = lease_;
  request.set_first_index(first_index);
  for (const std::string& sample : samples) request.add_samples(sample);
  v1::LeaseStatus status;
  if (Retry([&](grpc::ClientContext* c) { return stub_->ReportSamples(c, request, &status); })) {
    Update(status);
  }
}

void LeaseClient::Stage(const core::StageReport& stage) {
  spdlog::info("job {}: stage {} done in {:.2f} s (phi {:.4f}) {}", lease_.job_id(), stage.name,
               stage.wall_seconds, stage.solid_fraction, stage.note);
  v1::ReportStageRequest request;
  *request.mutable_lease() = lease_;
  ToProto(stage, request.mutable_stage());
  v1::LeaseStatus status;
  if (Retry([&](grpc::ClientContext* c) { return stub_->ReportStage(c, request, &status); })) {
    Update(status);
  }
}

void LeaseClient::Snapshot(const core::Snapshot& snapshot) {
  v1::ReportSnapshotRequest request;
  *request.mutable_lease() = lease_;
  ToProto(snapshot).SerializeToString(request.mutable_snapshot());
  v1::LeaseStatus status;
  if (Retry([&](grpc::ClientContext* c) { return stub_->ReportSnapshot(c, request, &status); })) {
    Update(status);
  }
}

void LeaseClient::Checkpoint(const std::string& state, std::int64_t samples_count) {
  v1::ReportCheckpointRequest request;
  *request.mutable_lease() = lease_;
  request.set_state(state);
  request.set_samples_count(samples_count);
  v1::LeaseStatus status;
  if (Retry([&](grpc::ClientContext* c) { return stub_->ReportCheckpoint(c, request, &status); })) {
    Update(status);
    spdlog::info("job {}: checkpoint at {} samples ({} bytes)", lease_.job_id(), samples_count,
                 state.size());
  }
}

void LeaseClient::Finish(v1::FinishJobRequest::Outcome outcome, const v1::JobResult& result,
                         const std::string& failure_reason) {
  if (!lost_) {
    v1::FinishJobRequest request;
    *request.mutable_lease() = lease_;
    request.set_outcome(outcome);
    if (outcome != v1::FinishJobRequest::RELEASED) *request.mutable_result() = result;
    request.set_failure_reason(failure_reason);
    google::protobuf::Empty empty;
    Retry([&](grpc::ClientContext* c) { return stub_->FinishJob(c, request, &empty); });
  }
  EndLease();
}

void LeaseClient::HeartbeatLoop() {
  std::unique_lock lock(mutex_);
  while (heartbeating_ && !lost_) {
    wake_.wait_for(lock, std::chrono::duration<double>(ttl_s_ / 3));
    if (!heartbeating_) break;
    lock.unlock();
    v1::HeartbeatRequest request;
    *request.mutable_lease() = lease_;
    v1::LeaseStatus status;
    try {
      if (Retry([&](grpc::ClientContext* c) { return stub_->Heartbeat(c, request, &status); })) {
        Update(status);
      }
    } catch (const FatalError& e) {
      spdlog::error("job {}: {}", lease_.job_id(), e.what());
      lost_ = true;
    }
    lock.lock();
  }
}

void LeaseClient::EndLease() {
  {
    std::lock_guard lock(mutex_);
    heartbeating_ = false;
  }
  wake_.notify_all();
  if (heartbeat_.joinable()) heartbeat_.join();
}

}  // namespace gyrocomp::server::worker
