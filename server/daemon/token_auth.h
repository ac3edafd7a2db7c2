// Bearer-token authentication for every RPC (the compaction service, the
// health service, reflection): a grpc::AuthMetadataProcessor, which gRPC
// runs before any handler, so a refused call has no effect and gets
// UNAUTHENTICATED with a message saying what was wrong.
//
// Processors only run on secure ports, so a token requires TLS
// (transport_security.h); gRPC's own clients likewise refuse to send call
// credentials over a plaintext channel.
#pragma once

#include <grpcpp/security/auth_metadata_processor.h>

#include <string>
#include <string_view>

namespace gyrocomp::server::daemon {

// Equal contents, in time that depends only on the lengths: a remote caller
// cannot find the token a byte at a time by timing refusals.
bool ConstantTimeEquals(std::string_view a, std::string_view b);

// The token from a file: its contents less surrounding whitespace (a
// trailing newline is the usual case). Throws std::runtime_error if the file
// cannot be read or holds no token. The error never includes the contents.
std::string ReadTokenFile(const std::string& path);

class BearerTokenProcessor final : public grpc::AuthMetadataProcessor {
 public:
  explicit BearerTokenProcessor(std::string token) : token_(std::move(token)) {}

  // Cheap and non-blocking: runs on gRPC's own thread.
  bool IsBlocking() const override { return false; }

  // Wants `authorization: Bearer <token>`; consumes it, so handlers (and
  // anything they log) never see the token.
  grpc::Status Process(const InputMetadata& auth_metadata, grpc::AuthContext* context,
                       OutputMetadata* consumed_auth_metadata,
                       OutputMetadata* response_metadata) override;

 private:
  const std::string token_;
};

}  // namespace gyrocomp::server::daemon
