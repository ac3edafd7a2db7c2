#include "daemon/job_runner.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <deque>
#include <exception>
#include <optional>
#include <utility>

#include "daemon/job_end.h"
#include "daemon/job_execution.h"
#include "daemon/partial_result.h"
#include "daemon/progress_tracker.h"
#include "daemon/snapshot_record.h"
#include "daemon/spec_check.h"
#include "gyrocomp/core/gyratory_scene.h"
#include "gyrocomp/v1/result.pb.h"
#include "gyrocomp/v1/spec.pb.h"

namespace gyrocomp::server::daemon {

namespace {

ExecutionOptions ExecutionOptionsOf(const JobRunnerOptions& options) {
  return {options.checkpoint_interval_s, options.cancel_poll_interval_s, options.sample_batch,
          options.sample_flush_interval_s};
}

}  // namespace

// The local pool's reporter: straight into the store, live to the hub, each
// sample with the fraction done computed once, as the run takes it.
class JobRunner::StoreReporter final : public RunReporter {
 public:
  StoreReporter(JobRunner& runner, const store::Job& job, ProgressTracker tracker,
                std::int64_t first_index)
      : runner_(runner), job_(job), tracker_(std::move(tracker)), next_live_(first_index) {}

  void Live(const std::string& sample) override {
    store::Sample tracked = tracker_.Track(next_live_, sample);
    unstored_.emplace_back(next_live_++, tracked.fraction_done);
    runner_.hub_.Publish(job_.id, std::move(tracked));
  }
  void Samples(std::int64_t first_index, const std::vector<std::string>& samples) override {
    std::vector<store::Sample> batch;
    batch.reserve(samples.size());
    std::int64_t index = first_index;
    for (const std::string& sample : samples) {
      // Live saw each sample first, in order; should one have skipped it, track it here.
      while (!unstored_.empty() && unstored_.front().first < index) unstored_.pop_front();
      if (!unstored_.empty() && unstored_.front().first == index) {
        batch.push_back(store::Sample{sample, unstored_.front().second});
        unstored_.pop_front();
      } else {
        batch.push_back(tracker_.Track(index, sample));
      }
      ++index;
    }
    runner_.store_.AppendSamplesWithProgress(job_.id, first_index, batch);
  }
  void Stage(const core::StageReport& stage) override {
    spdlog::info("job {}: stage {} done in {:.2f} s (phi {:.4f}) {}", job_.id, stage.name,
                 stage.wall_seconds, stage.solid_fraction, stage.note);
    // For GetResult while the job runs; the final result replaces it.
    RecordStage(runner_.store_, job_.id, stage);
  }
  void Checkpoint(const std::string& state, std::int64_t samples_count) override {
    runner_.store_.PutCheckpoint(job_.id, state, samples_count);
    spdlog::info("job {}: checkpoint at {} samples ({} bytes)", job_.id, samples_count,
                 state.size());
  }
  bool CancelRequested() override {
    const std::optional<store::Job> job = runner_.store_.GetJob(job_.id);
    return !job || job->cancel_requested;
  }
  void Snapshot(const core::Snapshot& snapshot) override {
    const store::SnapshotRecord record = SnapshotRecordOf(snapshot);
    runner_.store_.PutSnapshot(job_.id, record);
    spdlog::debug("job {}: snapshot {} ({}, t = {} s, {} bytes)", job_.id, record.index,
                  record.stage, record.time, record.data.size());
  }

 private:
  JobRunner& runner_;
  const store::Job& job_;
  ProgressTracker tracker_;
  std::int64_t next_live_;
  // Index and fraction done of the samples published and not yet stored.
  std::deque<std::pair<std::int64_t, std::optional<double>>> unstored_;
};

JobRunner::JobRunner(store::JobStore& store, EventHub& hub, JobRunnerOptions options)
    : store_(store), hub_(hub), options_(options) {}

JobRunner::~JobRunner() { Stop(); }

void JobRunner::Start() {
  for (int i = 0; i < options_.workers; ++i) {
    threads_.emplace_back([this, i] { WorkerLoop(i); });
  }
}

void JobRunner::Wake() {
  {
    std::lock_guard lock(mutex_);
    ++wake_count_;
  }
  wake_.notify_all();
}

void JobRunner::Stop() {
  stopping_ = true;
  wake_.notify_all();
  for (std::thread& thread : threads_) {
    if (thread.joinable()) thread.join();
  }
  threads_.clear();
}

bool JobRunner::ClaimNext(store::Job* job) {
  // One claim at a time: two workers would otherwise race for the same job
  // (the store's compare-and-set would refuse the loser, but why try).
  std::lock_guard lock(mutex_);
  for (;;) {
    std::optional<store::Job> next = store_.NextQueued();
    if (!next) return false;
    try {
      *job = store_.TransitionJob(next->id, store::JobState::kQueued, store::JobState::kRunning);
      return true;
    } catch (const store::StoreError&) {
      // Cancelled or deleted between the two calls: look again.
    }
  }
}

void JobRunner::WorkerLoop(int worker) {
  spdlog::debug("worker {} started", worker);
  while (!stopping_) {
    store::Job job;
    bool claimed = false;
    try {
      claimed = ClaimNext(&job);
    } catch (const std::exception& e) {
      spdlog::error("worker {}: cannot read the queue: {}", worker, e.what());
    }
    if (claimed) {
      RunJob(job);
      continue;
    }
    std::unique_lock lock(mutex_);
    const std::uint64_t seen = wake_count_;
    wake_.wait_for(lock, std::chrono::duration<double>(options_.idle_poll_interval_s),
                   [&] { return stopping_ || wake_count_ != seen; });
  }
  spdlog::debug("worker {} stopped", worker);
}

void JobRunner::RunJob(const store::Job& job) {
  spdlog::info("job {}: running (priority {})", job.id, job.priority);
  try {
    v1::JobSpec spec;
    if (!spec.ParseFromString(job.spec)) throw std::runtime_error("the stored spec is unreadable");
    if (JobRanks(spec) > 1) {
      // Several processes: mpirun gyrocomp-worker, which reports through a
      // lease as a remote worker does (local_mpi.h).
      if (!mpi_) {
        RecordFailure(job, "ranks " + std::to_string(JobRanks(spec)) +
                               ": this gyrocompd's local pool cannot start MPI jobs");
        hub_.End(job.id);
        return;
      }
      // Each rank's threads (unset: 1), whichever the scene: the worker's --cpus.
      const int threads =
          spec.has_free_scene() ? spec.free_scene().threads() : spec.gyratory().threads();
      mpi_->Run(job, JobRanks(spec), std::max(1, threads), stopping_);
      return;
    }
    // A resumed run re-emits the samples after its checkpoint; anything
    // stored past it (or every sample, without one) is taken again.
    std::optional<store::Checkpoint> checkpoint;
    std::int64_t first_index = 0;
    if (spec.has_gyratory()) {
      checkpoint = store_.GetCheckpoint(job.id);
      first_index = checkpoint ? checkpoint->samples_count : 0;
      store_.TruncateSamples(job.id, first_index);
      if (checkpoint) {
        spdlog::info("job {}: resuming from its checkpoint at {} samples", job.id, first_index);
      }
      hub_.Begin(job.id, first_index);
    }
    StoreReporter reporter(*this, job, TrackerForRun(store_, job.id, spec, first_index),
                           first_index);
    const ExecutionOutcome outcome =
        ExecuteJob(spec, checkpoint ? &checkpoint->state : nullptr, first_index, reporter,
                   ExecutionOptionsOf(options_), stopping_);
    if (outcome.stopped) {
      // Shutdown: back to the queue with the checkpoint kept, to resume.
      store_.TransitionJob(job.id, store::JobState::kRunning, store::JobState::kQueued);
      spdlog::info("job {}: stopped for shutdown, queued to resume", job.id);
    } else {
      RecordJobEnd(store_, job.id, outcome.result, outcome.failure, outcome.cancelled);
    }
  } catch (const store::SqliteError& e) {
    spdlog::error("job {}: the store failed: {}", job.id, e.what());
    RecordFailure(job, std::string("the job store failed while the job ran (") + e.what() +
                           "); submit it again");
  } catch (const std::exception& e) {
    spdlog::error("job {}: {}", job.id, e.what());
    RecordFailure(job, std::string("internal error: ") + e.what());
  }
  hub_.End(job.id);
}

void JobRunner::RecordFailure(const store::Job& job, const std::string& reason) {
  // This worker owns the RUNNING job until the store has its end: a worker
  // that gave up here would leave it RUNNING with no one to finish, cancel
  // or delete it (a full disk, say, fails the samples and then this write
  // too). So retry, backing off, until the store takes it; at a shutdown,
  // leave it RUNNING: the next start requeues it (RecoverAfterCrash).
  double delay_s = options_.store_retry_initial_s;
  for (int attempt = 1;; ++attempt) {
    try {
      store_.TransitionJob(job.id, store::JobState::kRunning, store::JobState::kFailed, reason);
      if (attempt > 1) spdlog::info("job {}: failure recorded after {} attempts", job.id, attempt);
      return;
    } catch (const store::StoreError& e) {
      // Not RUNNING any more (deleted, or ended by someone else): nothing to own.
      spdlog::warn("job {}: not recording the failure: {}", job.id, e.what());
      return;
    } catch (const std::exception& e) {
      if (attempt == 1 || attempt % 10 == 0) {
        spdlog::error(
            "job {}: cannot record the failure yet (attempt {}): {}; retrying every "
            "{:.1f} s at most",
            job.id, attempt, e.what(), options_.store_retry_max_s);
      }
    }
    std::unique_lock lock(mutex_);
    if (wake_.wait_for(lock, std::chrono::duration<double>(delay_s),
                       [&] { return stopping_.load(); })) {
      spdlog::warn(
          "job {}: shutting down before its failure was recorded; the next start "
          "queues it again",
          job.id);
      return;
    }
    delay_s = std::min(2.0 * delay_s, options_.store_retry_max_s);
  }
}

}  // namespace gyrocomp::server::daemon
