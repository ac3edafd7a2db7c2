// Errors a caller can act on (bad input, missing job, wrong state), kept apart
// from SqliteError (the database itself failed) so the service can map each
// to a canonical gRPC code in one place.
#pragma once

#include <stdexcept>
#include <string>

namespace gyrocomp::server::store {

enum class StoreErrorCode {
  kNotFound,            // no job or sweep with that id
  kInvalidArgument,     // the request itself is wrong (bad page token, negative size)
  kFailedPrecondition,  // the request is fine but the job's state forbids it
};

class StoreError : public std::runtime_error {
 public:
  StoreError(StoreErrorCode code, const std::string& message)
      : std::runtime_error(message), code_(code) {}

  StoreErrorCode code() const { return code_; }

 private:
  StoreErrorCode code_;
};

}  // namespace gyrocomp::server::store
