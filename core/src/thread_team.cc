#include "gyrocomp/core/thread_team.h"

#include <thread>

namespace gyrocomp::core {

namespace {

// How long a waiting member polls before it sleeps. A force pass of a few
// thousand particles takes a few hundred microseconds, and three team runs
// make one step: waking a sleeping thread costs tens of microseconds on a
// virtual machine, which at N = 1000 made two threads slower than one.
constexpr int kSpinIterations = 20000;

inline void CpuRelax() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#else
  std::this_thread::yield();
#endif
}

}  // namespace

ThreadTeam::ThreadTeam(int size) : size_(size < 1 ? 1 : size) {
  for (int m = 1; m < size_; ++m) threads_.emplace_back([this, m] { Worker(m); });
}

ThreadTeam::~ThreadTeam() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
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
  {
    std::lock_guard lock(mutex_);
    work_ = &work;
    running_.store(size_ - 1, std::memory_order_relaxed);
    generation_.fetch_add(1, std::memory_order_release);
  }
  wake_.notify_all();
  work(0);
  for (int spin = 0; spin < kSpinIterations; ++spin) {
    if (running_.load(std::memory_order_acquire) == 0) break;
    CpuRelax();
  }
  std::unique_lock lock(mutex_);
  done_.wait(lock, [this] { return running_.load(std::memory_order_acquire) == 0; });
  work_ = nullptr;
}

void ThreadTeam::Sync() {
  const unsigned long generation = barrier_generation_.load(std::memory_order_acquire);
  if (arrived_.fetch_add(1, std::memory_order_acq_rel) == size_ - 1) {
    arrived_.store(0, std::memory_order_relaxed);
    barrier_generation_.fetch_add(1, std::memory_order_release);
    return;
  }
  for (int spin = 0; barrier_generation_.load(std::memory_order_acquire) == generation; ++spin) {
    if (spin < kSpinIterations) {
      CpuRelax();
    } else {
      std::this_thread::yield();
    }
  }
}

void ThreadTeam::Worker(int member) {
  unsigned long seen = 0;
  for (;;) {
    // Poll for the next run a while, then sleep until it comes.
    for (int spin = 0; spin < kSpinIterations; ++spin) {
      if (generation_.load(std::memory_order_acquire) != seen) break;
      CpuRelax();
    }
    const std::function<void(int)>* work = nullptr;
    {
      std::unique_lock lock(mutex_);
      wake_.wait(lock, [&] { return generation_.load(std::memory_order_acquire) != seen; });
      if (stop_) return;
      seen = generation_.load(std::memory_order_relaxed);
      work = work_;
    }
    (*work)(member);
    bool last = false;
    {
      std::lock_guard lock(mutex_);
      last = running_.fetch_sub(1, std::memory_order_acq_rel) == 1;
    }
    if (last) done_.notify_one();
  }
}

}  // namespace gyrocomp::core
