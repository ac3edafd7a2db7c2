// Daemon: gyrocompd assembled — the store, the event hub, the worker pool
// and the gRPC server (the service, the standard health service and server
// reflection) — with start-up recovery and graceful shutdown. gyrocompd's
// main and the in-process tests both use it.
#pragma once

#include <grpcpp/grpcpp.h>

#include <memory>
#include <string>

#include "daemon/compaction_service.h"
#include "daemon/event_hub.h"
#include "daemon/job_runner.h"
#include "daemon/local_mpi.h"
#include "daemon/remote_jobs.h"
#include "daemon/slurm_launcher.h"
#include "daemon/store_files.h"
#include "daemon/transport_security.h"
#include "daemon/worker_service.h"
#include "store/job_store.h"

namespace gyrocomp::server::daemon {

struct DaemonOptions {
  // host:port; port 0 picks a free port (Daemon::port() tells which).
  // Loopback by default: plaintext and no token, so only this host can call.
  std::string listen = "127.0.0.1:50051";
  std::string database_path;     // the SQLite file; created if missing (0600, its folder 0700)
  store::JobStoreOptions store;  // tests inject the clock, ids and store faults here
  JobRunnerOptions runner;
  ServiceLimits limits;
  int max_request_bytes = 4 << 20;  // larger requests are RESOURCE_EXHAUSTED (gRPC's own check)
  TransportSecurity security;       // TLS and the bearer token; none by default
  // The worker port (worker.proto): empty, none. Its own token (the TLS
  // certificate is the client port's), so a client token cannot report
  // results; a non-loopback worker port needs TLS and a worker token.
  std::string worker_listen;
  std::string worker_token;
  // The worker port's certificate and key; empty: the client port's
  // (security.tls_*). So the client port may stay on loopback in plaintext
  // while the worker port, open to the compute nodes, has TLS.
  std::string worker_tls_cert_path;
  std::string worker_tls_key_path;
  RemoteJobsOptions remote;
  SlurmOptions slurm;  // --slurm: workers as Slurm jobs (needs worker_listen)
  // How the local pool runs a job with ranks > 1 (mpirun gyrocomp-worker);
  // the daemon fills in its worker socket and log folder.
  LocalMpiOptions mpi;
};

class Daemon {
 public:
  explicit Daemon(DaemonOptions options);
  ~Daemon();  // Shutdown()
  Daemon(const Daemon&) = delete;
  Daemon& operator=(const Daemon&) = delete;

  // Locks and opens the store, requeues the jobs a crash left RUNNING (they
  // resume from their checkpoints), starts the server and the workers.
  // Throws std::runtime_error if another daemon holds the store, the address
  // cannot be bound (it is never shared: no SO_REUSEPORT) or the security
  // settings are unusable (transport_security.h).
  void Start();
  int port() const { return port_; }
  int worker_port() const { return worker_port_; }

  // Stops accepting calls (in-flight ones get `grace_s` to finish, then are
  // cancelled), then stops the workers: running jobs checkpoint and are
  // requeued, to resume at the next start. Idempotent.
  void Shutdown(double grace_s = 1.0);

 private:
  void StartWorkerPort();
  // The local pool's own worker socket, for the jobs it runs with mpirun.
  void StartLocalMpi();

  DaemonOptions options_;
  std::unique_ptr<StoreLock> lock_;  // one daemon per store, for this one's life
  std::unique_ptr<store::JobStore> store_;
  std::unique_ptr<EventHub> hub_;
  std::unique_ptr<JobRunner> runner_;
  std::unique_ptr<CompactionServiceImpl> service_;
  std::unique_ptr<grpc::Server> server_;
  std::unique_ptr<RemoteJobs> remote_;
  std::unique_ptr<WorkerServiceImpl> worker_service_;
  std::unique_ptr<grpc::Server> worker_server_;
  std::unique_ptr<SlurmLauncher> slurm_;
  std::unique_ptr<WorkerServiceImpl> mpi_service_;
  std::unique_ptr<grpc::Server> mpi_server_;
  std::unique_ptr<LocalMpiLauncher> mpi_;
  int port_ = 0;
  int worker_port_ = 0;
  bool shut_down_ = false;
};

}  // namespace gyrocomp::server::daemon
