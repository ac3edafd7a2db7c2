// What the store keeps, as plain structs. Specs, samples, results and
// checkpoints are opaque bytes (serialized protos): the store knows nothing of
// their contents, only the few columns it needs for queries, and a sample's
// fraction done, which the runner computes once as it takes the sample.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "store/job_state.h"

namespace gyrocomp::server::store {

// Opaque bytes; std::string because that is what protobuf serializes into.
using Bytes = std::string;

struct Job {
  std::string id;
  std::string request_id;               // empty: submitted without one
  std::optional<std::string> sweep_id;  // set for a point of a sweep
  JobState state = JobState::kQueued;
  int priority = 0;  // higher runs first
  Bytes spec;
  std::string failure_reason;               // why it FAILED (or was CANCELLED by the runner)
  std::int64_t created_ms = 0;              // unix milliseconds, from the injected clock
  std::optional<std::int64_t> started_ms;   // first time it ran; kept across a resume
  std::optional<std::int64_t> finished_ms;  // when it reached a final state
  bool cancel_requested = false;
  std::int64_t samples_count = 0;  // samples stored; the next one has this index
  // Submission order: 1, 2, ... across all jobs, never reused. Orders
  // listings and breaks priority ties in the queue (created_ms cannot: many
  // jobs share a millisecond).
  std::int64_t sequence = 0;
  // Progress at the last stored sample, kept in the row so that reading a
  // job reads no samples: a copy of that sample's bytes (empty: no samples),
  // and the fraction done its runner computed (nullopt: not known, for
  // samples stored before schema version 5 until gyrocompd fills it in).
  Bytes last_sample;
  std::optional<double> fraction_done;

  bool operator==(const Job&) const = default;
};

// One stored sample: its bytes (a serialized CompactionSample) and how far
// the run was towards its stop criterion there, in [0, 1].
struct Sample {
  Bytes data;
  std::optional<double> fraction_done;  // nullopt: not known (see Job::fraction_done)

  bool operator==(const Sample&) const = default;
};

struct Checkpoint {
  Bytes state;                     // the full run state, opaque
  std::int64_t samples_count = 0;  // samples the run had emitted when it was taken
  std::int64_t created_ms = 0;

  bool operator==(const Checkpoint&) const = default;
};

// A snapshot of a run (gyrocomp.v1.Snapshot, opaque here) and the columns
// that find it.
struct SnapshotRecord {
  std::int64_t index = 0;   // the run's numbering, 0, 1, ...
  std::string stage;        // "fill", "settle", "tilt", "load_and_gyrate", "free_scene"
  double time = 0.0;        // s, as taken
  double scheduled_time = 0.0;  // s, as asked for
  std::int64_t particles = 0;
  std::int64_t contacts = 0;
  Bytes data;               // empty in listings
  std::int64_t data_bytes = 0;  // its size as stored

  bool operator==(const SnapshotRecord&) const = default;
};

// How many of a sweep's jobs are in each state.
struct JobCounts {
  std::int64_t queued = 0;
  std::int64_t running = 0;
  std::int64_t succeeded = 0;
  std::int64_t failed = 0;
  std::int64_t cancelled = 0;

  std::int64_t& operator[](JobState state);
  std::int64_t operator[](JobState state) const;
  std::int64_t total() const { return queued + running + succeeded + failed + cancelled; }
  bool operator==(const JobCounts&) const = default;
};

inline std::int64_t& JobCounts::operator[](JobState state) {
  switch (state) {
    case JobState::kQueued:
      return queued;
    case JobState::kRunning:
      return running;
    case JobState::kSucceeded:
      return succeeded;
    case JobState::kFailed:
      return failed;
    case JobState::kCancelled:
      break;
  }
  return cancelled;
}

inline std::int64_t JobCounts::operator[](JobState state) const {
  return const_cast<JobCounts&>(*this)[state];
}

struct Sweep {
  std::string id;
  std::string request_id;  // empty: submitted without one
  Bytes spec;
  std::int64_t created_ms = 0;
  std::int64_t sequence = 0;         // submission order among sweeps, as Job::sequence
  std::vector<std::string> job_ids;  // one per point, in the order submitted
  JobCounts counts;

  // Every point has reached a final state.
  bool finished() const { return counts.queued == 0 && counts.running == 0; }
};

}  // namespace gyrocomp::server::store
