#include "gyrocomp/core/thread_team.h"

#include <chrono>
#include <thread>

namespace gyrocomp::core {

namespace {

// How long a waiting member polls before it sleeps. A force pass of a few
// thousand particles takes a few hundred microseconds, and three team runs
// make one step: waking a sleeping thread costs tens of microseconds on a
// virtual machine, which at N = 1000 made two threads slower than one.
constexpr int kSpinIterations = 20000;

// A monotonic clock in ns for the wait counters (a vDSO call, tens of ns:
// a few a step against a step of a hundred microseconds or more).
inline std::int64_t NowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

inline void CpuRelax() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#else
  std::this_thread::yield();
#endif
}

}  // namespace

ThreadTeam::ThreadTeam(int size)
    : size_(size < 1 ? 1 : size), waits_(std::make_unique<WaitCounters[]>(size_)) {
  for (int m = 1; m < size_; ++m) threads_.emplace_back([this, m] { Worker(m); });
}

ThreadTeam::~ThreadTeam() {
  {
    std::lock_guard lock(mutex_);
    stop_.store(true, std::memory_order_relaxed);
    generation_.fetch_add(1, std::memory_order_release);
  }
  wake_.notify_all();
  for (std::thread& t : threads_) t.join();
}

void ThreadTeam::Run(const std::function<void(int)>& work) {
  if (size_ == 1) {
    work(0);
    return;
  }
  work_.store(&work, std::memory_order_relaxed);
  running_.store(size_ - 1, std::memory_order_relaxed);
  {
    // Under the mutex for a worker about to sleep: it checks the
    // generation under it, so the wake-up cannot slip in between.
    std::lock_guard lock(mutex_);
    generation_.fetch_add(1, std::memory_order_release);
  }
  wake_.notify_all();
  work(0);
  const std::int64_t start = NowNs();
  bool done = false;
  for (int spin = 0; spin < kSpinIterations && !done; ++spin) {
    done = running_.load(std::memory_order_acquire) == 0;
    if (!done) CpuRelax();
  }
  if (!done) {
    std::unique_lock lock(mutex_);
    done_.wait(lock, [this] { return running_.load(std::memory_order_acquire) == 0; });
  }
  waits_[0].run_ns.fetch_add(NowNs() - start, std::memory_order_relaxed);
}

void ThreadTeam::Sync(int member) {
  const unsigned long generation = barrier_generation_.load(std::memory_order_acquire);
  if (arrived_.fetch_add(1, std::memory_order_acq_rel) == size_ - 1) {
    arrived_.store(0, std::memory_order_relaxed);
    barrier_generation_.fetch_add(1, std::memory_order_release);
    return;
  }
  const std::int64_t start = NowNs();
  for (int spin = 0; barrier_generation_.load(std::memory_order_acquire) == generation; ++spin) {
    if (spin < kSpinIterations) {
      CpuRelax();
    } else {
      std::this_thread::yield();
    }
  }
  waits_[member].barrier_ns.fetch_add(NowNs() - start, std::memory_order_relaxed);
}

std::vector<TeamWaits> ThreadTeam::waits() const {
  std::vector<TeamWaits> out(static_cast<std::size_t>(size_));
  for (int m = 0; m < size_; ++m) {
    out[static_cast<std::size_t>(m)] = {waits_[m].barrier_ns.load(std::memory_order_relaxed),
                                        waits_[m].run_ns.load(std::memory_order_relaxed)};
  }
  return out;
}

void ThreadTeam::Worker(int member) {
  unsigned long seen = 0;
  std::int64_t idle_since = -1;  // the end of this member's last run
  for (;;) {
    // Poll for the next run a while (without the mutex: taking it while
    // the caller still held it cost a sleep and a wake-up in the kernel),
    // then sleep until it comes.
    bool started = false;
    for (int spin = 0; spin < kSpinIterations && !started; ++spin) {
      started = generation_.load(std::memory_order_acquire) != seen;
      if (!started) CpuRelax();
    }
    if (!started) {
      std::unique_lock lock(mutex_);
      wake_.wait(lock, [&] { return generation_.load(std::memory_order_acquire) != seen; });
    }
    seen = generation_.load(std::memory_order_acquire);
    if (stop_.load(std::memory_order_relaxed)) return;
    if (idle_since >= 0) {
      waits_[member].run_ns.fetch_add(NowNs() - idle_since, std::memory_order_relaxed);
    }
    (*work_.load(std::memory_order_relaxed))(member);
    idle_since = NowNs();
    if (running_.fetch_sub(1, std::memory_order_acq_rel) == 1) {
      // The caller may be asleep on done_: it checks running_ under the
      // mutex, so notify holding it.
      std::lock_guard lock(mutex_);
      done_.notify_one();
    }
  }
}

}  // namespace gyrocomp::core
