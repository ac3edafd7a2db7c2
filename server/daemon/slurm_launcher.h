// SlurmLauncher: gyrocompd --slurm. While jobs are queued it keeps up to
// max_workers gyrocomp-worker jobs in Slurm (sbatch), one worker per Slurm
// job; for jobs with ranks N > 1 (JobSpec.ranks), worker jobs of N tasks
// that start the worker with `srun -n N` and run only such jobs; it cancels them (scancel) when the queue drains and they sit idle,
// and the one running a job whose cancel was requested. It finds its own
// Slurm jobs by their name (squeue --name), so after a restart it takes
// back the workers it submitted before instead of submitting more. Slurm's
// states are read back into what `gyrocomp show` says (Job.placement), and
// a worker whose Slurm job ended (TIMEOUT, NODE_FAIL, PREEMPTED, ...) has
// its lease ended at once, its job queued again from its checkpoint.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <map>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "daemon/remote_jobs.h"
#include "daemon/slurm_commands.h"
#include "store/job_store.h"

namespace gyrocomp::server::daemon {

struct SlurmOptions {
  bool enabled = false;
  std::string partition;   // empty: the cluster's default partition
  std::string account;     // empty: the user's default account
  std::string time_limit;  // sbatch --time (e.g. "04:00:00"); empty: the partition's default
  int cpus_per_worker = 1;
  int max_workers = 4;
  // The Slurm job name that marks this daemon's workers; empty: derived
  // from the store's path, so two daemons on one cluster never mix theirs.
  std::string job_name;
  std::string worker_path;     // gyrocomp-worker on the compute nodes
  std::string script;          // a batch script to submit; empty: sbatch --wrap
  std::string daemon_address;  // host:port of the worker port, as the nodes reach it
  std::string worker_args;     // more flags for every worker (e.g. "--tls-ca /etc/gyrocomp/ca.pem")
  // srun's flags for a worker of several ranks (srun SRUN_ARGS gyrocomp-worker ...).
  std::string srun_args = "--mpi=pmix";
  std::string output_dir;      // the workers' Slurm output files
  double poll_interval_s = 2;  // squeue every this often
  double idle_grace_s = 10;    // an idle worker is cancelled this long after the queue drained
};

class SlurmLauncher {
 public:
  SlurmLauncher(store::JobStore& store, RemoteJobs& remote, SlurmOptions options);
  ~SlurmLauncher();  // Stop()
  SlurmLauncher(const SlurmLauncher&) = delete;
  SlurmLauncher& operator=(const SlurmLauncher&) = delete;

  void Start();
  // Stops polling; the Slurm jobs stay (a restarted daemon takes them back).
  void Stop();
  const std::string& job_name() const { return options_.job_name; }

 private:
  void Loop();
  void Poll();
  void Submit(int count, int ranks);
  void Cancel(const std::string& slurm_job_id, const std::string& why);

  store::JobStore& store_;
  RemoteJobs& remote_;
  SlurmOptions options_;
  std::atomic<bool> stopping_{false};
  std::mutex mutex_;
  std::condition_variable wake_;
  std::thread thread_;
  bool first_poll_ = true;
  std::set<std::string> ended_;      // Slurm jobs seen in a final state (handled once)
  std::set<std::string> cancelled_;  // Slurm jobs this daemon scancelled
  std::map<std::string, std::chrono::steady_clock::time_point> idle_since_;
};

}  // namespace gyrocomp::server::daemon
