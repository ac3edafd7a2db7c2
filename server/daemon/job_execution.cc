#include "daemon/job_execution.h"

#include <chrono>
#include <optional>
#include <stdexcept>
#include <utility>

#include "daemon/sample_proto.h"
#include "gyrocomp/core/analysis/compaction_analysis.h"
#include "gyrocomp/core/free_scene.h"
#include "spec_conversion.h"

namespace gyrocomp::server::daemon {

namespace {

using SteadyClock = std::chrono::steady_clock;

double SecondsSince(SteadyClock::time_point since) {
  return std::chrono::duration<double>(SteadyClock::now() - since).count();
}

// One run's hooks and the samples not yet reported. Everything here runs on
// the run's thread, inside core's step loop.
class Run {
 public:
  Run(RunReporter& reporter, const ExecutionOptions& options, const std::atomic<bool>& stopping,
      std::int64_t first_index)
      : reporter_(reporter),
        options_(options),
        stopping_(stopping),
        reported_(first_index),
        ranks_(options.communicator && options.communicator->size() > 1 ? options.communicator
                                                                        : nullptr) {}

  core::GyratoryHooks Hooks() {
    core::GyratoryHooks hooks;
    hooks.communicator = options_.communicator;
    hooks.on_sample = [this](const core::CompactionSample& sample) { OnSample(sample); };
    hooks.on_stage = [this](const core::StageReport& stage) { reporter_.Stage(stage); };
    hooks.cancelled = [this] { return Cancelled(); };
    hooks.checkpoint_due = [this] { return CheckpointDue(); };
    hooks.on_checkpoint = [this](std::string state, std::size_t samples) {
      // A checkpoint must not run ahead of the samples reported.
      Flush();
      reporter_.Checkpoint(state, static_cast<std::int64_t>(samples));
      last_checkpoint_ = SteadyClock::now();
      if (Stopping()) checkpointed_for_stop_ = true;
    };
    hooks.on_snapshot = [this](const core::Snapshot& snapshot) { reporter_.Snapshot(snapshot); };
    return hooks;
  }

  void Flush() {
    if (pending_.empty()) return;
    reporter_.Samples(reported_, pending_);
    reported_ += static_cast<std::int64_t>(pending_.size());
    pending_.clear();
  }

  bool Cancelled() {
    if (ranks_) return CancelledAcrossRanks();
    if (stopping_) {
      // Stop once the checkpoint has been taken, or at once if the run
      // cannot take one (stages I-III run again from the start).
      if (checkpointed_for_stop_ || !in_stage_four_) {
        stopped_ = true;
        return true;
      }
      return false;
    }
    if (SecondsSince(last_cancel_poll_) < options_.cancel_poll_interval_s) return false;
    last_cancel_poll_ = SteadyClock::now();
    cancel_requested_ = reporter_.CancelRequested();
    return cancel_requested_;
  }

  bool stopped() const { return stopped_; }

 private:
  void OnSample(const core::CompactionSample& sample) {
    std::string bytes;
    SampleToProto(sample).SerializeToString(&bytes);
    reporter_.Live(bytes);
    if (pending_.empty()) first_pending_ = SteadyClock::now();
    pending_.push_back(std::move(bytes));
    if (static_cast<int>(pending_.size()) >= options_.sample_batch ||
        SecondsSince(first_pending_) >= options_.sample_flush_interval_s) {
      Flush();
    }
  }

  // checkpoint_due is polled in stage IV only, which is how the run knows it is there.
  bool CheckpointDue() {
    in_stage_four_ = true;
    if (ranks_) {
      const bool due =
          ranks_->rank() == 0 && SecondsSince(last_checkpoint_) >= options_.checkpoint_interval_s;
      const Agreement agreed = Agree(due);
      if (agreed.stop) return !checkpointed_for_stop_;
      return agreed.decision;
    }
    if (stopping_) return !checkpointed_for_stop_;
    return SecondsSince(last_checkpoint_) >= options_.checkpoint_interval_s;
  }

  // Under several ranks: every call of a hook below is collective (the
  // engine makes the same hook calls on every rank). Each rank says whether
  // it was asked to stop, rank 0 what it decided; all take the same answer.
  struct Agreement {
    bool stop = false;      // some rank was asked to stop
    bool decision = false;  // rank 0's answer
  };
  Agreement Agree(bool decision) {
    const std::string mine{static_cast<char>(stopping_.load() ? 1 : 0),
                           static_cast<char>(decision ? 1 : 0)};
    const std::vector<std::string> all = ranks_->AllGather(mine);
    Agreement agreed;
    for (const std::string& theirs : all)
      agreed.stop = agreed.stop || (!theirs.empty() && theirs[0]);
    agreed.decision = all.size() > 0 && all[0].size() > 1 && all[0][1];
    agreed_stop_ = agreed.stop;
    return agreed;
  }

  bool CancelledAcrossRanks() {
    bool cancel = false;
    if (ranks_->rank() == 0 && !stopping_ &&
        SecondsSince(last_cancel_poll_) >= options_.cancel_poll_interval_s) {
      last_cancel_poll_ = SteadyClock::now();
      cancel = reporter_.CancelRequested();
    }
    const Agreement agreed = Agree(cancel);
    if (agreed.stop) {
      if (checkpointed_for_stop_ || !in_stage_four_) {
        stopped_ = true;
        return true;
      }
      return false;
    }
    cancel_requested_ = agreed.decision;
    return cancel_requested_;
  }

  // Whether the run is stopping: under several ranks, as they last agreed.
  bool Stopping() const { return ranks_ ? agreed_stop_ : stopping_.load(); }

  RunReporter& reporter_;
  const ExecutionOptions& options_;
  const std::atomic<bool>& stopping_;
  std::int64_t reported_;
  std::vector<std::string> pending_;
  SteadyClock::time_point first_pending_;
  SteadyClock::time_point last_cancel_poll_ = SteadyClock::now();
  SteadyClock::time_point last_checkpoint_ = SteadyClock::now();
  bool cancel_requested_ = false;
  bool in_stage_four_ = false;
  bool checkpointed_for_stop_ = false;
  bool stopped_ = false;
  core::Communicator* ranks_;  // set when the job runs on several ranks
  bool agreed_stop_ = false;
};

}  // namespace

ExecutionOutcome ExecuteJob(const v1::JobSpec& spec, const std::string* checkpoint,
                            std::int64_t first_index, RunReporter& reporter,
                            const ExecutionOptions& options, const std::atomic<bool>& stopping) {
  ExecutionOutcome outcome;
  NullReporter silent;
  RunReporter& out = options.communicator && options.communicator->rank() != 0 ? silent : reporter;
  if (spec.has_gyratory()) {
    const core::GyratorySpec core_spec = FromProto(spec.gyratory());
    Run run(out, options, stopping, first_index);
    const core::GyratoryResult gyratory = core::RunGyratory(core_spec, run.Hooks(), checkpoint);
    run.Flush();
    std::optional<core::analysis::CompactionAnalysis> analysis;
    if (!gyratory.failure && gyratory.stop_reason != "cancelled") {
      analysis = core::analysis::AnalyzeCompaction(core_spec, gyratory);
    }
    *outcome.result.mutable_gyratory() = ToProto(gyratory, analysis ? &*analysis : nullptr);
    if (gyratory.failure) outcome.failure = gyratory.failure->message;
    outcome.stopped = run.stopped();
    outcome.cancelled = !outcome.stopped && gyratory.stop_reason == "cancelled";
  } else if (spec.has_free_scene()) {
    // Free scenes are verification runs: no samples or checkpoints, but
    // they cancel (and stop, to rerun from the start). Split over the
    // ranks, both hooks are collective: RunFreeScene polls `cancelled` at
    // the same simulated times on every rank (an agreement across ranks,
    // Run::Cancelled), and takes each snapshot from the gathered scene on
    // every rank, so every rank passes `on_snapshot` (the others' reporter
    // is silent: rank 0 reports).
    Run run(out, options, stopping, 0);
    const core::FreeSceneResult free = core::RunFreeScene(
        FromProto(spec.free_scene()), [&run] { return run.Cancelled(); },
        [&out](const core::Snapshot& snapshot) { out.Snapshot(snapshot); }, options.communicator);
    *outcome.result.mutable_free_scene() = ToProto(free);
    if (free.failure) outcome.failure = free.failure->message;
    outcome.stopped = run.stopped();
    outcome.cancelled = !outcome.stopped && free.cancelled;
  } else {
    throw std::runtime_error("the spec sets no scene");
  }
  return outcome;
}

}  // namespace gyrocomp::server::daemon
