// A fixed team of threads that run one function together and can meet at a
// barrier inside it: the engine's force pass with threads_per_job > 1.
// The caller's thread is member 0, so a team of one starts no thread.
#pragma once

#include <barrier>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace gyrocomp::core {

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
  void Sync() { barrier_.arrive_and_wait(); }

 private:
  void Worker(int member);

  int size_;
  std::barrier<> barrier_;
  std::mutex mutex_;
  std::condition_variable wake_;
  std::condition_variable done_;
  const std::function<void(int)>* work_ = nullptr;
  unsigned long generation_ = 0;
  int running_ = 0;
  bool stop_ = false;
  std::vector<std::thread> threads_;
};

}  // namespace gyrocomp::core
