#include "daemon/transport_security.h"

#include <grpcpp/security/server_credentials.h>

#include <fstream>
#include <sstream>
#include <stdexcept>

#include "daemon/token_auth.h"

namespace gyrocomp::server::daemon {

namespace {

std::string ReadPem(const std::string& path, const char* what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read the TLS " + std::string(what) + " " + path);
  std::stringstream contents;
  contents << in.rdbuf();
  return contents.str();
}

}  // namespace

std::shared_ptr<grpc::ServerCredentials> MakeServerCredentials(const TransportSecurity& security) {
  const bool tls = !security.tls_cert_path.empty() || !security.tls_key_path.empty();
  if (tls && (security.tls_cert_path.empty() || security.tls_key_path.empty())) {
    throw std::runtime_error("TLS needs both --tls-cert and --tls-key");
  }
  if (!tls) {
    if (!security.token.empty()) {
      throw std::runtime_error(
          "a bearer token needs TLS (--tls-cert and --tls-key): sent in plaintext it could be "
          "read off the wire, and gRPC clients do not send tokens over plaintext");
    }
    return grpc::InsecureServerCredentials();
  }
  grpc::SslServerCredentialsOptions options;
  options.pem_key_cert_pairs.push_back(
      {ReadPem(security.tls_key_path, "key"), ReadPem(security.tls_cert_path, "certificate")});
  std::shared_ptr<grpc::ServerCredentials> credentials = grpc::SslServerCredentials(options);
  if (!security.token.empty()) {
    credentials->SetAuthMetadataProcessor(std::make_shared<BearerTokenProcessor>(security.token));
  }
  return credentials;
}

}  // namespace gyrocomp::server::daemon
