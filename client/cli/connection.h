// Where the daemon is and how to reach it: the address, TLS, the bearer
// token and the deadline of unary calls; the global flags that set them.
#pragma once

#include <grpcpp/grpcpp.h>

#include <CLI/CLI.hpp>
#include <memory>
#include <string>

#include "gyrocomp/v1/service.grpc.pb.h"

namespace gyrocomp::cli {

inline constexpr const char* kDefaultAddress = "127.0.0.1:50051";

struct ConnectionOptions {
  std::string address;          // host:port; default $GYROCOMP_ADDRESS, else kDefaultAddress
  std::string token;            // bearer token; default $GYROCOMP_TOKEN
  bool tls = false;             // implied by tls_ca
  std::string tls_ca;           // PEM root certificate(s); empty with tls: the system's roots
  std::string tls_server_name;  // the name to check the certificate against, if not the host
  double timeout_s = 30;        // deadline of each unary call
};

// Registers --address, --token, --tls, --tls-ca, --tls-server-name and
// --timeout on the top-level app, defaults from the environment.
void AddConnectionFlags(CLI::App* app, ConnectionOptions* options);

class Connection {
 public:
  // Throws CliError(kUsage) for an unreadable --tls-ca file.
  explicit Connection(const ConnectionOptions& options);

  // The stub is thread-safe; calls do not change the connection.
  v1::CompactionService::Stub& stub() const { return *stub_; }
  grpc::Channel& channel() { return *channel_; }
  const std::string& address() const { return options_.address; }

  // Adds the token and, for a unary call, the deadline.
  void Prepare(grpc::ClientContext* context, bool unary = true) const;

 private:
  ConnectionOptions options_;
  std::shared_ptr<grpc::Channel> channel_;
  std::unique_ptr<v1::CompactionService::Stub> stub_;
};

}  // namespace gyrocomp::cli
