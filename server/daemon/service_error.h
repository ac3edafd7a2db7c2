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

// The canonical status of the exception being handled: call from a catch
// block. StoreError keeps its code; SqliteError and anything else is
// INTERNAL (logged, since the caller cannot act on it).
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
