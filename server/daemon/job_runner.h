// JobRunner: the local worker pool, one kind of worker (remote ones lease
// jobs through the WorkerService, remote_jobs.h). Each worker claims the next QUEUED job from the
// store (highest priority, then oldest; the QUEUED -> RUNNING transition is a
// compare-and-set, so two workers never run one job), runs it on core, and
// records the outcome: samples in batches as they come (and live through
// the EventHub), checkpoints at a wall-time interval, then the result and
// the final state.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "daemon/event_hub.h"
#include "daemon/local_mpi.h"
#include "store/job_store.h"

namespace gyrocomp::server::daemon {

struct JobRunnerOptions {
  int workers = 1;                      // jobs run at once (0: remote workers only)
  double checkpoint_interval_s = 120;   // wall seconds between checkpoints of a running job
  double cancel_poll_interval_s = 0.2;  // wall seconds between reads of a job's cancel flag
  int sample_batch = 50;                // samples per store write ...
  double sample_flush_interval_s = 1;   // ... or fewer, at most this long after the first
  double idle_poll_interval_s = 1;      // a worker with nothing to do looks again after this
  // A job's end that the store refused (a full disk) is retried, the wait
  // doubling from the first to the most, until the store takes it.
  double store_retry_initial_s = 0.1;
  double store_retry_max_s = 5;
};

class JobRunner {
 public:
  JobRunner(store::JobStore& store, EventHub& hub, JobRunnerOptions options);
  ~JobRunner();  // Stop()
  JobRunner(const JobRunner&) = delete;
  JobRunner& operator=(const JobRunner&) = delete;

  // Jobs with ranks > 1 run through it (mpirun); unset, they FAIL. Before Start.
  void SetMpiLauncher(LocalMpiLauncher* launcher) { mpi_ = launcher; }
  void Start();
  // A job was queued (or a cancel requested): wake an idle worker now.
  void Wake();
  // Graceful stop: running gyratory jobs take a checkpoint (once in stage
  // IV) and go back to QUEUED, to resume at the next start; then the
  // workers exit. Idempotent.
  void Stop();

 private:
  class StoreReporter;  // where a local run's output goes (job_runner.cc)

  void WorkerLoop(int worker);
  bool ClaimNext(store::Job* job);
  void RunJob(const store::Job& job);
  // Marks the RUNNING job FAILED, retrying with backoff until the store
  // takes it or the runner stops.
  void RecordFailure(const store::Job& job, const std::string& reason);

  store::JobStore& store_;
  EventHub& hub_;
  JobRunnerOptions options_;
  std::atomic<bool> stopping_{false};
  std::mutex mutex_;  // guards claiming and the wake-up below
  std::condition_variable wake_;
  std::uint64_t wake_count_ = 0;
  std::vector<std::thread> threads_;
  LocalMpiLauncher* mpi_ = nullptr;
};

}  // namespace gyrocomp::server::daemon
