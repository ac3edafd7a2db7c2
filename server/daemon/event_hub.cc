#include "daemon/event_hub.h"

#include <utility>

namespace gyrocomp::server::daemon {

void Wakeup::Wake() {
  std::lock_guard lock(mutex_);
  if (wake_) wake_();
}

void Wakeup::Disarm() {
  std::lock_guard lock(mutex_);
  wake_ = nullptr;
}

std::optional<store::Sample> EventHub::SampleOrSubscribe(const std::string& job_id,
                                                         std::int64_t index,
                                                         const std::shared_ptr<Wakeup>& wakeup) {
  std::lock_guard lock(mutex_);
  Channel& channel = channels_[job_id];
  if (channel.live && index >= channel.first_index) {
    const std::int64_t offset = index - channel.first_index;
    if (offset < static_cast<std::int64_t>(channel.samples.size())) {
      return channel.samples[static_cast<std::size_t>(offset)];
    }
  }
  channel.waiters.push_back(wakeup);
  return std::nullopt;
}

void EventHub::WakeAll(std::unique_lock<std::mutex> lock, Channel& channel) {
  std::vector<std::weak_ptr<Wakeup>> waiters;
  waiters.swap(channel.waiters);
  lock.unlock();
  // Outside the lock: a wake-up may call SampleOrSubscribe at once.
  for (const std::weak_ptr<Wakeup>& weak : waiters) {
    if (std::shared_ptr<Wakeup> wakeup = weak.lock()) wakeup->Wake();
  }
}

void EventHub::Begin(const std::string& job_id, std::int64_t first_index) {
  std::unique_lock lock(mutex_);
  Channel& channel = channels_[job_id];
  channel.live = true;
  channel.first_index = first_index;
  channel.samples.clear();
  WakeAll(std::move(lock), channel);
}

void EventHub::Publish(const std::string& job_id, store::Sample sample) {
  std::unique_lock lock(mutex_);
  Channel& channel = channels_[job_id];
  channel.samples.push_back(std::move(sample));
  WakeAll(std::move(lock), channel);
}

void EventHub::End(const std::string& job_id) {
  std::unique_lock lock(mutex_);
  auto it = channels_.find(job_id);
  if (it == channels_.end()) return;
  std::vector<std::weak_ptr<Wakeup>> waiters;
  waiters.swap(it->second.waiters);
  channels_.erase(it);
  lock.unlock();
  for (const std::weak_ptr<Wakeup>& weak : waiters) {
    if (std::shared_ptr<Wakeup> wakeup = weak.lock()) wakeup->Wake();
  }
}

void EventHub::Forget(const std::string& job_id) {
  std::lock_guard lock(mutex_);
  auto it = channels_.find(job_id);
  if (it == channels_.end() || it->second.live) return;
  std::erase_if(it->second.waiters, [](const std::weak_ptr<Wakeup>& w) { return w.expired(); });
  if (it->second.waiters.empty()) channels_.erase(it);
}

void EventHub::Notify(const std::string& job_id) {
  std::unique_lock lock(mutex_);
  auto it = channels_.find(job_id);
  if (it == channels_.end()) return;
  WakeAll(std::move(lock), it->second);
}

}  // namespace gyrocomp::server::daemon
