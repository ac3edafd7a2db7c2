#include "daemon/local_mpi.h"

#include "daemon/spawn_child.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <spdlog/spdlog.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>
#include <utility>

extern char** environ;

namespace gyrocomp::server::daemon {

namespace {

using SteadyClock = std::chrono::steady_clock;

std::vector<std::string> Words(const std::string& text) {
  std::vector<std::string> words;
  std::istringstream in(text);
  for (std::string word; in >> word;) words.push_back(word);
  return words;
}

// The last line of the job's mpirun log with something in it, for a failure's reason.
std::string LastLine(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::string last;
  while (std::getline(in, line)) {
    if (line.find_first_not_of(" \t\r") != std::string::npos) last = line;
  }
  return last.substr(0, 300);
}

std::string Describe(int status) {
  if (WIFEXITED(status)) return "exited " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status)) return "was killed by signal " + std::to_string(WTERMSIG(status));
  return "ended (status " + std::to_string(status) + ")";
}

}  // namespace

std::vector<std::string> DefaultMpirunArgs() {
  std::vector<std::string> args = {"--oversubscribe",
                                   "--bind-to",
                                   "none",
                                   "--mca",
                                   "btl",
                                   "self,vader",
                                   "--mca",
                                   "btl_vader_single_copy_mechanism",
                                   "none"};
  if (geteuid() == 0) args.push_back("--allow-run-as-root");
  return args;
}

std::string DefaultWorkerPath() {
  std::error_code error;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", error);
  if (!error) {
    // Installed side by side; in the build tree gyrocompd is in server/daemon/
    // and the tests in tests/...: look in server/worker/ from the build root.
    std::vector<std::filesystem::path> candidates = {
        self.parent_path() / "gyrocomp-worker",
        self.parent_path().parent_path() / "worker" / "gyrocomp-worker"};
    for (std::filesystem::path dir = self.parent_path(); !dir.empty() && dir != dir.root_path();
         dir = dir.parent_path()) {
      candidates.push_back(dir / "server" / "worker" / "gyrocomp-worker");
    }
    for (const std::filesystem::path& candidate : candidates) {
      if (std::filesystem::exists(candidate)) return candidate.string();
    }
  }
  return "gyrocomp-worker";
}

LocalMpiLauncher::LocalMpiLauncher(store::JobStore& store, RemoteJobs& remote,
                                   LocalMpiOptions options)
    : store_(store), remote_(remote), options_(std::move(options)) {
  if (options_.worker_path.empty()) options_.worker_path = DefaultWorkerPath();
}

std::vector<std::string> LocalMpiLauncher::Command(int ranks, int threads,
                                                   const std::string& lease_id) const {
  std::vector<std::string> argv = {options_.mpirun, "-np", std::to_string(ranks)};
  const std::vector<std::string> extra =
      options_.mpirun_args.empty() ? DefaultMpirunArgs() : Words(options_.mpirun_args);
  argv.insert(argv.end(), extra.begin(), extra.end());
  for (const std::string& arg :
       {options_.worker_path, std::string("--daemon"), options_.socket, std::string("--lease"),
        lease_id, std::string("--cpus"), std::to_string(threads)}) {
    argv.push_back(arg);
  }
  return argv;
}

void LocalMpiLauncher::Run(const store::Job& job, int ranks, int threads,
                           const std::atomic<bool>& stopping) {
  v1::WorkerIdentity identity;
  identity.set_worker_id(std::string(kOwnWorker) + " (mpirun -np " + std::to_string(ranks) + ")");
  char host[256] = {};
  gethostname(host, sizeof host - 1);
  identity.set_host(host);
  identity.set_cpus(ranks * threads);
  identity.set_ranks(ranks);
  const std::string lease_id = remote_.Grant(job, identity);
  const std::vector<std::string> argv = Command(ranks, threads, lease_id);
  std::error_code ignored;
  std::filesystem::create_directories(options_.log_dir, ignored);
  const std::string log = (std::filesystem::path(options_.log_dir) / (job.id + ".log")).string();
  std::string command;
  for (const std::string& arg : argv) command += (command.empty() ? "" : " ") + arg;
  spdlog::info("job {}: running on {} MPI ranks: {} (output in {})", job.id, ranks, command, log);

  const int out = ::open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0600);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  if (out >= 0) {
    posix_spawn_file_actions_adddup2(&actions, out, 1);
    posix_spawn_file_actions_adddup2(&actions, out, 2);
  }
  // Its own process group, so that a Ctrl-C meant for gyrocompd reaches
  // mpirun only as the SIGUSR2 of a graceful stop.
  pid_t pid = -1;
  const int spawned = SpawnChild(argv, actions, /*own_process_group=*/true, &pid);
  if (out >= 0) ::close(out);
  if (spawned != 0) {
    remote_.EndLease(lease_id, "",
                     "ranks " + std::to_string(ranks) + ": '" + options_.mpirun +
                         "' cannot be started (" + std::strerror(spawned) +
                         "); a job with ranks > 1 needs MPI's mpirun on gyrocompd's machine "
                         "(--mpirun), or ranks 1");
    return;
  }

  int status = 0;
  bool signalled = false;
  SteadyClock::time_point stop_at{};
  for (;;) {
    const pid_t done = waitpid(pid, &status, WNOHANG);
    if (done == pid || (done < 0 && errno != EINTR)) break;
    if (stopping && !signalled) {
      // mpirun forwards SIGUSR2 to every rank: gyrocomp-worker takes it as
      // SIGTERM (checkpoint, hand the job back, exit).
      kill(pid, SIGUSR2);
      signalled = true;
      stop_at = SteadyClock::now();
    }
    if (signalled && std::chrono::duration<double>(SteadyClock::now() - stop_at).count() >
                         options_.stop_grace_s) {
      spdlog::warn("job {}: mpirun did not stop within {} s of SIGUSR2: killing it", job.id,
                   options_.stop_grace_s);
      kill(-pid, SIGKILL);
      kill(pid, SIGKILL);
      signalled = false;
      stop_at = SteadyClock::now() + std::chrono::hours(24);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }

  if (!remote_.Holds(lease_id)) {
    // FinishJob came (or the lease ended otherwise: a cancel, a requeue).
    std::lock_guard lock(mutex_);
    failures_.erase(job.id);
    return;
  }
  const std::string why = "mpirun -np " + std::to_string(ranks) + " " + Describe(status);
  const std::string last = LastLine(log);
  if (stopping) {
    remote_.EndLease(lease_id, why + " at gyrocompd's shutdown");
    return;
  }
  if (!remote_.Taken(lease_id)) {
    remote_.EndLease(lease_id, "",
                     why + " before its rank 0 took the job" + (last.empty() ? "" : ": " + last) +
                         " (" + log + ")");
    return;
  }
  int failures = 0;
  {
    std::lock_guard lock(mutex_);
    failures = ++failures_[job.id];
    if (failures >= options_.max_rank_failures) failures_.erase(job.id);
  }
  if (failures >= options_.max_rank_failures) {
    remote_.EndLease(lease_id, "",
                     why + " before the job's end, " + std::to_string(failures) +
                         " times in a row (a rank died; see " + log + ")" +
                         (last.empty() ? "" : ": " + last));
    return;
  }
  remote_.EndLease(lease_id, why + " before the job's end (a rank died, mpirun ended the others)");
}

}  // namespace gyrocomp::server::daemon
