// The daemon's errors and their one translation to grpc::Status (the
// TensorFlow Serving habit: handlers throw or return plain values, and
// RunAndTranslate turns whatever they threw into a canonical code).
#pragma once

#include <grpcpp/support/status.h>

#include <exception>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "gyrocomp/core/validation.h"

namespace gyrocomp::server::daemon {

// A spec or request that breaks the rules: every violation at once, each
// with the field (as the JSON names it), the value and the allowed range.
class InvalidArgumentError : public std::runtime_error {
 public:
  explicit InvalidArgumentError(std::vector<core::Violation> violations);
  const std::vector<core::Violation>& violations() const { return violations_; }

 private:
  std::vector<core::Violation> violations_;
};

// A server limit (queue length, particle count, request size) that the
// request would exceed: RESOURCE_EXHAUSTED, since a smaller request or a
// later retry may succeed.
class LimitError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A request_id (idempotency key) already used for a different request:
// ALREADY_EXISTS, since retrying cannot help and a new key would.
class ConflictError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The most characters of a status message: gRPC sends it in trailing
// metadata, which clients cap at 8 KiB by default.
inline constexpr std::size_t kMaxStatusMessageChars = 2000;
// Violations listed one a line in an INVALID_ARGUMENT message; the rest are counted.
inline constexpr std::size_t kMaxListedViolations = 20;

// The canonical status of the exception being handled: call from a catch
// block. StoreError keeps its code; a SqliteError for a full disk or
// database is RESOURCE_EXHAUSTED; any other SqliteError and anything else is
// INTERNAL (logged, since the caller cannot act on it). Every message is cut
// to kMaxStatusMessageChars.
grpc::Status StatusOfCurrentException();

// Runs `handler` (returning void) and answers OK, or the status of what it threw.
template <typename Handler>
grpc::Status RunAndTranslate(Handler&& handler) {
  try {
    std::forward<Handler>(handler)();
    return grpc::Status::OK;
  } catch (...) {
    return StatusOfCurrentException();
  }
}

}  // namespace gyrocomp::server::daemon
