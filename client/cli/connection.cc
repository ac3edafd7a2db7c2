#include "connection.h"

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "errors.h"

namespace gyrocomp::cli {
namespace {

std::string Environment(const char* name, const std::string& fallback) {
  const char* value = std::getenv(name);
  return value && *value ? std::string(value) : fallback;
}

std::string ReadPem(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  if (!in || text.str().empty()) throw UsageError("--tls-ca '" + path + "': cannot read it");
  return text.str();
}

}  // namespace

void AddConnectionFlags(CLI::App* app, ConnectionOptions* options) {
  options->address = Environment("GYROCOMP_ADDRESS", kDefaultAddress);
  options->token = Environment("GYROCOMP_TOKEN", "");
  app->add_option("--address,-a", options->address,
                  "The daemon, HOST:PORT (env GYROCOMP_ADDRESS; default 127.0.0.1:50051)")
      ->capture_default_str();
  app->add_option("--token", options->token,
                  "Bearer token, sent as \"authorization: Bearer TOKEN\" (env GYROCOMP_TOKEN)");
  app->add_flag("--tls", options->tls, "Connect with TLS (the system's root certificates)");
  app->add_option("--tls-ca", options->tls_ca, "PEM root certificate to trust (implies --tls)");
  app->add_option("--tls-server-name", options->tls_server_name,
                  "Check the server certificate against this name instead of the host's");
  app->add_option("--timeout", options->timeout_s, "Seconds each unary call may take")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
}

Connection::Connection(const ConnectionOptions& options) : options_(options) {
  grpc::ChannelArguments arguments;
  // Results with long curves and many histograms exceed gRPC's 4 MiB default.
  arguments.SetMaxReceiveMessageSize(256 << 20);
  // After a daemon restart, reconnect within a second or two rather than
  // gRPC's default back-off of up to two minutes (watch resumes streams).
  arguments.SetInt(GRPC_ARG_INITIAL_RECONNECT_BACKOFF_MS, 200);
  arguments.SetInt(GRPC_ARG_MIN_RECONNECT_BACKOFF_MS, 200);
  arguments.SetInt(GRPC_ARG_MAX_RECONNECT_BACKOFF_MS, 2000);
  std::shared_ptr<grpc::ChannelCredentials> credentials;
  if (options_.tls || !options_.tls_ca.empty()) {
    grpc::SslCredentialsOptions ssl;
    if (!options_.tls_ca.empty()) ssl.pem_root_certs = ReadPem(options_.tls_ca);
    credentials = grpc::SslCredentials(ssl);
    if (!options_.tls_server_name.empty()) {
      arguments.SetSslTargetNameOverride(options_.tls_server_name);
    }
  } else {
    credentials = grpc::InsecureChannelCredentials();
  }
  channel_ = grpc::CreateCustomChannel(options_.address, credentials, arguments);
  stub_ = v1::CompactionService::NewStub(channel_);
}

void Connection::Prepare(grpc::ClientContext* context, bool unary) const {
  if (!options_.token.empty()) context->AddMetadata("authorization", "Bearer " + options_.token);
  if (unary) {
    context->set_deadline(std::chrono::system_clock::now() +
                          std::chrono::duration_cast<std::chrono::system_clock::duration>(
                              std::chrono::duration<double>(options_.timeout_s)));
  }
}

}  // namespace gyrocomp::cli
