// A job's life cycle:
//
//   QUEUED  -> RUNNING | CANCELLED
//   RUNNING -> SUCCEEDED | FAILED | CANCELLED
//   RUNNING -> QUEUED     (crash recovery: the run resumes from its checkpoint)
//
// SUCCEEDED, FAILED and CANCELLED are final.
#pragma once

#include <optional>
#include <string_view>

namespace gyrocomp::server::store {

enum class JobState { kQueued, kRunning, kSucceeded, kFailed, kCancelled };

inline constexpr int kJobStateCount = 5;

// "QUEUED", "RUNNING", ...: the names the database stores.
std::string_view JobStateName(JobState state);
std::optional<JobState> ParseJobState(std::string_view name);

// SUCCEEDED, FAILED or CANCELLED.
bool IsFinished(JobState state);

bool IsAllowedTransition(JobState from, JobState to);

}  // namespace gyrocomp::server::store
