// gyrocomp-worker: runs gyrocompd's jobs on this machine's cores. It leases
// one queued job at a time from the daemon's worker port, runs it, reports
// its samples, checkpoints and result, and leases the next; it exits after
// --idle-exit-s with nothing to do. SIGTERM (scancel, a Slurm time limit,
// preemption) checkpoints the job in hand, hands it back to the queue and
// exits 0. docs/cluster.md.
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include "daemon/job_execution.h"
#include "daemon/token_auth.h"
#include "lease_client.h"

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

constexpr const char* kExamples =
    "Examples:\n"
    "  gyrocomp-worker --daemon 127.0.0.1:50052\n"
    "  gyrocomp-worker --daemon head:50052 --tls-ca /etc/gyrocomp/ca.pem \\\n"
    "                  --token-file /etc/gyrocomp/worker-token\n"
    "  (under Slurm, gyrocompd --slurm submits it; deploy/slurm/gyrocomp-worker.sbatch)\n"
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
  app.footer(kExamples);
  try {
    app.parse(argc, argv);
    if (address.empty()) throw CLI::RequiredError("--daemon (or GYROCOMP_DAEMON)");
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 64;
  }

  std::signal(SIGTERM, OnStopSignal);
  std::signal(SIGINT, OnStopSignal);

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
    worker::LeaseClient client(grpc::CreateCustomChannel(address, credentials, arguments), token,
                               identity);
    spdlog::info(
        "gyrocomp-worker {} asking {} for jobs{}", identity.worker_id(), address,
        identity.slurm_job_id().empty() ? "" : " (Slurm job " + identity.slurm_job_id() + ")");

    auto idle_since = std::chrono::steady_clock::now();
    while (!g_stopping) {
      std::optional<v1::LeaseJobResponse> lease = client.Lease();
      if (!lease) {
        const double idle_s =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - idle_since).count();
        if (idle_exit_s > 0 && idle_s >= idle_exit_s) {
          spdlog::info("no job for {:.0f} s: exiting", idle_s);
          return 0;
        }
        std::this_thread::sleep_for(std::chrono::duration<double>(poll_interval_s));
        continue;
      }
      spdlog::info("job {}: leased ({}), from sample {}", lease->job_id(), lease->lease_id(),
                   lease->first_sample_index());
      daemon::ExecutionOptions options;
      if (lease->checkpoint_interval_s() > 0) {
        options.checkpoint_interval_s = lease->checkpoint_interval_s();
      }
      const daemon::ExecutionOutcome outcome = daemon::ExecuteJob(
          lease->spec(), lease->checkpoint().empty() ? nullptr : &lease->checkpoint(),
          lease->first_sample_index(), client, options, g_stopping);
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
    spdlog::info("stopping (signal)");
  } catch (const std::exception& e) {
    spdlog::critical("gyrocomp-worker: {}", e.what());
    return 1;
  }
  return 0;
}
