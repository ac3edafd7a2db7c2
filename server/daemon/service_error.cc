#include "daemon/service_error.h"

#include <spdlog/spdlog.h>

#include "store/sqlite_db.h"
#include "store/store_error.h"

namespace gyrocomp::server::daemon {

namespace {

std::string Describe(const std::vector<core::Violation>& violations) {
  // The count first, then one violation a line, as gyrocomp-sim prints them.
  return "invalid spec (" + std::to_string(violations.size()) + " violation" +
         (violations.size() == 1 ? "" : "s") + "):\n" + core::FormatViolations(violations);
}

grpc::StatusCode CodeOf(store::StoreErrorCode code) {
  switch (code) {
    case store::StoreErrorCode::kNotFound:
      return grpc::StatusCode::NOT_FOUND;
    case store::StoreErrorCode::kInvalidArgument:
      return grpc::StatusCode::INVALID_ARGUMENT;
    case store::StoreErrorCode::kFailedPrecondition:
      break;
  }
  return grpc::StatusCode::FAILED_PRECONDITION;
}

}  // namespace

InvalidArgumentError::InvalidArgumentError(std::vector<core::Violation> violations)
    : std::runtime_error(Describe(violations)), violations_(std::move(violations)) {}

grpc::Status StatusOfCurrentException() {
  try {
    throw;
  } catch (const InvalidArgumentError& e) {
    return {grpc::StatusCode::INVALID_ARGUMENT, e.what()};
  } catch (const LimitError& e) {
    return {grpc::StatusCode::RESOURCE_EXHAUSTED, e.what()};
  } catch (const store::StoreError& e) {
    return {CodeOf(e.code()), e.what()};
  } catch (const store::SqliteError& e) {
    spdlog::error("store failure: {} (sql: {})", e.what(), e.sql());
    return {grpc::StatusCode::INTERNAL, "the job store failed; see the daemon's log"};
  } catch (const std::exception& e) {
    spdlog::error("unexpected error: {}", e.what());
    return {grpc::StatusCode::INTERNAL, e.what()};
  } catch (...) {
    spdlog::error("unexpected non-standard exception");
    return {grpc::StatusCode::INTERNAL, "unexpected error"};
  }
}

}  // namespace gyrocomp::server::daemon
