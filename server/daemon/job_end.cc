#include "daemon/job_end.h"

#include <spdlog/spdlog.h>

namespace gyrocomp::server::daemon {

void RecordJobEnd(store::JobStore& store, const std::string& job_id, const v1::JobResult& result,
                  const std::string& failure, bool cancelled) {
  std::string bytes;
  result.SerializeToString(&bytes);
  store.PutResult(job_id, bytes);
  if (!failure.empty()) {
    store.TransitionJob(job_id, store::JobState::kRunning, store::JobState::kFailed, failure);
    spdlog::warn("job {}: failed: {}", job_id, failure);
  } else if (cancelled) {
    store.TransitionJob(job_id, store::JobState::kRunning, store::JobState::kCancelled,
                        "cancelled by request");
    spdlog::info("job {}: cancelled", job_id);
  } else {
    store.TransitionJob(job_id, store::JobState::kRunning, store::JobState::kSucceeded);
    spdlog::info("job {}: succeeded", job_id);
  }
}

}  // namespace gyrocomp::server::daemon
