// EventHub: the in-memory side of WatchJob. A running job publishes each
// sample here as it is taken (the store gets them in batches), so live
// watchers see it at once; watchers that fall behind, or join after the
// run, read the store. Watchers never block the runner: publishing appends
// to a vector and schedules wake-ups, which only mark the watcher and start
// its next write if none is in flight.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "store/records.h"

namespace gyrocomp::server::daemon {

// A wake-up that may outlive what it wakes: its owner disarms it before it
// goes away, and Wake after Disarm does nothing.
class Wakeup {
 public:
  explicit Wakeup(std::function<void()> wake) : wake_(std::move(wake)) {}
  void Wake();
  void Disarm();

 private:
  std::mutex mutex_;  // held while waking, so Disarm waits for a wake in progress
  std::function<void()> wake_;
};

class EventHub {
 public:
  // The sample at `index` if the job's live run holds it. Otherwise nullopt,
  // and `wakeup` is woken (once) at the job's next event: the caller then
  // reads the store, and waits for the wake-up if that has nothing new.
  // Registering before reading the store is what makes this race-free.
  std::optional<store::Sample> SampleOrSubscribe(const std::string& job_id, std::int64_t index,
                                               const std::shared_ptr<Wakeup>& wakeup);

  // The runner's side. Begin: a run starts, its next sample has index
  // `first_index`. Publish: one serialized v1::CompactionSample with the
  // fraction done its runner computed (progress_tracker.h). End: the
  // run's samples and final state are in the store; live samples are dropped.
  void Begin(const std::string& job_id, std::int64_t first_index);
  void Publish(const std::string& job_id, store::Sample sample);
  void End(const std::string& job_id);
  // A watcher of the job is done: drops the job's entry once no run is live
  // and no one waits on it, so finished jobs leave nothing behind.
  void Forget(const std::string& job_id);
  // Something about the job changed (cancel, delete) that watchers should re-read.
  void Notify(const std::string& job_id);

 private:
  struct Channel {
    bool live = false;
    std::int64_t first_index = 0;
    std::vector<store::Sample> samples;  // first_index, first_index + 1, ...
    std::vector<std::weak_ptr<Wakeup>> waiters;
  };
  // Takes the waiters out (under the lock) and wakes them after it is released.
  void WakeAll(std::unique_lock<std::mutex> lock, Channel& channel);

  std::mutex mutex_;
  std::map<std::string, Channel> channels_;
};

}  // namespace gyrocomp::server::daemon
