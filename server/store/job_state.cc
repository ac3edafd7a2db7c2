#include "store/job_state.h"

#include <array>

namespace gyrocomp::server::store {
namespace {

constexpr std::array<std::string_view, kJobStateCount> kNames = {"QUEUED", "RUNNING", "SUCCEEDED",
                                                                 "FAILED", "CANCELLED"};

}  // namespace

std::string_view JobStateName(JobState state) { return kNames[static_cast<std::size_t>(state)]; }

std::optional<JobState> ParseJobState(std::string_view name) {
  for (std::size_t i = 0; i < kNames.size(); ++i) {
    if (kNames[i] == name) return static_cast<JobState>(i);
  }
  return std::nullopt;
}

bool IsFinished(JobState state) {
  return state == JobState::kSucceeded || state == JobState::kFailed ||
         state == JobState::kCancelled;
}

bool IsAllowedTransition(JobState from, JobState to) {
  switch (from) {
    case JobState::kQueued:
      return to == JobState::kRunning || to == JobState::kCancelled;
    case JobState::kRunning:
      return to == JobState::kSucceeded || to == JobState::kFailed || to == JobState::kCancelled ||
             to == JobState::kQueued;
    case JobState::kSucceeded:
    case JobState::kFailed:
    case JobState::kCancelled:
      return false;
  }
  return false;
}

}  // namespace gyrocomp::server::store
