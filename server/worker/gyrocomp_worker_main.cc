// gyrocomp-worker: runs gyrocompd's jobs on this machine's cores. It leases
// one queued job at a time from the daemon's worker port, runs it, reports
// its samples, checkpoints and result, and leases the next; it exits after
// --idle-exit-s with nothing to do. SIGTERM (scancel, a Slurm time limit,
// preemption) checkpoints the job in hand, hands it back to the queue and
// exits 0. docs/cluster.md.
//
// Started by mpirun or srun as several ranks (built with GYROCOMP_MPI), it
// runs jobs of that many ranks (JobSpec.ranks): rank 0 leases and talks to
// the daemon; the other ranks get each job (spec, checkpoint) from rank 0
// through the communicator and run it with it, reporting nothing; a stop
// (SIGTERM, or SIGUSR2, which mpirun forwards) or a cancel is decided at
// the same poll on every rank (job_execution.h). A rank that fails ends
// them all (MPI_Abort).
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <thread>

#include "daemon/job_execution.h"
#include "daemon/spec_check.h"
#include "daemon/token_auth.h"
#include "lease_client.h"

#ifdef GYROCOMP_HAVE_MPI
#include "mpi_communicator.h"
#endif

namespace {

namespace worker = gyrocomp::server::worker;
namespace daemon = gyrocomp::server::daemon;
namespace v1 = gyrocomp::v1;

std::atomic<bool> g_stopping{false};

extern "C" void OnStopSignal(int) { g_stopping = true; }

std::string Env(const char* name) {
  const char* value = std::getenv(name);
  return value ? value : "";
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  if (!in || text.str().empty()) throw std::runtime_error("--tls-ca " + path + ": cannot read it");
  return text.str();
}

std::string HostName() {
  char name[256] = {};
  gethostname(name, sizeof name - 1);
  return name;
}

// The launcher's count of processes (mpirun, srun) from its environment; 0: none.
[[maybe_unused]] int LaunchedRanks() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_SIZE", "MPI_LOCALNRANKS"}) {
    const std::string value = Env(name);
    if (!value.empty()) return std::atoi(value.c_str());
  }
  return 0;
}

// What rank 0 tells the other ranks next, as the first byte of its message.
constexpr char kRunJob = 'J';  // then a serialized LeaseJobResponse
constexpr char kIdle = 'I';    // nothing yet: ask again
constexpr char kExit = 'X';

// Ranks other than 0: run what rank 0 sends until it says exit.
int FollowRankZero(gyrocomp::core::Communicator& ranks) {
  for (;;) {
    const std::vector<std::string> all = ranks.AllGather("");
    const std::string& order = all[0];
    if (order.empty() || order[0] == kExit) return 0;
    if (order[0] != kRunJob) continue;
    v1::LeaseJobResponse lease;
    if (!lease.ParseFromString(order.substr(1))) ranks.Abort("rank 0 sent an unreadable job");
    daemon::ExecutionOptions options;
    if (lease.checkpoint_interval_s() > 0)
      options.checkpoint_interval_s = lease.checkpoint_interval_s();
    options.communicator = &ranks;
    daemon::NullReporter silent;
    try {
      daemon::ExecuteJob(lease.spec(), lease.checkpoint().empty() ? nullptr : &lease.checkpoint(),
                         lease.first_sample_index(), silent, options, g_stopping);
    } catch (const std::exception& e) {
      ranks.Abort("rank " + std::to_string(ranks.rank()) + ": job " + lease.job_id() + ": " +
                  e.what());
    }
  }
}

constexpr const char* kExamples =
    "Examples:\n"
    "  gyrocomp-worker --daemon 127.0.0.1:50052\n"
    "  gyrocomp-worker --daemon head:50052 --tls-ca /etc/gyrocomp/ca.pem \\\n"
    "                  --token-file /etc/gyrocomp/worker-token\n"
    "  (under Slurm, gyrocompd --slurm submits it; deploy/slurm/gyrocomp-worker.sbatch)\n"
    "  mpirun -np 2 gyrocomp-worker --daemon 127.0.0.1:50052\n"
    "      runs the daemon's jobs with ranks 2 (srun -n 2 under Slurm)\n"
    "Exit codes: 0 idle for --idle-exit-s, or stopped by SIGTERM/SIGINT (the job in hand\n"
    "back in the queue); 1 refused by the daemon (a wrong worker token) or an internal\n"
    "error; 64 a bad command line.";

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"gyrocomp-worker: runs gyrocompd's queued jobs on this machine."};
  std::string address = Env("GYROCOMP_DAEMON");
  std::string token_file;
  std::string tls_ca;
  std::string tls_server_name;
  bool tls = false;
  double idle_exit_s = 60;
  double poll_interval_s = 0.5;
  int cpus = 0;
  std::string id;
  std::string granted_lease;
  app.add_option("--daemon", address,
                 "host:port of gyrocompd's worker port (default: $GYROCOMP_DAEMON)");
  app.add_option("--token-file", token_file,
                 "File holding the worker token (default: $GYROCOMP_WORKER_TOKEN, if set)")
      ->check(CLI::ExistingFile);
  app.add_flag("--tls", tls, "Connect with TLS (the system's root certificates)");
  app.add_option("--tls-ca", tls_ca, "PEM root certificate to trust (implies --tls)")
      ->check(CLI::ExistingFile);
  app.add_option("--tls-server-name", tls_server_name, "Name to expect in the certificate");
  app.add_option("--idle-exit-s", idle_exit_s, "Exit after this long with no job to run (0: never)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--poll-interval-s", poll_interval_s, "Wall seconds between asks for a job")
      ->check(CLI::Range(0.01, 60.0))
      ->capture_default_str();
  app.add_option("--cpus", cpus, "Cores this worker was given, for the daemon's log")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--id", id, "This worker's id (default: host:pid)");
  app.add_option("--lease", granted_lease,
                 "Run the one job the daemon granted under this lease, then exit (how "
                 "gyrocompd's local pool runs a job with ranks > 1 through mpirun)");
  app.footer(kExamples);
  try {
    app.parse(argc, argv);
    if (address.empty()) throw CLI::RequiredError("--daemon (or GYROCOMP_DAEMON)");
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 64;
  }

  // Several ranks: MPI, rank 0 leading.
  std::unique_ptr<gyrocomp::core::Communicator> world;
#ifdef GYROCOMP_HAVE_MPI
  std::optional<gyrocomp::mpi::MpiSession> session;
  if (gyrocomp::mpi::MpiSession::Launched()) {
    session.emplace(&argc, &argv);
    world = std::make_unique<gyrocomp::mpi::MpiCommunicator>();
  }
#else
  if (LaunchedRanks() > 1) {
    spdlog::critical(
        "gyrocomp-worker: started as {} ranks, but built without MPI (GYROCOMP_MPI): "
        "it can run only jobs of one rank",
        LaunchedRanks());
    return 1;
  }
#endif
  // After MPI's initialisation, which may set handlers of its own.
  std::signal(SIGTERM, OnStopSignal);
  std::signal(SIGINT, OnStopSignal);
  std::signal(SIGUSR2, OnStopSignal);  // mpirun forwards it to every rank (SIGTERM it does not)

  gyrocomp::core::Communicator* ranks = world && world->size() > 1 ? world.get() : nullptr;
  if (ranks && ranks->rank() != 0) {
    spdlog::set_level(spdlog::level::warn);  // rank 0 speaks for the job
    return FollowRankZero(*ranks);
  }
  // Rank 0 (or the only one) tells the others what to do; on any way out, exit.
  const auto order = [ranks](char what, const std::string& payload = "") {
    if (ranks) ranks->AllGather(std::string(1, what) + payload);
  };
  struct ExitOrder {
    std::function<void()> send;
    ~ExitOrder() { send(); }
  } exit_order{[&order] { order(kExit); }};

  try {
    std::string token = Env("GYROCOMP_WORKER_TOKEN");
    if (!token_file.empty()) token = daemon::ReadTokenFile(token_file);
    std::shared_ptr<grpc::ChannelCredentials> credentials = grpc::InsecureChannelCredentials();
    grpc::ChannelArguments arguments;
    arguments.SetMaxSendMessageSize(256 << 20);
    if (tls || !tls_ca.empty()) {
      grpc::SslCredentialsOptions ssl;
      if (!tls_ca.empty()) ssl.pem_root_certs = ReadFile(tls_ca);
      credentials = grpc::SslCredentials(ssl);
      if (!tls_server_name.empty()) arguments.SetSslTargetNameOverride(tls_server_name);
    }
    v1::WorkerIdentity identity;
    identity.set_host(HostName());
    identity.set_worker_id(id.empty() ? identity.host() + ":" + std::to_string(getpid()) : id);
    identity.set_slurm_job_id(Env("SLURM_JOB_ID"));
    if (cpus == 0 && !Env("SLURM_CPUS_PER_TASK").empty())
      cpus = std::stoi(Env("SLURM_CPUS_PER_TASK"));
    identity.set_cpus(cpus);
    identity.set_ranks(ranks ? ranks->size() : 1);
    worker::LeaseClient client(grpc::CreateCustomChannel(address, credentials, arguments), token,
                               identity);
    spdlog::info(
        "gyrocomp-worker {} asking {} for jobs{}{}", identity.worker_id(), address,
        identity.slurm_job_id().empty() ? "" : " (Slurm job " + identity.slurm_job_id() + ")",
        ranks ? " of " + std::to_string(ranks->size()) + " MPI ranks" : "");

    auto idle_since = std::chrono::steady_clock::now();
    bool granted_done = false;
    while (!g_stopping && !granted_done) {
      std::optional<v1::LeaseJobResponse> lease = client.Lease(granted_lease);
      if (!lease) {
        const double idle_s =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - idle_since).count();
        if (!granted_lease.empty() && idle_s >= 30) {
          spdlog::critical("gyrocomp-worker: the daemon did not answer for its lease in {:.0f} s",
                           idle_s);
          return 1;
        }
        if (granted_lease.empty() && idle_exit_s > 0 && idle_s >= idle_exit_s) {
          spdlog::info("no job for {:.0f} s: exiting", idle_s);
          return 0;
        }
        order(kIdle);
        std::this_thread::sleep_for(std::chrono::duration<double>(poll_interval_s));
        continue;
      }
      granted_done = !granted_lease.empty();
      if (daemon::JobRanks(lease->spec()) != (ranks ? ranks->size() : 1)) {
        // The daemon gives a worker only jobs of its ranks; one from an older daemon may not.
        spdlog::warn("job {}: asks for {} ranks, this worker runs {}: handing it back",
                     lease->job_id(), daemon::JobRanks(lease->spec()), ranks ? ranks->size() : 1);
        client.Finish(v1::FinishJobRequest::RELEASED, {}, "");
        order(kIdle);
        std::this_thread::sleep_for(std::chrono::duration<double>(poll_interval_s));
        continue;
      }
      spdlog::info("job {}: leased ({}), from sample {}", lease->job_id(), lease->lease_id(),
                   lease->first_sample_index());
      daemon::ExecutionOptions options;
      if (lease->checkpoint_interval_s() > 0) {
        options.checkpoint_interval_s = lease->checkpoint_interval_s();
      }
      options.communicator = ranks;
      daemon::ExecutionOutcome outcome;
      if (ranks) {
        std::string job;
        lease->SerializeToString(&job);
        order(kRunJob, job);
        try {
          outcome = daemon::ExecuteJob(lease->spec(),
                                       lease->checkpoint().empty() ? nullptr : &lease->checkpoint(),
                                       lease->first_sample_index(), client, options, g_stopping);
        } catch (const std::exception& e) {
          // The other ranks wait in the run's next exchange: end them all.
          ranks->Abort("rank 0: job " + lease->job_id() + ": " + e.what());
        }
      } else {
        outcome = daemon::ExecuteJob(lease->spec(),
                                     lease->checkpoint().empty() ? nullptr : &lease->checkpoint(),
                                     lease->first_sample_index(), client, options, g_stopping);
      }
      if (client.lease_lost()) {
        spdlog::warn("job {}: dropped (the lease was lost)", lease->job_id());
        client.Finish(v1::FinishJobRequest::RELEASED, {}, "");
      } else if (outcome.stopped) {
        client.Finish(v1::FinishJobRequest::RELEASED, {}, "");
        spdlog::info("job {}: handed back to the queue (stopping)", lease->job_id());
      } else if (!outcome.failure.empty()) {
        client.Finish(v1::FinishJobRequest::FAILED, outcome.result, outcome.failure);
        spdlog::warn("job {}: failed: {}", lease->job_id(), outcome.failure);
      } else if (outcome.cancelled) {
        client.Finish(v1::FinishJobRequest::CANCELLED, outcome.result, "");
        spdlog::info("job {}: cancelled", lease->job_id());
      } else {
        client.Finish(v1::FinishJobRequest::SUCCEEDED, outcome.result, "");
        spdlog::info("job {}: succeeded", lease->job_id());
      }
      idle_since = std::chrono::steady_clock::now();
    }
    if (g_stopping) spdlog::info("stopping (signal)");
  } catch (const std::exception& e) {
    spdlog::critical("gyrocomp-worker: {}", e.what());
    return 1;
  }
  return 0;
}
