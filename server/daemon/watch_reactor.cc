#include "daemon/watch_reactor.h"

#include <spdlog/spdlog.h>


#include "daemon/job_proto.h"

namespace gyrocomp::server::daemon {

namespace {

// Samples per store read while a watcher catches up.
constexpr std::int64_t kStoreBatch = 256;

}  // namespace

WatchReactor::WatchReactor(store::JobStore& store, EventHub& hub, const store::Job& job,
                           std::int64_t from_sample)
    : store_(store),
      hub_(hub),
      job_id_(job.id),
      snapshot_(job),
      last_state_(job.state),
      next_sample_(from_sample) {
  wakeup_ = std::make_shared<Wakeup>([this] { Wake(); });
  std::lock_guard lock(mutex_);
  Step();
}

void WatchReactor::Wake() {
  std::lock_guard lock(mutex_);
  if (!writing_ && !finished_) Step();
}

void WatchReactor::OnWriteDone(bool ok) {
  std::lock_guard lock(mutex_);
  writing_ = false;
  if (!ok) {
    FinishOnce(grpc::Status(grpc::StatusCode::CANCELLED, "the watcher went away"));
    return;
  }
  if (last_write_) {
    FinishOnce(grpc::Status::OK);
    return;
  }
  Step();
}

void WatchReactor::OnCancel() {
  std::lock_guard lock(mutex_);
  // With a write in flight, its OnWriteDone(false) finishes the call.
  if (!writing_) FinishOnce(grpc::Status::CANCELLED);
}

void WatchReactor::OnDone() {
  // No wake-up may reach this object after it is gone.
  wakeup_->Disarm();
  hub_.Forget(job_id_);
  // Finish may have been called by a thread that still holds the mutex (a
  // wake-up or OnWriteDone); wait for it to let go before going away.
  { std::lock_guard lock(mutex_); }
  delete this;
}

void WatchReactor::FinishOnce(const grpc::Status& status) {
  if (finished_) return;
  finished_ = true;
  Finish(status);
}

void WatchReactor::Step() {
  if (writing_ || finished_) return;
  try {
    event_.Clear();
    if (!NextEvent(&event_)) return;
  } catch (const std::exception& e) {
    spdlog::error("job {}: watch failed: {}", job_id_, e.what());
    FinishOnce(grpc::Status(grpc::StatusCode::INTERNAL, e.what()));
    return;
  }
  writing_ = true;
  StartWrite(&event_);
}

bool WatchReactor::NextEvent(v1::JobEvent* event) {
  if (!snapshot_sent_) {
    snapshot_sent_ = true;
    *event->mutable_job() = JobToProto(snapshot_);
    return true;
  }
  // The fraction done comes with the sample, computed once by its runner
  // (progress_tracker.h): nothing to read or convert here.
  auto emit_sample = [&](const store::Sample& stored) {
    v1::ProgressSample* sample = event->mutable_sample();
    sample->set_index(next_sample_);
    sample->mutable_sample()->ParseFromString(stored.data);
    sample->set_fraction_done(stored.fraction_done.value_or(0.0));
    ++next_sample_;
    return true;
  };

  // Behind: the batch already read from the store.
  if (!stored_.empty()) {
    store::Sample next = std::move(stored_.front());
    stored_.pop_front();
    return emit_sample(next);
  }
  // Caught up with a live run: the hub holds the next sample.
  if (std::optional<store::Sample> live = hub_.SampleOrSubscribe(job_id_, next_sample_, wakeup_)) {
    return emit_sample(*live);
  }
  // Subscribed: from here on, any event of the job wakes us, so reading the
  // store now cannot miss one.
  for (store::Sample& sample : store_.ReadSamplesWithProgress(job_id_, next_sample_, kStoreBatch)) {
    stored_.push_back(std::move(sample));
  }
  if (!stored_.empty()) {
    store::Sample next = std::move(stored_.front());
    stored_.pop_front();
    return emit_sample(next);
  }
  const std::optional<store::Job> job = store_.GetJob(job_id_);
  if (!job) {
    FinishOnce(grpc::Status(grpc::StatusCode::NOT_FOUND, "job " + job_id_ + " was deleted"));
    return false;
  }
  if (job->state == last_state_ && !store::IsFinished(job->state)) return false;  // wait
  if (store::IsFinished(job->state) && job->samples_count > next_sample_) {
    // Flushed since the read above: send those first (the next Step reads them).
    for (store::Sample& sample :
         store_.ReadSamplesWithProgress(job_id_, next_sample_, kStoreBatch)) {
      stored_.push_back(std::move(sample));
    }
    if (!stored_.empty()) {
      store::Sample next = std::move(stored_.front());
      stored_.pop_front();
      return emit_sample(next);
    }
  }
  last_state_ = job->state;
  v1::StateChange* change = event->mutable_state_change();
  change->set_state(StateToProto(job->state));
  change->set_failure_reason(job->failure_reason);
  if (store::IsFinished(job->state)) {
    if (job->finished_ms) SetTimestamp(*job->finished_ms, change->mutable_time());
    last_write_ = true;
  } else if (job->started_ms) {
    SetTimestamp(*job->started_ms, change->mutable_time());
  }
  return true;
}

}  // namespace gyrocomp::server::daemon
