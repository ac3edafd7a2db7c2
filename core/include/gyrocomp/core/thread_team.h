// A fixed team of threads that run one function together and can meet at a
// barrier inside it: the engine's force pass with threads_per_job > 1.
// Waiting members poll briefly before they sleep, since a run is short.
// The caller's thread is member 0, so a team of one starts no thread.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

namespace gyrocomp::core {

// How long one member has waited, in total, ns: at the barrier, and for
// the run's others (member 0: for the workers to finish each run; a worker:
// from the end of one run to the start of the next, member 0's serial work
// in between included).
struct TeamWaits {
  std::int64_t barrier_ns = 0;
  std::int64_t run_ns = 0;
};

class ThreadTeam {
 public:
  explicit ThreadTeam(int size);
  ~ThreadTeam();
  ThreadTeam(const ThreadTeam&) = delete;
  ThreadTeam& operator=(const ThreadTeam&) = delete;

  int size() const { return size_; }
  // Runs work(member) on every member and returns when all are done.
  void Run(const std::function<void(int member)>& work);
  // Called by every member inside work: waits until all members arrive.
  // A counting barrier that polls (then yields): std::barrier sleeps in the
  // kernel, and its wake-up alone cost more than a small force pass.
  void Sync(int member);
  // Each member's waits so far (read between runs).
  std::vector<TeamWaits> waits() const;

 private:
  void Worker(int member);

  // A member's wait counters, each on its own cache line (written by the
  // member, read by the caller between runs).
  struct alignas(64) WaitCounters {
    std::atomic<std::int64_t> barrier_ns{0}, run_ns{0};
  };

  int size_;
  std::atomic<int> arrived_{0};                     // members at the barrier
  std::atomic<unsigned long> barrier_generation_{0};  // bumped by the last to arrive
  std::mutex mutex_;
  std::condition_variable wake_;
  std::condition_variable done_;
  // The current run's work, published before generation_ is bumped: a
  // polling worker reads both without the mutex, which only a sleeping one
  // (and its waker) takes.
  std::atomic<const std::function<void(int)>*> work_{nullptr};
  std::atomic<unsigned long> generation_{0};  // bumped (under mutex_) for each run
  std::atomic<int> running_{0};               // workers still in the current run
  std::atomic<bool> stop_{false};
  std::unique_ptr<WaitCounters[]> waits_;
  std::vector<std::thread> threads_;
};

}  // namespace gyrocomp::core
