#include "daemon/daemon.h"

#include <grpcpp/ext/proto_server_reflection_plugin.h>
#include <grpcpp/health_check_service_interface.h>
#include <spdlog/spdlog.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <functional>
#include <stdexcept>
#include <utility>
#include <vector>

#include "daemon/decode_error_interceptor.h"
#include "daemon/progress_tracker.h"

namespace gyrocomp::server::daemon {

namespace {

// host:port names this host only (127.0.0.0/8, ::1, localhost, or a unix socket).
bool IsLoopback(const std::string& listen) {
  if (listen.rfind("unix:", 0) == 0) return true;
  const std::size_t colon = listen.rfind(':');
  std::string host = colon == std::string::npos ? listen : listen.substr(0, colon);
  if (host.size() >= 2 && host.front() == '[' && host.back() == ']') {
    host = host.substr(1, host.size() - 2);
  }
  return host == "localhost" || host == "::1" || host.rfind("127.", 0) == 0;
}

}  // namespace

Daemon::Daemon(DaemonOptions options) : options_(std::move(options)) {}

Daemon::~Daemon() { Shutdown(); }

void Daemon::Start() {
  // First, so bad security settings fail before anything is opened.
  const std::shared_ptr<grpc::ServerCredentials> credentials =
      MakeServerCredentials(options_.security);
  lock_ = std::make_unique<StoreLock>(options_.database_path);
  PrepareStoreFiles(options_.database_path, lock_->used_before());
  store_ = std::make_unique<store::JobStore>(options_.database_path, options_.store);
  for (const std::string& id : store_->RecoverAfterCrash()) {
    spdlog::warn("job {}: was RUNNING when the daemon stopped; queued to resume", id);
  }
  // A file from before schema version 5: its samples' progress, once.
  if (const int filled = FillUnknownProgress(*store_); filled > 0) {
    spdlog::info("filled in the progress of {} jobs stored before schema version 5", filled);
  }
  hub_ = std::make_unique<EventHub>();
  runner_ = std::make_unique<JobRunner>(*store_, *hub_, options_.runner);
  ServerFacts facts{GYROCOMP_VERSION, options_.runner.workers, options_.max_request_bytes,
                    std::chrono::system_clock::now()};
  // One checkpoint interval for every kind of worker.
  options_.remote.checkpoint_interval_s = options_.runner.checkpoint_interval_s;
  remote_ = std::make_unique<RemoteJobs>(*store_, *hub_, options_.remote);
  service_ = std::make_unique<CompactionServiceImpl>(*store_, *hub_, *runner_, options_.limits,
                                                     std::move(facts), remote_.get());

  grpc::EnableDefaultHealthCheckService(true);
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  grpc::ServerBuilder builder;
  // gRPC sets SO_REUSEPORT by default, which lets a second daemon bind the
  // same port and take half the connections; a port is this daemon's alone.
  builder.AddChannelArgument(GRPC_ARG_ALLOW_REUSEPORT, 0);
  builder.AddListeningPort(options_.listen, credentials, &port_);
  builder.SetMaxReceiveMessageSize(options_.max_request_bytes);
  builder.RegisterService(service_.get());
  std::vector<std::unique_ptr<grpc::experimental::ServerInterceptorFactoryInterface>> interceptors;
  interceptors.push_back(std::make_unique<DecodeErrorInterceptorFactory>());
  builder.experimental().SetInterceptorCreators(std::move(interceptors));
  server_ = builder.BuildAndStart();
  if (!server_ || port_ == 0) {
    throw std::runtime_error("cannot listen on " + options_.listen +
                             ": the address is in use (another gyrocompd?) or not available");
  }
  if (options_.security.tls_cert_path.empty() && !IsLoopback(options_.listen)) {
    spdlog::warn(
        "listening on {} over plaintext: anyone who can reach it can submit and cancel "
        "jobs, and calls travel unencrypted; set tls-cert and tls-key (docs/daemon.md, "
        "Security)",
        options_.listen);
  }
  if (!options_.worker_listen.empty()) StartWorkerPort();
  if (options_.runner.workers > 0 && options_.limits.spec.max_ranks_per_job > 1) StartLocalMpi();
  runner_->Start();
  remote_->Start();
  if (options_.slurm.enabled) {
    if (options_.worker_listen.empty()) {
      throw std::runtime_error("--slurm needs --worker-listen: the port its workers call back");
    }
    if (options_.slurm.daemon_address.empty()) {
      // As the compute nodes reach this host: its name for a wildcard address.
      std::string host = options_.worker_listen.substr(0, options_.worker_listen.rfind(':'));
      if (host.empty() || host == "0.0.0.0" || host == "[::]") {
        char name[256] = {};
        gethostname(name, sizeof name - 1);
        host = name;
      }
      options_.slurm.daemon_address = host + ":" + std::to_string(worker_port_);
    }
    slurm_ = std::make_unique<SlurmLauncher>(*store_, *remote_, options_.slurm);
    slurm_->Start();
    spdlog::info("slurm: up to {} worker jobs of {} CPUs named {}, calling back {}",
                 options_.slurm.max_workers, options_.slurm.cpus_per_worker,
                 options_.slurm.job_name, options_.slurm.daemon_address);
  }
  // Says whether a token is required, never the token.
  spdlog::info("gyrocompd listening on {} (port {}) over {}{}, {} workers, store {}",
               options_.listen, port_,
               options_.security.tls_cert_path.empty() ? "plaintext" : "TLS",
               options_.security.token.empty() ? "" : ", bearer token required",
               options_.runner.workers, options_.database_path);
}

void Daemon::StartWorkerPort() {
  if (options_.worker_token.empty() && !IsLoopback(options_.worker_listen)) {
    throw std::runtime_error("the worker port " + options_.worker_listen +
                             " is not on loopback: it needs a worker token "
                             "(--worker-token-file) and TLS (--tls-cert, --tls-key), since a "
                             "worker can write results");
  }
  TransportSecurity security = options_.security;
  if (!options_.worker_tls_cert_path.empty() || !options_.worker_tls_key_path.empty()) {
    security.tls_cert_path = options_.worker_tls_cert_path;
    security.tls_key_path = options_.worker_tls_key_path;
  }
  security.token = options_.worker_token;
  const std::shared_ptr<grpc::ServerCredentials> credentials = MakeServerCredentials(security);
  worker_service_ = std::make_unique<WorkerServiceImpl>(*remote_);
  grpc::ServerBuilder builder;
  builder.AddChannelArgument(GRPC_ARG_ALLOW_REUSEPORT, 0);
  builder.AddListeningPort(options_.worker_listen, credentials, &worker_port_);
  // A checkpoint of a large job is a few MB.
  builder.SetMaxReceiveMessageSize(256 << 20);
  builder.RegisterService(worker_service_.get());
  worker_server_ = builder.BuildAndStart();
  if (!worker_server_ || worker_port_ == 0) {
    throw std::runtime_error("cannot listen on " + options_.worker_listen +
                             " (the worker port): the address is in use or not available");
  }
  spdlog::info(
      "worker port on {} (worker port {}) over {}{}, leases of {} s", options_.worker_listen,
      worker_port_, security.tls_cert_path.empty() ? "plaintext" : "TLS",
      security.token.empty() ? "" : ", worker token required", options_.remote.lease_ttl_s);
}

void Daemon::StartLocalMpi() {
  // A unix socket in the store's folder (0700): only this user can reach
  // it, so it needs no token. sun_path holds 107 bytes: a deep folder's
  // socket goes to /tmp instead, 0600 like the other.
  const std::filesystem::path store = std::filesystem::absolute(options_.database_path);
  std::filesystem::path socket = store.parent_path() / "mpi-worker.sock";
  if (socket.string().size() > 100) {
    socket = std::filesystem::temp_directory_path() /
             fmt::format("gyrocompd-{}-{:08x}.sock", geteuid(),
                         std::hash<std::string>{}(store.string()) & 0xffffffffu);
  }
  std::error_code ignored;
  std::filesystem::remove(socket, ignored);  // a crash's; the store lock says it is ours
  mpi_service_ = std::make_unique<WorkerServiceImpl>(*remote_);
  grpc::ServerBuilder builder;
  int port = 0;
  builder.AddListeningPort("unix:" + socket.string(), grpc::InsecureServerCredentials(), &port);
  builder.SetMaxReceiveMessageSize(256 << 20);
  builder.RegisterService(mpi_service_.get());
  mpi_server_ = builder.BuildAndStart();
  if (!mpi_server_) {
    throw std::runtime_error("cannot listen on unix:" + socket.string() +
                             " (the local pool's socket for MPI jobs)");
  }
  chmod(socket.c_str(), 0600);
  LocalMpiOptions mpi = options_.mpi;
  mpi.socket = "unix:" + socket.string();
  if (mpi.log_dir.empty()) mpi.log_dir = (store.parent_path() / "mpi").string();
  mpi_ = std::make_unique<LocalMpiLauncher>(*store_, *remote_, std::move(mpi));
  runner_->SetMpiLauncher(mpi_.get());
  spdlog::info("jobs with ranks > 1 (at most {}) run as {} -np RANKS gyrocomp-worker over unix:{}",
               options_.limits.spec.max_ranks_per_job, options_.mpi.mpirun, socket.string());
}

void Daemon::Shutdown(double grace_s) {
  if (shut_down_ || !server_) return;
  shut_down_ = true;
  spdlog::info("gyrocompd shutting down");
  const auto deadline = std::chrono::system_clock::now() +
                        std::chrono::milliseconds(static_cast<int>(grace_s * 1000));
  if (slurm_) slurm_->Stop();
  if (worker_server_) worker_server_->Shutdown(deadline);
  server_->Shutdown(deadline);
  runner_->Stop();  // mpirun jobs included: they hand their jobs back first
  if (mpi_server_) {
    mpi_server_->Shutdown(std::chrono::system_clock::now());
    mpi_server_->Wait();
  }
  remote_->Stop();  // jobs leased to remote workers go back to the queue
  if (worker_server_) worker_server_->Wait();
  server_->Wait();
  spdlog::info("gyrocompd stopped");
}

}  // namespace gyrocomp::server::daemon
