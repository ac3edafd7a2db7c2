#include "daemon/job_runner.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <exception>
#include <optional>
#include <utility>

#include "daemon/partial_result.h"
#include "daemon/sample_proto.h"
#include "gyrocomp/core/analysis/compaction_analysis.h"
#include "gyrocomp/core/free_scene.h"
#include "gyrocomp/core/gyratory_scene.h"
#include "gyrocomp/v1/result.pb.h"
#include "gyrocomp/v1/spec.pb.h"
#include "snapshot_proto.h"
#include "spec_conversion.h"

namespace gyrocomp::server::daemon {

namespace {

using SteadyClock = std::chrono::steady_clock;

double SecondsSince(SteadyClock::time_point since) {
  return std::chrono::duration<double>(SteadyClock::now() - since).count();
}

std::string Serialize(const v1::JobResult& result) {
  std::string bytes;
  result.SerializeToString(&bytes);
  return bytes;
}

}  // namespace

// One gyratory run: the hooks core calls and the samples not yet stored.
// Everything here runs on the worker's thread, inside core's step loop.
class JobRunner::Run {
 public:
  Run(JobRunner& runner, const store::Job& job, std::int64_t first_index)
      : runner_(runner), job_(job), stored_(first_index) {}

  core::GyratoryHooks Hooks() {
    core::GyratoryHooks hooks;
    hooks.on_sample = [this](const core::CompactionSample& sample) { OnSample(sample); };
    hooks.on_stage = [this](const core::StageReport& stage) {
      spdlog::info("job {}: stage {} done in {:.2f} s (phi {:.4f}) {}", job_.id, stage.name,
                   stage.wall_seconds, stage.solid_fraction, stage.note);
      // For GetResult while the job runs; the final result replaces it.
      RecordStage(runner_.store_, job_.id, stage);
    };
    hooks.cancelled = [this] { return Cancelled(); };
    hooks.checkpoint_due = [this] { return CheckpointDue(); };
    hooks.on_checkpoint = [this](std::string state, std::size_t samples) {
      OnCheckpoint(std::move(state), samples);
    };
    hooks.on_snapshot = [this](const core::Snapshot& snapshot) { OnSnapshot(snapshot); };
    return hooks;
  }

  // Stores a snapshot as the run takes it (a serialized gyrocomp.v1.Snapshot).
  void OnSnapshot(const core::Snapshot& snapshot) {
    store::SnapshotRecord record;
    record.index = snapshot.index;
    record.stage = snapshot.stage;
    record.time = snapshot.time;
    record.scheduled_time = snapshot.scheduled_time;
    record.particles = static_cast<std::int64_t>(snapshot.id.size());
    record.contacts = static_cast<std::int64_t>(snapshot.contacts.size());
    ToProto(snapshot).SerializeToString(&record.data);
    runner_.store_.PutSnapshot(job_.id, record);
    spdlog::debug("job {}: snapshot {} ({}, t = {} s, {} bytes)", job_.id, record.index,
                  record.stage, record.time, record.data.size());
  }

  // Stores the samples not yet stored.
  void Flush() {
    if (pending_.empty()) return;
    stored_ = runner_.store_.AppendSamples(job_.id, stored_, pending_);
    pending_.clear();
  }

  bool cancel_requested() const { return cancel_requested_; }
  // The same poll as the gyratory hook, for runs that take a bare callback.
  bool PollCancelled() { return Cancelled(); }
  bool stopped_for_shutdown() const { return stopped_for_shutdown_; }

 private:
  void OnSample(const core::CompactionSample& sample) {
    std::string bytes;
    SampleToProto(sample).SerializeToString(&bytes);
    runner_.hub_.Publish(job_.id, bytes);
    if (pending_.empty()) first_pending_ = SteadyClock::now();
    pending_.push_back(std::move(bytes));
    if (static_cast<int>(pending_.size()) >= runner_.options_.sample_batch ||
        SecondsSince(first_pending_) >= runner_.options_.sample_flush_interval_s) {
      Flush();
    }
  }

  // Reads the store's cancel flag at most every cancel_poll_interval_s, so
  // a cancel takes effect well within a second without a read per poll.
  bool Cancelled() {
    if (runner_.stopping_) {
      // Shutdown: stop once the checkpoint has been taken, or at once if the
      // run cannot take one (stages I-III run again from the start).
      if (checkpointed_for_shutdown_ || !in_stage_four_) {
        stopped_for_shutdown_ = true;
        return true;
      }
      return false;
    }
    if (SecondsSince(last_cancel_poll_) < runner_.options_.cancel_poll_interval_s) return false;
    last_cancel_poll_ = SteadyClock::now();
    const std::optional<store::Job> job = runner_.store_.GetJob(job_.id);
    cancel_requested_ = !job || job->cancel_requested;
    return cancel_requested_;
  }

  // checkpoint_due is polled in stage IV only, which is how the run knows it is there.
  bool CheckpointDue() {
    in_stage_four_ = true;
    if (runner_.stopping_) return !checkpointed_for_shutdown_;
    return SecondsSince(last_checkpoint_) >= runner_.options_.checkpoint_interval_s;
  }

  void OnCheckpoint(std::string state, std::size_t samples) {
    // The store refuses a checkpoint past its samples: flush first.
    Flush();
    runner_.store_.PutCheckpoint(job_.id, state, static_cast<std::int64_t>(samples));
    last_checkpoint_ = SteadyClock::now();
    if (runner_.stopping_) checkpointed_for_shutdown_ = true;
    spdlog::info("job {}: checkpoint at {} samples ({} bytes)", job_.id, samples, state.size());
  }

  JobRunner& runner_;
  const store::Job& job_;
  std::int64_t stored_;  // the store's samples_count
  std::vector<store::Bytes> pending_;
  SteadyClock::time_point first_pending_;
  SteadyClock::time_point last_cancel_poll_ = SteadyClock::now();
  SteadyClock::time_point last_checkpoint_ = SteadyClock::now();
  bool cancel_requested_ = false;
  bool in_stage_four_ = false;
  bool checkpointed_for_shutdown_ = false;
  bool stopped_for_shutdown_ = false;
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
    v1::JobResult result;
    std::string failure;
    bool cancelled = false;
    bool requeue = false;
    if (spec.has_gyratory()) {
      const core::GyratorySpec core_spec = FromProto(spec.gyratory());
      // A resumed run re-emits the samples after its checkpoint; anything
      // stored past it (or every sample, without one) is taken again.
      const std::optional<store::Checkpoint> checkpoint = store_.GetCheckpoint(job.id);
      const std::int64_t first_index = checkpoint ? checkpoint->samples_count : 0;
      store_.TruncateSamples(job.id, first_index);
      if (checkpoint) {
        spdlog::info("job {}: resuming from its checkpoint at {} samples", job.id, first_index);
      }
      hub_.Begin(job.id, first_index);
      Run run(*this, job, first_index);
      const core::GyratoryResult gyratory =
          core::RunGyratory(core_spec, run.Hooks(), checkpoint ? &checkpoint->state : nullptr);
      run.Flush();
      std::optional<core::analysis::CompactionAnalysis> analysis;
      if (!gyratory.failure && gyratory.stop_reason != "cancelled") {
        analysis = core::analysis::AnalyzeCompaction(core_spec, gyratory);
      }
      *result.mutable_gyratory() = ToProto(gyratory, analysis ? &*analysis : nullptr);
      if (gyratory.failure) failure = gyratory.failure->message;
      requeue = run.stopped_for_shutdown();
      cancelled = !requeue && gyratory.stop_reason == "cancelled";
    } else if (spec.has_free_scene()) {
      // Free scenes are verification runs: no samples or checkpoints, but
      // they cancel (and stop for a shutdown, to rerun from the start).
      Run run(*this, job, 0);
      const core::FreeSceneResult free = core::RunFreeScene(
          FromProto(spec.free_scene()), [&run] { return run.PollCancelled(); },
          [&run](const core::Snapshot& snapshot) { run.OnSnapshot(snapshot); });
      *result.mutable_free_scene() = ToProto(free);
      if (free.failure) failure = free.failure->message;
      requeue = run.stopped_for_shutdown();
      cancelled = !requeue && free.cancelled;
    } else {
      throw std::runtime_error("the spec sets no scene");
    }

    if (requeue) {
      // Shutdown: back to the queue with the checkpoint kept, to resume.
      store_.TransitionJob(job.id, store::JobState::kRunning, store::JobState::kQueued);
      spdlog::info("job {}: stopped for shutdown, queued to resume", job.id);
    } else {
      // Result first, then the state: a crash between them reruns the job.
      store_.PutResult(job.id, Serialize(result));
      if (!failure.empty()) {
        store_.TransitionJob(job.id, store::JobState::kRunning, store::JobState::kFailed, failure);
        spdlog::warn("job {}: failed: {}", job.id, failure);
      } else if (cancelled) {
        store_.TransitionJob(job.id, store::JobState::kRunning, store::JobState::kCancelled,
                             "cancelled by request");
        spdlog::info("job {}: cancelled", job.id);
      } else {
        store_.TransitionJob(job.id, store::JobState::kRunning, store::JobState::kSucceeded);
        spdlog::info("job {}: succeeded", job.id);
      }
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
