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

#include <chrono>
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

// A refused call is logged (the method and why, never the token) and
// answered after `failure_delay`, to slow a guesser down.
class BearerTokenProcessor final : public grpc::AuthMetadataProcessor {
 public:
  explicit BearerTokenProcessor(std::string token,
                                std::chrono::milliseconds failure_delay = kDefaultFailureDelay)
      : token_(std::move(token)), failure_delay_(failure_delay) {}

  static constexpr std::chrono::milliseconds kDefaultFailureDelay{250};

  // Blocking, since a refusal sleeps: gRPC then runs it on its own pool.
  bool IsBlocking() const override { return true; }

  // Wants `authorization: Bearer <token>` (the scheme in any case); consumes
  // it, so handlers (and anything they log) never see the token.
  grpc::Status Process(const InputMetadata& auth_metadata, grpc::AuthContext* context,
                       OutputMetadata* consumed_auth_metadata,
                       OutputMetadata* response_metadata) override;

 private:
  grpc::Status Refuse(const InputMetadata& auth_metadata, const char* why,
                      const char* message) const;

  const std::string token_;
  const std::chrono::milliseconds failure_delay_;
};

}  // namespace gyrocomp::server::daemon
