// ExecuteJob: one job's run on core, the same wherever it runs — a thread of
// gyrocompd's local pool or a remote gyrocomp-worker. What the run produces
// goes to a RunReporter: the store for the local pool, gRPC calls to the
// daemon for a remote worker. So a job's curve is the same bits either way.
#pragma once

#include <atomic>
#include <cstdint>
#include <string>
#include <vector>

#include "gyrocomp/core/communicator.h"
#include "gyrocomp/core/gyratory_scene.h"
#include "gyrocomp/core/snapshot.h"
#include "gyrocomp/v1/result.pb.h"
#include "gyrocomp/v1/spec.pb.h"

namespace gyrocomp::server::daemon {

// Where a run's output goes. Called on the run's thread, inside core's step loop.
class RunReporter {
 public:
  virtual ~RunReporter() = default;
  // Every sample as it is taken, before batching (the daemon's live watchers).
  virtual void Live(const std::string& /*sample*/) {}
  // A batch of serialized CompactionSamples, first_index counting from 0.
  virtual void Samples(std::int64_t first_index, const std::vector<std::string>& samples) = 0;
  virtual void Stage(const core::StageReport& stage) = 0;
  // The run's full state after `samples_count` samples (all of them already reported).
  virtual void Checkpoint(const std::string& state, std::int64_t samples_count) = 0;
  // Whether the job's cancel was requested; polled every cancel_poll_interval_s.
  virtual bool CancelRequested() = 0;
  // A snapshot as the run takes it (a resumed run takes the later ones
  // again, under the same index).
  virtual void Snapshot(const core::Snapshot& snapshot) = 0;
};

// Reports nothing: the reporter of a job's ranks other than 0.
class NullReporter final : public RunReporter {
 public:
  void Samples(std::int64_t, const std::vector<std::string>&) override {}
  void Stage(const core::StageReport&) override {}
  void Checkpoint(const std::string&, std::int64_t) override {}
  bool CancelRequested() override { return false; }
  void Snapshot(const core::Snapshot&) override {}
};

struct ExecutionOptions {
  double checkpoint_interval_s = 120;   // wall seconds between checkpoints
  double cancel_poll_interval_s = 0.2;  // wall seconds between CancelRequested calls
  int sample_batch = 50;                // samples per Samples call ...
  double sample_flush_interval_s = 1;   // ... or fewer, at most this long after the first
  // The job's ranks (JobSpec.ranks > 1: one process each, all calling
  // ExecuteJob with their own communicator); null: this process alone.
  // Only rank 0 reports (the others' reporter is never called), and the
  // hooks' decisions that hang on one process's clock or flags (cancel,
  // checkpoint due, stop) are rank 0's, sent to all ranks at the same poll
  // (a stop asked of any rank counts), so all stop or checkpoint together.
  core::Communicator* communicator = nullptr;
};

struct ExecutionOutcome {
  v1::JobResult result;
  std::string failure;     // non-empty: the run FAILED (a guard's reason)
  bool cancelled = false;  // stopped by CancelRequested
  // Stopped because `stopping` was set: after a checkpoint if the run was in
  // stage IV (stages I-III run again from the start). The job goes back to
  // the queue; `result` means nothing.
  bool stopped = false;
};

// Runs `spec` from `checkpoint` (core's state after `first_index` samples;
// null: from the start). `stopping` asks for a graceful stop. Throws
// std::runtime_error for a spec with no scene.
ExecutionOutcome ExecuteJob(const v1::JobSpec& spec, const std::string* checkpoint,
                            std::int64_t first_index, RunReporter& reporter,
                            const ExecutionOptions& options, const std::atomic<bool>& stopping);

}  // namespace gyrocomp::server::daemon
