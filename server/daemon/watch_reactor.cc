#include "daemon/watch_reactor.h"

#include <spdlog/spdlog.h>

#include <vector>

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
  spec_.ParseFromString(job.spec);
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
    *event->mutable_job() = JobToProto(snapshot_, store_);
    return true;
  }
  auto emit_sample = [&](const std::string& bytes) {
    v1::ProgressSample* sample = event->mutable_sample();
    sample->set_index(next_sample_);
    sample->mutable_sample()->ParseFromString(bytes);
    if (!have_first_sample_) {
      // fraction_done counts a solid-fraction target from phi at t = 0.
      if (next_sample_ == 0) {
        first_sample_ = sample->sample();
        have_first_sample_ = true;
      } else if (const std::vector<store::Bytes> first = store_.ReadSamples(job_id_, 0, 1);
                 !first.empty()) {
        have_first_sample_ = first_sample_.ParseFromString(first[0]);
      }
    }
    sample->set_fraction_done(
        FractionDoneAt(spec_, sample->sample(), first_sample_.solid_fraction()));
    ++next_sample_;
    return true;
  };

  // Behind: the batch already read from the store.
  if (!stored_.empty()) {
    std::string bytes = std::move(stored_.front());
    stored_.pop_front();
    return emit_sample(bytes);
  }
  // Caught up with a live run: the hub holds the next sample.
  if (std::optional<std::string> live = hub_.SampleOrSubscribe(job_id_, next_sample_, wakeup_)) {
    return emit_sample(*live);
  }
  // Subscribed: from here on, any event of the job wakes us, so reading the
  // store now cannot miss one.
  for (store::Bytes& bytes : store_.ReadSamples(job_id_, next_sample_, kStoreBatch)) {
    stored_.push_back(std::move(bytes));
  }
  if (!stored_.empty()) {
    std::string bytes = std::move(stored_.front());
    stored_.pop_front();
    return emit_sample(bytes);
  }
  const std::optional<store::Job> job = store_.GetJob(job_id_);
  if (!job) {
    FinishOnce(grpc::Status(grpc::StatusCode::NOT_FOUND, "job " + job_id_ + " was deleted"));
    return false;
  }
  if (job->state == last_state_ && !store::IsFinished(job->state)) return false;  // wait
  if (store::IsFinished(job->state) && job->samples_count > next_sample_) {
    // Flushed since the read above: send those first (the next Step reads them).
    for (store::Bytes& bytes : store_.ReadSamples(job_id_, next_sample_, kStoreBatch)) {
      stored_.push_back(std::move(bytes));
    }
    if (!stored_.empty()) {
      std::string bytes = std::move(stored_.front());
      stored_.pop_front();
      return emit_sample(bytes);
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
