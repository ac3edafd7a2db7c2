// LeaseClient: a gyrocomp-worker's side of the lease protocol
// (proto/gyrocomp/v1/worker.proto). It holds one lease at a time: a
// heartbeat thread renews it every third of its time to live, and the run's
// reports (a RunReporter) go to the daemon, retried while the daemon cannot
// be reached. Once the daemon refuses the lease (it expired, the job was
// cancelled, the daemon restarted) or has been out of reach for longer
// than the lease lasts, the lease is lost: the run is stopped through
// CancelRequested and nothing more is reported for it.
#pragma once

#include <grpcpp/grpcpp.h>

#include <atomic>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "daemon/job_execution.h"
#include "gyrocomp/v1/worker.grpc.pb.h"

namespace gyrocomp::server::worker {

// UNAUTHENTICATED, INVALID_ARGUMENT and the like: retrying cannot help.
class FatalError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class LeaseClient final : public daemon::RunReporter {
 public:
  LeaseClient(std::shared_ptr<grpc::Channel> channel, std::string token,
              v1::WorkerIdentity identity);
  ~LeaseClient() override;  // EndLease()

  // The next job under a new lease (and the heartbeats begin), or nullopt
  // if none is queued or the daemon cannot be reached now. With
  // `granted_lease_id`: the job the daemon granted this process when it
  // started it (mpirun gyrocomp-worker --lease ID); FatalError if it did not.
  std::optional<v1::LeaseJobResponse> Lease(const std::string& granted_lease_id = "");
  // The run is over: report its end (unless the lease was lost) and stop the heartbeats.
  void Finish(v1::FinishJobRequest::Outcome outcome, const v1::JobResult& result,
              const std::string& failure_reason);
  bool lease_lost() const { return lost_; }

  // RunReporter.
  void Samples(std::int64_t first_index, const std::vector<std::string>& samples) override;
  void Stage(const core::StageReport& stage) override;
  void Checkpoint(const std::string& state, std::int64_t samples_count) override;
  void Snapshot(const core::Snapshot& snapshot) override;
  bool CancelRequested() override { return cancel_requested_ || lost_; }

 private:
  // Calls `call` until it succeeds, the lease is refused or lost, or a
  // fatal status (thrown). Returns whether it succeeded.
  bool Retry(const std::function<grpc::Status(grpc::ClientContext*)>& call);
  void HeartbeatLoop();
  void EndLease();
  void Update(const v1::LeaseStatus& status);

  std::unique_ptr<v1::WorkerService::Stub> stub_;
  std::string token_;
  v1::WorkerIdentity identity_;
  v1::LeaseRef lease_;
  double ttl_s_ = 30;
  std::atomic<std::int64_t> last_ok_ns_{0};  // steady clock: the last call the daemon took
  std::atomic<bool> cancel_requested_{false};
  std::atomic<bool> lost_{false};
  std::mutex mutex_;
  std::condition_variable wake_;
  bool heartbeating_ = false;
  std::thread heartbeat_;
};

}  // namespace gyrocomp::server::worker
