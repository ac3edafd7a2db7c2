// gyrocompd: the gyratory-compaction job daemon.
// Runs until SIGTERM or SIGINT, then shuts down gracefully: no new calls,
// running jobs checkpoint and are requeued to resume at the next start.
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <csignal>
#include <cstdlib>
#include <exception>
#include <filesystem>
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
    "  grpc_health_probe -addr 127.0.0.1:50051     (the standard health service)\n"
    "  grpcurl -plaintext 127.0.0.1:50051 list       (server reflection)\n"
    "Exit codes: 0 after a graceful shutdown (SIGTERM, SIGINT); 1 if the store cannot be\n"
    "opened or is in use by another gyrocompd, the address bound (another daemon on the\n"
    "port) or the TLS/token settings used (a token needs TLS);\n"
    "64 for a bad command line or config file, or an unreadable token file.";

}  // namespace

int main(int argc, char** argv) {
  namespace daemon = gyrocomp::server::daemon;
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
  app.add_option("--workers", options.runner.workers, "Jobs run at once (default: the cores)")
      ->check(CLI::PositiveNumber)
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

  try {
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
