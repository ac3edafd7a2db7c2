#include "daemon/token_auth.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cctype>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace gyrocomp::server::daemon {

namespace {

constexpr std::string_view kHeader = "authorization";
constexpr std::string_view kScheme = "Bearer ";
constexpr std::string_view kWhitespace = " \t\r\n";

// RFC 6750 (via RFC 7235): the scheme name is case-insensitive.
bool HasBearerScheme(std::string_view value) {
  if (value.size() < kScheme.size()) return false;
  for (std::size_t i = 0; i < kScheme.size(); ++i) {
    if (std::tolower(static_cast<unsigned char>(value[i])) !=
        std::tolower(static_cast<unsigned char>(kScheme[i]))) {
      return false;
    }
  }
  return true;
}

}  // namespace

bool ConstantTimeEquals(std::string_view a, std::string_view b) {
  // Every byte of `a` is compared (against `b` cycled), whatever matches,
  // and the length difference is folded in rather than returned early.
  unsigned diff = static_cast<unsigned>(a.size() != b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    const char other = b.empty() ? '\0' : b[i % b.size()];
    diff |= static_cast<unsigned char>(a[i]) ^ static_cast<unsigned char>(other);
  }
  return diff == 0 && !b.empty();
}

std::string ReadTokenFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read the token file " + path);
  std::stringstream contents;
  contents << in.rdbuf();
  std::string token = contents.str();
  const std::size_t first = token.find_first_not_of(kWhitespace);
  if (first == std::string::npos) throw std::runtime_error("the token file " + path + " is empty");
  token = token.substr(first, token.find_last_not_of(kWhitespace) - first + 1);
  return token;
}

grpc::Status BearerTokenProcessor::Process(const InputMetadata& auth_metadata, grpc::AuthContext*,
                                           OutputMetadata* consumed_auth_metadata,
                                           OutputMetadata*) {
  const auto header = auth_metadata.find(grpc::string_ref(kHeader.data(), kHeader.size()));
  if (header == auth_metadata.end()) {
    return Refuse(auth_metadata, "no authorization metadata",
                  "this gyrocompd requires a bearer token: send metadata "
                  "\"authorization: Bearer <token>\"");
  }
  const std::string_view value(header->second.data(), header->second.size());
  if (!HasBearerScheme(value)) {
    return Refuse(auth_metadata, "not the Bearer scheme",
                  "the authorization metadata must be \"Bearer <token>\"");
  }
  if (!ConstantTimeEquals(value.substr(kScheme.size()), token_)) {
    return Refuse(auth_metadata, "a wrong token",
                  "the bearer token is not valid for this gyrocompd");
  }
  consumed_auth_metadata->insert({std::string(kHeader), std::string(value)});
  return grpc::Status::OK;
}

grpc::Status BearerTokenProcessor::Refuse(const InputMetadata& auth_metadata, const char* why,
                                          const char* message) const {
  // The method, not the peer: gRPC gives a processor no address. Never the token.
  std::string method = "?";
  if (const auto path = auth_metadata.find(":path"); path != auth_metadata.end()) {
    method = std::string(path->second.data(), std::min<std::size_t>(path->second.size(), 100));
  }
  spdlog::warn("refused an unauthenticated call to {}: {}", method, why);
  // Slows a guesser to a few tries a second per connection; bounded, and on
  // gRPC's pool for blocking processors, not its event threads.
  std::this_thread::sleep_for(failure_delay_);
  return {grpc::StatusCode::UNAUTHENTICATED, message};
}

}  // namespace gyrocomp::server::daemon
