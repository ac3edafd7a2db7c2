// WatchJob's server-streaming reactor (the route_guide callback example's
// habits): one write in flight, the next one started from OnWriteDone or a
// wake-up, never a blocking wait in a callback, clean-up in OnDone.
//
// Order of events: the job snapshot; then samples from `from_sample` on, each
// index once — from the store while behind, from the EventHub once caught
// up — and state changes as they happen; last, the final state, and the
// stream ends OK. Each sample's fraction done is the one its runner
// computed (progress_tracker.h): no spec is converted here, and a watcher
// woken by a live sample on the run's thread reads nothing from the store.
#pragma once

#include <grpcpp/grpcpp.h>

#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <string>

#include "daemon/event_hub.h"
#include "gyrocomp/v1/service.pb.h"
#include "store/job_store.h"

namespace gyrocomp::server::daemon {

class WatchReactor : public grpc::ServerWriteReactor<v1::JobEvent> {
 public:
  // `job` is the job as the handler found it (it exists).
  WatchReactor(store::JobStore& store, EventHub& hub, const store::Job& job,
               std::int64_t from_sample);

  void OnWriteDone(bool ok) override;
  void OnCancel() override;
  void OnDone() override;

 private:
  // Starts the next write if there is something to send, or waits for the
  // hub's wake-up. Caller holds mutex_.
  void Step();
  bool NextEvent(v1::JobEvent* event);  // false: nothing yet (subscribed)
  void Wake();
  void FinishOnce(const grpc::Status& status);

  store::JobStore& store_;
  EventHub& hub_;
  const std::string job_id_;
  std::shared_ptr<Wakeup> wakeup_;

  std::mutex mutex_;
  store::Job snapshot_;
  bool snapshot_sent_ = false;
  store::JobState last_state_;
  std::int64_t next_sample_;
  std::deque<store::Sample> stored_;  // a batch read from the store, from next_sample_
  v1::JobEvent event_;              // the write in flight
  bool writing_ = false;
  bool last_write_ = false;  // the write in flight carries the final state
  bool finished_ = false;
};

}  // namespace gyrocomp::server::daemon
