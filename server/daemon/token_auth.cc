#include "daemon/token_auth.h"

#include <fstream>
#include <sstream>
#include <stdexcept>

namespace gyrocomp::server::daemon {

namespace {

constexpr std::string_view kHeader = "authorization";
constexpr std::string_view kScheme = "Bearer ";
constexpr std::string_view kWhitespace = " \t\r\n";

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
    return {grpc::StatusCode::UNAUTHENTICATED,
            "this gyrocompd requires a bearer token: send metadata "
            "\"authorization: Bearer <token>\""};
  }
  const std::string_view value(header->second.data(), header->second.size());
  if (value.substr(0, kScheme.size()) != kScheme) {
    return {grpc::StatusCode::UNAUTHENTICATED,
            "the authorization metadata must be \"Bearer <token>\""};
  }
  if (!ConstantTimeEquals(value.substr(kScheme.size()), token_)) {
    return {grpc::StatusCode::UNAUTHENTICATED, "the bearer token is not valid for this gyrocompd"};
  }
  consumed_auth_metadata->insert({std::string(kHeader), std::string(value)});
  return grpc::Status::OK;
}

}  // namespace gyrocomp::server::daemon
