#include "daemon/service_error.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cstddef>

#include "store/bounded_text.h"
#include "store/sqlite_db.h"
#include "store/store_error.h"

namespace gyrocomp::server::daemon {

namespace {

std::string Describe(const std::vector<core::Violation>& violations) {
  // The count first, then one violation a line, as gyrocomp-sim prints
  // them: the first kMaxListedViolations, each value cut short, so a sweep
  // of a thousand bad points still fits in a status message.
  std::vector<core::Violation> listed(
      violations.begin(), violations.begin() + static_cast<std::ptrdiff_t>(std::min(
                                                   violations.size(), kMaxListedViolations)));
  for (core::Violation& v : listed) {
    v.field = store::Truncated(v.field, 80);
    v.value = store::Truncated(v.value, 40);
  }
  std::string out = "invalid spec (" + std::to_string(violations.size()) + " violation" +
                    (violations.size() == 1 ? "" : "s") + "):\n" + core::FormatViolations(listed);
  if (violations.size() > listed.size()) {
    out += "\n... and " + std::to_string(violations.size() - listed.size()) + " more";
  }
  return out;
}

grpc::Status Bounded(grpc::StatusCode code, const std::string& message) {
  return {code, store::Truncated(message, kMaxStatusMessageChars)};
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
    return Bounded(grpc::StatusCode::INVALID_ARGUMENT, e.what());
  } catch (const LimitError& e) {
    return Bounded(grpc::StatusCode::RESOURCE_EXHAUSTED, e.what());
  } catch (const ConflictError& e) {
    return Bounded(grpc::StatusCode::ALREADY_EXISTS, e.what());
  } catch (const store::StoreError& e) {
    return Bounded(CodeOf(e.code()), e.what());
  } catch (const store::SqliteError& e) {
    spdlog::error("store failure: {} (sql: {})", e.what(), e.sql());
    if (store::IsStoreFull(e)) {
      return {grpc::StatusCode::RESOURCE_EXHAUSTED,
              "the job store is full (database or disk full); free space in the daemon's data "
              "folder, then retry"};
    }
    return {grpc::StatusCode::INTERNAL, "the job store failed; see the daemon's log"};
  } catch (const std::exception& e) {
    spdlog::error("unexpected error: {}", e.what());
    return Bounded(grpc::StatusCode::INTERNAL, e.what());
  } catch (...) {
    spdlog::error("unexpected non-standard exception");
    return {grpc::StatusCode::INTERNAL, "unexpected error"};
  }
}

}  // namespace gyrocomp::server::daemon
