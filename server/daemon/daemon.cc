#include "daemon/daemon.h"

#include <grpcpp/ext/proto_server_reflection_plugin.h>
#include <grpcpp/health_check_service_interface.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <stdexcept>
#include <utility>

namespace gyrocomp::server::daemon {

Daemon::Daemon(DaemonOptions options) : options_(std::move(options)) {}

Daemon::~Daemon() { Shutdown(); }

void Daemon::Start() {
  // First, so bad security settings fail before anything is opened.
  const std::shared_ptr<grpc::ServerCredentials> credentials =
      MakeServerCredentials(options_.security);
  store_ = std::make_unique<store::JobStore>(options_.database_path);
  for (const std::string& id : store_->RecoverAfterCrash()) {
    spdlog::warn("job {}: was RUNNING when the daemon stopped; queued to resume", id);
  }
  hub_ = std::make_unique<EventHub>();
  runner_ = std::make_unique<JobRunner>(*store_, *hub_, options_.runner);
  ServerFacts facts{GYROCOMP_VERSION, options_.runner.workers, options_.max_request_bytes,
                    std::chrono::system_clock::now()};
  service_ = std::make_unique<CompactionServiceImpl>(*store_, *hub_, *runner_, options_.limits,
                                                     std::move(facts));

  grpc::EnableDefaultHealthCheckService(true);
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  grpc::ServerBuilder builder;
  builder.AddListeningPort(options_.listen, credentials, &port_);
  builder.SetMaxReceiveMessageSize(options_.max_request_bytes);
  builder.RegisterService(service_.get());
  server_ = builder.BuildAndStart();
  if (!server_ || port_ == 0) {
    throw std::runtime_error("cannot listen on " + options_.listen);
  }
  runner_->Start();
  // Says whether a token is required, never the token.
  spdlog::info("gyrocompd listening on {} (port {}) over {}{}, {} workers, store {}",
               options_.listen, port_,
               options_.security.tls_cert_path.empty() ? "plaintext" : "TLS",
               options_.security.token.empty() ? "" : ", bearer token required",
               options_.runner.workers, options_.database_path);
}

void Daemon::Shutdown(double grace_s) {
  if (shut_down_ || !server_) return;
  shut_down_ = true;
  spdlog::info("gyrocompd shutting down");
  server_->Shutdown(std::chrono::system_clock::now() +
                    std::chrono::milliseconds(static_cast<int>(grace_s * 1000)));
  runner_->Stop();
  server_->Wait();
  spdlog::info("gyrocompd stopped");
}

}  // namespace gyrocomp::server::daemon
