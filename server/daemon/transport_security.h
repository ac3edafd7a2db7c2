// How gyrocompd's port is secured: plaintext (the loopback default), TLS
// with a server certificate, and optionally a bearer token on top of TLS.
#pragma once

#include <grpcpp/security/server_credentials.h>

#include <memory>
#include <string>

namespace gyrocomp::server::daemon {

struct TransportSecurity {
  std::string tls_cert_path;  // PEM certificate chain; with tls_key_path, serve TLS
  std::string tls_key_path;   // PEM private key
  // Non-empty: every call must carry "authorization: Bearer <token>".
  // Needs TLS: a token sent in plaintext could be read off the wire.
  std::string token;
};

// The credentials for AddListeningPort. Throws std::runtime_error for an
// unreadable file, a certificate without a key (or the reverse), or a token
// without TLS.
std::shared_ptr<grpc::ServerCredentials> MakeServerCredentials(const TransportSecurity& security);

}  // namespace gyrocomp::server::daemon
