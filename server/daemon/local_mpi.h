// LocalMpiLauncher: how gyrocompd's local pool runs a job with ranks > 1
// (JobSpec.ranks). The pool's worker that claimed the job grants it a lease
// (RemoteJobs::Grant) and starts
//   mpirun -np RANKS <mpirun-args> gyrocomp-worker --daemon unix:SOCKET --lease ID
// whose rank 0 takes the job over the daemon's own worker socket (a unix
// socket in the store's folder, this user's alone) and reports as any
// remote worker does; the other ranks get the job from rank 0 (docs/cluster.md).
// So one runner, the worker's, runs every multi-rank job, here or on Slurm.
// When mpirun exits with the lease still held (a rank died: mpirun ends the
// others), the job goes back to the queue and resumes from its last
// checkpoint; after max_rank_failures such ends in a row, or if mpirun
// cannot start it at all, it FAILS with the reason. A shutdown sends
// SIGUSR2 to mpirun, which forwards it to every rank: they checkpoint and
// hand the job back.
#pragma once

#include <atomic>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include "daemon/remote_jobs.h"
#include "store/job_store.h"

namespace gyrocomp::server::daemon {

struct LocalMpiOptions {
  std::string mpirun = "mpirun";
  // Extra mpirun flags, space-separated; empty: DefaultMpirunArgs().
  std::string mpirun_args;
  std::string worker_path;    // gyrocomp-worker; empty: beside gyrocompd, else PATH
  std::string socket;         // the daemon's own worker socket ("unix:/path"), set by Daemon
  std::string log_dir;        // each job's mpirun output, <log_dir>/<job id>.log; set by Daemon
  int max_rank_failures = 3;  // mpirun ends in a row (no FinishJob) before the job FAILS
  double stop_grace_s = 60;   // after SIGUSR2 at a shutdown, SIGKILL this much later
};

// Open MPI's: --oversubscribe (ranks beyond the cores mpirun counts),
// --bind-to none (a rank's threads are not pinned to one core, nor two
// jobs' ranks to the same ones), shared memory without the single-copy
// path that needs ptrace rights (containers), as cmake/mpi.cmake's test
// flags; and --allow-run-as-root when gyrocompd runs as root.
std::vector<std::string> DefaultMpirunArgs();

// gyrocomp-worker beside this process (installed), or in the build tree's
// server/worker/; else "gyrocomp-worker" (PATH).
std::string DefaultWorkerPath();

class LocalMpiLauncher {
 public:
  LocalMpiLauncher(store::JobStore& store, RemoteJobs& remote, LocalMpiOptions options);

  // Runs the RUNNING job `job` (claimed by the caller) on `ranks` processes
  // and returns when mpirun has exited; the job's end is recorded by then
  // (through the lease, or here). `stopping`: the daemon is shutting down.
  void Run(const store::Job& job, int ranks, int threads, const std::atomic<bool>& stopping);

  // The mpirun command line for a lease (for the log and the tests).
  std::vector<std::string> Command(int ranks, int threads, const std::string& lease_id) const;

 private:
  store::JobStore& store_;
  RemoteJobs& remote_;
  LocalMpiOptions options_;
  std::mutex mutex_;
  std::map<std::string, int> failures_;  // job id -> mpirun ends in a row without FinishJob
};

}  // namespace gyrocomp::server::daemon
