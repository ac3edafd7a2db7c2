// gyrocompd: the gyratory-compaction job daemon.
// Runs until SIGTERM or SIGINT, then shuts down gracefully: no new calls,
// running jobs checkpoint and are requeued to resume at the next start.
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <csignal>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <functional>
#include <string>
#include <thread>

#include "daemon/daemon.h"
#include "daemon/json_config.h"
#include "daemon/token_auth.h"

namespace {

constexpr const char* kExamples =
    "Examples:\n"
    "  gyrocompd --data-dir /var/lib/gyrocomp\n"
    "      serve on 127.0.0.1:50051, one job per core, jobs in /var/lib/gyrocomp/jobs.sqlite\n"
    "  gyrocompd --data-dir ./data --listen 127.0.0.1:7000 --workers 2 --checkpoint-interval-s 60\n"
    "  gyrocompd --config /etc/gyrocomp/gyrocompd.json --workers 8\n"
    "      the file holds {\"listen\": \"0.0.0.0:50051\", \"data-dir\": \"/var/lib/gyrocomp\",\n"
    "      \"tls-cert\": \"cert.pem\", \"tls-key\": \"key.pem\", ...}: keys are the long flag "
    "names;\n"
    "      a flag on the command line wins over the file; an unknown key is an error\n"
    "  gyrocompd --listen 0.0.0.0:50051 --tls-cert cert.pem --tls-key key.pem \\\n"
    "            --token-file /etc/gyrocomp/token\n"
    "      remote use: TLS, and every call needs metadata \"authorization: Bearer <token>\"\n"
    "      (or set the token in the environment: GYROCOMPD_TOKEN=... gyrocompd ...)\n"
    "  gyrocompd --config deploy/slurm/gyrocompd.slurm.example.json\n"
    "      jobs run on Slurm: gyrocomp-worker jobs submitted with sbatch lease them over the\n"
    "      worker port (--worker-listen, --worker-token-file; docs/cluster.md)\n"
    "  grpc_health_probe -addr 127.0.0.1:50051     (the standard health service)\n"
    "  grpcurl -plaintext 127.0.0.1:50051 list       (server reflection)\n"
    "Exit codes: 0 after a graceful shutdown (SIGTERM, SIGINT); 1 if the store cannot be\n"
    "opened or is in use by another gyrocompd, the address bound (another daemon on the\n"
    "port) or the TLS/token settings used (a token needs TLS);\n"
    "64 for a bad command line or config file, or an unreadable token file.";

}  // namespace

int main(int argc, char** argv) {
  namespace daemon = gyrocomp::server::daemon;
  using daemon::SlurmOptions;
  CLI::App app{"gyrocompd: the gyrocomp job service (gRPC)."};
  daemon::DaemonOptions options;
  std::string data_dir = ".";
  const unsigned cores = std::thread::hardware_concurrency();
  options.runner.workers = cores > 0 ? static_cast<int>(cores) : 1;

  app.add_option("--listen", options.listen, "host:port to serve on (port 0: any free port)")
      ->capture_default_str();
  app.add_option("--data-dir", data_dir,
                 "Folder of the job store (jobs.sqlite); created if missing")
      ->capture_default_str();
  CLI::Option* workers_option =
      app.add_option("--workers", options.runner.workers,
                     "Jobs run at once by the local pool (default: the cores; with --slurm, 0: "
                     "every job runs on a Slurm worker)")
          ->check(CLI::NonNegativeNumber)
          ->capture_default_str();
  app.add_option("--checkpoint-interval-s", options.runner.checkpoint_interval_s,
                 "Wall seconds between checkpoints of a running job")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--max-particles", options.limits.spec.max_particles,
                 "Largest job accepted, in particles")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--max-duration-s", options.limits.spec.max_duration_s,
                 "Longest job accepted, in simulated seconds of every stage (settle_max_time + "
                 "tilt_time + stage IV); also the duration given to a job stopped by "
                 "target_solid_fraction alone")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--max-particle-steps", options.limits.spec.max_particle_steps,
                 "Most work accepted per job: estimated particles x time steps")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--max-result-rows", options.limits.spec.max_result_rows,
                 "Largest result accepted per job: estimated samples and gyration rows, or "
                 "particle states of a free scene")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--max-ranks-per-job", options.limits.spec.max_ranks_per_job,
                 "Most MPI ranks a job may ask for (the spec's ranks; default: the cores)")
      ->check(CLI::Range(1, 4096))
      ->capture_default_str();
  app.add_option("--mpirun", options.mpi.mpirun,
                 "The local pool runs a job with ranks > 1 as MPIRUN -np RANKS "
                 "[--mpirun-args] gyrocomp-worker ...")
      ->capture_default_str();
  app.add_option("--mpirun-args", options.mpi.mpirun_args,
                 "More flags for mpirun, space-separated (default: what runs as root here; "
                 "docs/cluster.md)")
      ->capture_default_str();
  app.add_option("--max-queue", options.limits.max_queue, "Most jobs waiting in the queue")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--max-request-bytes", options.max_request_bytes,
                 "Largest request message accepted, in bytes (larger: RESOURCE_EXHAUSTED)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--tls-cert", options.security.tls_cert_path,
                 "PEM server certificate (chain); with --tls-key, serve TLS instead of plaintext")
      ->check(CLI::ExistingFile);
  app.add_option("--tls-key", options.security.tls_key_path, "PEM private key of --tls-cert")
      ->check(CLI::ExistingFile);
  std::string token_file;
  app.add_option("--token-file", token_file,
                 "File holding a bearer token that every call must send as \"authorization: "
                 "Bearer <token>\" (needs TLS). Without it, the token is taken from the "
                 "environment variable GYROCOMPD_TOKEN, if set. The token is never logged")
      ->check(CLI::ExistingFile);
  // Remote workers (docs/cluster.md).
  app.add_option("--worker-listen", options.worker_listen,
                 "host:port of the worker port, where gyrocomp-worker processes lease jobs "
                 "(port 0: any free port); unset: no remote workers");
  std::string worker_token_file;
  app.add_option("--worker-token-file", worker_token_file,
                 "File holding the token workers must send (needs TLS); also "
                 "GYROCOMPD_WORKER_TOKEN. Required for a worker port beyond loopback")
      ->check(CLI::ExistingFile);
  app.add_option("--worker-tls-cert", options.worker_tls_cert_path,
                 "PEM certificate of the worker port (default: --tls-cert)")
      ->check(CLI::ExistingFile);
  app.add_option("--worker-tls-key", options.worker_tls_key_path,
                 "PEM private key of --worker-tls-cert (default: --tls-key)")
      ->check(CLI::ExistingFile);
  app.add_option("--lease-ttl-s", options.remote.lease_ttl_s,
                 "A worker's lease ends this long after its last call; its job is then queued "
                 "again from its last checkpoint")
      ->check(CLI::Range(0.5, 3600.0))
      ->capture_default_str();
  SlurmOptions& slurm = options.slurm;
  app.add_flag("--slurm", slurm.enabled,
               "Run jobs on Slurm: submit gyrocomp-worker jobs with sbatch while jobs are "
               "queued, scancel them when the queue drains (needs --worker-listen)");
  app.add_option("--slurm-partition", slurm.partition,
                 "sbatch --partition (default: the cluster's)");
  app.add_option("--slurm-account", slurm.account, "sbatch --account");
  app.add_option("--slurm-time", slurm.time_limit,
                 "sbatch --time of each worker job, e.g. 04:00:00 (at its end the worker hands "
                 "its job back, checkpointed)");
  app.add_option("--slurm-cpus-per-worker", slurm.cpus_per_worker,
                 "sbatch --cpus-per-task of each worker job")
      ->check(CLI::Range(1, 1024))
      ->capture_default_str();
  app.add_option("--slurm-max-workers", slurm.max_workers, "Most worker jobs at once")
      ->check(CLI::Range(1, 10000))
      ->capture_default_str();
  app.add_option("--slurm-job-name", slurm.job_name,
                 "Name of this daemon's worker jobs, by which it finds them after a restart "
                 "(default: gyrocomp-worker-<hash of the store's path>)");
  app.add_option("--slurm-worker", slurm.worker_path,
                 "Path of gyrocomp-worker on the compute nodes (default: beside gyrocompd)");
  app.add_option("--slurm-script", slurm.script,
                 "Batch script to submit (deploy/slurm/gyrocomp-worker.sbatch); default: "
                 "sbatch --wrap");
  app.add_option("--slurm-daemon-address", slurm.daemon_address,
                 "host:port by which the compute nodes reach the worker port (default: this "
                 "host's name and the worker port)");
  app.add_option("--slurm-worker-args", slurm.worker_args,
                 "More flags for every worker, e.g. \"--tls-ca /etc/gyrocomp/ca.pem "
                 "--token-file /etc/gyrocomp/worker-token\"");
  app.add_option("--slurm-srun-args", slurm.srun_args,
                 "srun's flags for a worker job of a job with ranks > 1: the job runs as "
                 "srun SRUN_ARGS gyrocomp-worker ... in an allocation of RANKS tasks")
      ->capture_default_str();
  app.add_option("--slurm-poll-s", slurm.poll_interval_s, "Wall seconds between squeue calls")
      ->check(CLI::Range(0.1, 600.0))
      ->capture_default_str();
  app.add_option("--slurm-idle-s", slurm.idle_grace_s,
                 "An idle worker job is cancelled this long after the queue drained")
      ->check(CLI::Range(0.0, 86400.0))
      ->capture_default_str();
  // Last, so the formatter knows every other flag (the file's keys).
  app.config_formatter(std::make_shared<daemon::JsonConfig>(app));
  app.set_config("--config", "", "JSON file of settings: {\"long-flag-name\": value, ...}");
  app.footer(kExamples);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 64;
  }

  if (slurm.enabled && workers_option->count() == 0) options.runner.workers = 0;
  try {
    if (!worker_token_file.empty()) {
      options.worker_token = daemon::ReadTokenFile(worker_token_file);
    } else if (const char* token = std::getenv("GYROCOMPD_WORKER_TOKEN"); token && *token) {
      options.worker_token = token;
    }
    if (!token_file.empty()) {
      options.security.token = daemon::ReadTokenFile(token_file);
    } else if (const char* token = std::getenv("GYROCOMPD_TOKEN"); token && *token) {
      options.security.token = token;
    }
  } catch (const std::exception& e) {
    spdlog::critical("gyrocompd: {}", e.what());
    return 64;
  }

  // Block the signals in every thread (gRPC's and the workers' inherit the
  // mask), and take them synchronously here with sigwait.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  try {
    std::filesystem::create_directories(data_dir);
    options.database_path = (std::filesystem::path(data_dir) / "jobs.sqlite").string();
    if (slurm.enabled) {
      const std::filesystem::path store = std::filesystem::absolute(options.database_path);
      if (slurm.job_name.empty()) {
        slurm.job_name = fmt::format("gyrocomp-worker-{:08x}",
                                     std::hash<std::string>{}(store.string()) & 0xffffffffu);
      }
      if (slurm.worker_path.empty()) slurm.worker_path = daemon::DefaultWorkerPath();
      if (slurm.worker_path.find('/') != std::string::npos) {
        slurm.worker_path = std::filesystem::absolute(slurm.worker_path).string();
      }
      if (slurm.output_dir.empty()) slurm.output_dir = (store.parent_path() / "slurm").string();
      std::filesystem::create_directories(slurm.output_dir);
      if (!slurm.script.empty()) slurm.script = std::filesystem::absolute(slurm.script).string();
    }
    daemon::Daemon server(options);
    server.Start();
    int signal = 0;
    sigwait(&signals, &signal);
    spdlog::info("received signal {}", signal);
    server.Shutdown();
  } catch (const std::exception& e) {
    spdlog::critical("gyrocompd: {}", e.what());
    return 1;
  }
  return 0;
}
