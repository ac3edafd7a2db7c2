#include "daemon/slurm_launcher.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <map>
#include <utility>

#include "gyrocomp/v1/spec.pb.h"

namespace gyrocomp::server::daemon {

namespace {

using SteadyClock = std::chrono::steady_clock;

// Single quotes for sh, for sbatch --wrap.
std::string ShellQuoted(const std::string& text) {
  std::string out = "'";
  for (char c : text) {
    if (c == '\'') {
      out += "'\\''";
    } else {
      out += c;
    }
  }
  return out + "'";
}

std::string FirstLine(const std::string& text) {
  const std::string line = text.substr(0, text.find('\n'));
  return line.substr(0, 300);
}

}  // namespace

SlurmLauncher::SlurmLauncher(store::JobStore& store, RemoteJobs& remote, SlurmOptions options)
    : store_(store), remote_(remote), options_(std::move(options)) {}

SlurmLauncher::~SlurmLauncher() { Stop(); }

void SlurmLauncher::Start() {
  remote_.OnCancelled([this](const LeaseInfo& lease) {
    if (!lease.worker.slurm_job_id().empty()) {
      Cancel(lease.worker.slurm_job_id(),
             "it was running job " + lease.job_id + ", whose cancel was requested");
    }
  });
  thread_ = std::thread([this] { Loop(); });
}

void SlurmLauncher::Stop() {
  stopping_ = true;
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void SlurmLauncher::Loop() {
  while (!stopping_) {
    try {
      Poll();
    } catch (const std::exception& e) {
      spdlog::error("slurm: {}", e.what());
    }
    std::unique_lock lock(mutex_);
    wake_.wait_for(lock, std::chrono::duration<double>(options_.poll_interval_s),
                   [this] { return stopping_.load(); });
  }
}

void SlurmLauncher::Poll() {
  const CommandResult listed =
      RunCommand({"squeue", "--noheader", "--states=all", "--name=" + options_.job_name,
                  std::string("--format=") + kSqueueFormat});
  if (listed.exit_code != 0) {
    spdlog::error("slurm: squeue failed (exit {}): {}", listed.exit_code, FirstLine(listed.err));
    return;
  }
  const std::vector<SlurmJob> jobs = ParseSqueue(listed.out);

  // The queue first, then the leases: a job leased in between is then
  // counted once (as leased), never as neither. Queued jobs by their MPI
  // ranks: a worker job runs jobs of its own ranks only.
  std::map<int, std::int64_t> queued_by_ranks;
  store_.NextQueued([&queued_by_ranks](const store::Job& job) {
    v1::JobSpec spec;
    spec.ParseFromString(job.spec);
    ++queued_by_ranks[std::max(1, spec.has_ranks() ? spec.ranks() : 1)];
    return false;  // visit them all
  });
  std::int64_t queued = 0;
  for (const auto& [ranks, count] : queued_by_ranks) queued += count;
  const std::vector<LeaseInfo> leases = remote_.Leases();
  std::set<std::string> leased_by;
  for (const LeaseInfo& lease : leases) {
    if (!lease.worker.slurm_job_id().empty()) leased_by.insert(lease.worker.slurm_job_id());
  }

  // The active worker jobs, by their ranks.
  struct Workers {
    std::vector<std::string> pending;
    std::vector<std::string> running;
    std::int64_t leased = 0;
  };
  std::map<int, Workers> by_ranks;
  std::vector<std::string> pending;
  std::vector<std::string> running;
  std::map<std::string, std::string> states;
  std::string pending_note;
  for (const SlurmJob& job : jobs) {
    if (SlurmJobActive(job.state)) {
      states[job.id] = job.state + (job.nodes.empty() ? "" : " on " + job.nodes);
      Workers& workers = by_ranks[job.ranks];
      if (leased_by.count(job.id)) ++workers.leased;
      if (job.state == "PENDING") {
        pending.push_back(job.id);
        workers.pending.push_back(job.id);
        if (pending_note.empty()) {
          pending_note = "Slurm job " + job.id + " PENDING (" + job.reason + ")";
        }
      } else {
        running.push_back(job.id);
        workers.running.push_back(job.id);
      }
      continue;
    }
    // Its processes are being stopped: a worker stopped by SIGTERM may still
    // be handing its job back. The final state comes next.
    if (job.state == "COMPLETING") continue;
    if (!ended_.insert(job.id).second) continue;
    // A worker's end: what it ran goes back to the queue now, not at its
    // lease's deadline (a cancel of ours is already handled).
    if (first_poll_) continue;  // ended before this daemon started: nothing of ours holds it
    bool ours = false;
    {
      std::lock_guard lock(mutex_);
      ours = cancelled_.count(job.id) > 0;
    }
    if (!ours) {
      spdlog::info("slurm: worker job {} ended {}{}", job.id, job.state,
                   job.reason.empty() || job.reason == "None" ? "" : " (" + job.reason + ")");
    }
    remote_.EndLeasesOfSlurmJob(job.id, job.state);
  }
  remote_.SetSlurmStates(states);

  if (first_poll_) {
    first_poll_ = false;
    if (!pending.empty() || !running.empty()) {
      std::string list;
      for (const auto& [id, state] : states) list += (list.empty() ? "" : ", ") + id + " " + state;
      spdlog::info("slurm: re-attached to {} worker job(s) named {}: {}", states.size(),
                   options_.job_name, list);
    }
  }

  const int active = static_cast<int>(pending.size() + running.size());
  int budget = options_.max_workers - active;  // worker jobs that may still be submitted
  for (const auto& [ranks, count] : queued_by_ranks) by_ranks[ranks];
  const SteadyClock::time_point now = SteadyClock::now();
  for (auto& [ranks, workers] : by_ranks) {
    const auto found = queued_by_ranks.find(ranks);
    const std::int64_t waiting = found == queued_by_ranks.end() ? 0 : found->second;
    if (waiting > 0) {
      for (const std::string& id : workers.running) idle_since_.erase(id);
      const int have = static_cast<int>(workers.pending.size() + workers.running.size());
      const int wanted =
          static_cast<int>(std::min<std::int64_t>(options_.max_workers, waiting + workers.leased));
      const int missing = std::min(wanted - have, budget);
      if (missing > 0) {
        Submit(missing, ranks);
        budget -= missing;
      }
      continue;
    }
    // No job of these ranks waits: workers still waiting for a node are not
    // needed, and running ones without a job are cancelled once idle a while.
    for (const std::string& id : workers.pending) Cancel(id, "the queue is empty");
    for (const std::string& id : workers.running) {
      if (leased_by.count(id)) {
        idle_since_.erase(id);
        continue;
      }
      const auto [at, inserted] = idle_since_.emplace(id, now);
      if (std::chrono::duration<double>(now - at->second).count() >= options_.idle_grace_s) {
        Cancel(id, "the queue is empty and it is idle");
      }
    }
  }
  if (queued > 0) {
    remote_.SetQueueNote(pending_note.empty()
                             ? "waiting for a worker (" + std::to_string(running.size()) +
                                   " Slurm worker(s) running, at most " +
                                   std::to_string(options_.max_workers) + ")"
                             : "waiting for a worker: " + pending_note);
    return;
  }
  remote_.SetQueueNote("");
}

void SlurmLauncher::Submit(int count, int ranks) {
  for (int i = 0; i < count; ++i) {
    std::vector<std::string> argv = {
        "sbatch",
        "--parsable",
        "--job-name=" + options_.job_name,
        "--ntasks=" + std::to_string(ranks),
        "--cpus-per-task=" + std::to_string(options_.cpus_per_worker),
        "--output=" + options_.output_dir + "/%x-%j.out",
    };
    // A worker of several ranks: srun starts them as one MPI job in the
    // allocation (the script's GYROCOMP_LAUNCH), and the comment says how
    // many, for the next squeue.
    const std::string launch = ranks > 1 ? "srun " + options_.srun_args + " " : "";
    if (ranks > 1) argv.push_back("--comment=" + RanksComment(ranks));
    std::string exports = "--export=ALL,GYROCOMP_DAEMON=" + options_.daemon_address;
    if (ranks > 1) exports += ",GYROCOMP_LAUNCH=srun " + options_.srun_args;
    if (!options_.partition.empty()) argv.push_back("--partition=" + options_.partition);
    if (!options_.account.empty()) argv.push_back("--account=" + options_.account);
    if (!options_.time_limit.empty()) argv.push_back("--time=" + options_.time_limit);
    const std::string worker_command =
        ShellQuoted(options_.worker_path) + " --daemon " + ShellQuoted(options_.daemon_address) +
        " --cpus " + std::to_string(options_.cpus_per_worker) +
        (options_.worker_args.empty() ? "" : " " + options_.worker_args);
    if (options_.script.empty()) {
      argv.push_back(exports);
      argv.push_back("--wrap=exec " + launch + worker_command);
    } else {
      // The script execs "$GYROCOMP_WORKER" "$@" (deploy/slurm/gyrocomp-worker.sbatch).
      argv.push_back(exports + ",GYROCOMP_WORKER=" + options_.worker_path);
      argv.push_back(options_.script);
      for (const std::string& arg :
           {std::string("--daemon"), options_.daemon_address, std::string("--cpus"),
            std::to_string(options_.cpus_per_worker)}) {
        argv.push_back(arg);
      }
      std::size_t start = 0;
      while (start < options_.worker_args.size()) {
        const std::size_t space = options_.worker_args.find(' ', start);
        const std::string arg = options_.worker_args.substr(
            start, space == std::string::npos ? std::string::npos : space - start);
        if (!arg.empty()) argv.push_back(arg);
        if (space == std::string::npos) break;
        start = space + 1;
      }
    }
    const CommandResult submitted = RunCommand(argv);
    if (submitted.exit_code != 0) {
      std::string command;
      for (const std::string& arg : argv)
        command += (command.empty() ? "" : " ") + ShellQuoted(arg);
      spdlog::error("slurm: sbatch failed (exit {}): {} (the command: {})", submitted.exit_code,
                    FirstLine(submitted.err), command);
      return;
    }
    spdlog::info("slurm: submitted worker job {} ({}{} CPUs{}{})", FirstLine(submitted.out),
                 ranks > 1 ? std::to_string(ranks) + " MPI ranks of " : "",
                 options_.cpus_per_worker,
                 options_.partition.empty() ? "" : ", partition " + options_.partition,
                 options_.time_limit.empty() ? "" : ", time " + options_.time_limit);
  }
}

void SlurmLauncher::Cancel(const std::string& slurm_job_id, const std::string& why) {
  {
    std::lock_guard lock(mutex_);
    if (!cancelled_.insert(slurm_job_id).second) return;
  }
  const CommandResult result = RunCommand({"scancel", slurm_job_id});
  if (result.exit_code != 0) {
    spdlog::error("slurm: scancel {} failed (exit {}): {}", slurm_job_id, result.exit_code,
                  FirstLine(result.err));
    std::lock_guard lock(mutex_);
    cancelled_.erase(slurm_job_id);
    return;
  }
  spdlog::info("slurm: cancelled worker job {}: {}", slurm_job_id, why);
}

}  // namespace gyrocomp::server::daemon
