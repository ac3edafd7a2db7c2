// RemoteJobs: the daemon's side of the lease protocol (proto/gyrocomp/v1/
// worker.proto). It grants a queued job to a remote worker under a lease,
// writes what the worker reports into the store (the daemon stays the only
// writer), and ends leases: on the worker's FinishJob, when a lease runs out
// (no call naming it for lease_ttl_s), when the job's cancel is requested,
// or when the worker's Slurm job is known to have ended.
//
// A lease lives in memory only: a daemon restart requeues every RUNNING job
// (JobStore::RecoverAfterCrash), and the workers' next calls, naming leases
// this process never granted, are refused like expired ones.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "daemon/event_hub.h"
#include "daemon/progress_tracker.h"
#include "gyrocomp/v1/worker.pb.h"
#include "store/job_store.h"

namespace gyrocomp::server::daemon {

struct RemoteJobsOptions {
  double lease_ttl_s = 30;             // a lease ends this long after the last call naming it
  double checkpoint_interval_s = 120;  // told to workers with each lease (the daemon's own)
  double reap_interval_s = 0.25;       // how often leases are checked for expiry and cancels
};

// How a worker that gyrocompd starts itself (local_mpi.h) names itself.
extern const char* const kOwnWorker;

struct LeaseInfo {
  std::string lease_id;
  std::string job_id;
  v1::WorkerIdentity worker;
  std::chrono::steady_clock::time_point deadline;
};

class RemoteJobs {
 public:
  RemoteJobs(store::JobStore& store, EventHub& hub, RemoteJobsOptions options);
  ~RemoteJobs();  // Stop()
  RemoteJobs(const RemoteJobs&) = delete;
  RemoteJobs& operator=(const RemoteJobs&) = delete;

  // The thread that ends expired and cancelled leases.
  void Start();
  void Stop();

  // The next queued job of as many MPI ranks as the worker runs
  // (WorkerIdentity.ranks, 0 meaning 1) under a new lease, or an empty
  // response if none. With `granted_lease_id`, the job Grant gave that lease
  // instead, once; throws store::StoreError (FAILED_PRECONDITION) for a
  // lease never granted or already taken.
  v1::LeaseJobResponse Lease(const v1::WorkerIdentity& worker,
                             const std::string& granted_lease_id = "");
  // A lease on `job`, already RUNNING (the local pool claimed it), for a
  // worker this daemon starts itself (mpirun gyrocomp-worker --lease ID):
  // the worker takes it with Lease(worker, ID). Returns the lease's id.
  std::string Grant(const store::Job& job, const v1::WorkerIdentity& worker);
  // Whether the lease is held, and whether its granted job was taken yet.
  bool Holds(const std::string& lease_id);
  bool Taken(const std::string& lease_id);
  // Ends a held lease whose worker will not report again (its process
  // exited before FinishJob): the job is queued again from its checkpoint,
  // or FAILED with `failure` when that is non-empty. False if not held.
  bool EndLease(const std::string& lease_id, const std::string& why,
                const std::string& failure = "");
  // Each of these renews the lease first and throws store::StoreError
  // (FAILED_PRECONDITION) if it is not held.
  v1::LeaseStatus Heartbeat(const v1::LeaseRef& lease);
  v1::LeaseStatus Samples(const v1::LeaseRef& lease, std::int64_t first_index,
                          const std::vector<std::string>& samples);
  v1::LeaseStatus Stage(const v1::LeaseRef& lease, const v1::StageReport& stage);
  // A serialized gyrocomp.v1.Snapshot, stored under its index.
  v1::LeaseStatus Snapshot(const v1::LeaseRef& lease, const std::string& snapshot);
  v1::LeaseStatus Checkpoint(const v1::LeaseRef& lease, const std::string& state,
                             std::int64_t samples_count);
  void Finish(const v1::FinishJobRequest& request);

  // The worker in this Slurm job is gone (its job ended `state`): end its
  // lease now rather than at the deadline.
  void EndLeasesOfSlurmJob(const std::string& slurm_job_id, const std::string& state);
  // Called (outside the lock) with each lease ended because its job's cancel
  // was requested: the Slurm launcher cancels the worker's Slurm job.
  void OnCancelled(std::function<void(const LeaseInfo&)> callback);

  std::vector<LeaseInfo> Leases();
  // One line for Job.placement (service.proto).
  std::string Placement(const store::Job& job);
  // What every queued job waits for, e.g. "waiting for a worker: Slurm job
  // 13 PENDING (Resources)"; empty: nothing to say.
  void SetQueueNote(std::string note);
  // The Slurm state of each worker's job, for Placement ("RUNNING on vm").
  void SetSlurmStates(std::map<std::string, std::string> states);

 private:
  // Renews and returns the lease, or throws.
  LeaseInfo& Held(const v1::LeaseRef& lease);
  v1::LeaseStatus Status(const std::string& job_id);
  // The lease and the worker's response for a job just claimed. Under mutex_.
  v1::LeaseJobResponse StartLease(const store::Job& job, const v1::WorkerIdentity& worker);
  // Ends a lease whose worker will not report again: the job goes back to
  // the queue (CANCELLED if its cancel was requested). Under mutex_.
  void Requeue(const LeaseInfo& lease, const std::string& why);
  void ReapLoop();

  store::JobStore& store_;
  EventHub& hub_;
  RemoteJobsOptions options_;
  std::mutex mutex_;  // guards everything below; held across a report's store write
  std::map<std::string, LeaseInfo> leases_;          // by lease id
  std::map<std::string, ProgressTracker> trackers_;  // by job id, each leased gyratory job
  std::map<std::string, std::string> notes_;         // job id -> why it is queued again
  // Slurm job id -> (the job its worker last handed back, from where it resumes).
  std::map<std::string, std::pair<std::string, std::string>> handed_back_;
  // Leases granted to workers this daemon started, until they take them.
  std::map<std::string, v1::LeaseJobResponse> granted_;
  std::string queue_note_;
  std::map<std::string, std::string> slurm_states_;
  std::function<void(const LeaseInfo&)> on_cancelled_;
  std::atomic<bool> stopping_{false};
  std::condition_variable wake_;
  std::thread reaper_;
};

}  // namespace gyrocomp::server::daemon
