#include "gyrocomp/core/local_communicator.h"

#include <condition_variable>
#include <deque>
#include <exception>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>
#include <vector>

namespace gyrocomp::core {

namespace {

// What the ranks of one group share: a FIFO queue per ordered pair of ranks
// and channel. Point-to-point and collective messages travel on separate
// channels, as MPI keeps them apart, so a collective never matches an
// Exchange's message.
class Hub {
 public:
  enum Channel { kPointToPoint = 0, kCollective = 1 };

  explicit Hub(int size)
      : size_(size), queues_(static_cast<std::size_t>(2 * size * size)), ended_(size, false) {}

  int size() const { return size_; }

  void Send(Channel channel, int src, int dst, std::string bytes) {
    std::lock_guard lock(mutex_);
    ThrowIfAborted();
    Queue(channel, src, dst).push_back(std::move(bytes));
    arrived_.notify_all();
  }

  std::string Receive(Channel channel, int src, int dst) {
    std::unique_lock lock(mutex_);
    std::deque<std::string>& queue = Queue(channel, src, dst);
    arrived_.wait(lock, [&] { return aborted_ || !queue.empty() || ended_[src]; });
    ThrowIfAborted();
    if (queue.empty()) {
      throw std::runtime_error("local rank " + std::to_string(dst) +
                               " waits for a message from rank " + std::to_string(src) +
                               ", which has ended");
    }
    std::string bytes = std::move(queue.front());
    queue.pop_front();
    return bytes;
  }

  void CheckOpen() {
    std::lock_guard lock(mutex_);
    ThrowIfAborted();
  }

  // The first abort's reason wins; later ones change nothing.
  void AbortAll(const std::string& why) {
    std::lock_guard lock(mutex_);
    if (!aborted_) {
      aborted_ = true;
      why_ = why;
    }
    arrived_.notify_all();
  }

  void MarkEnded(int rank) {
    std::lock_guard lock(mutex_);
    ended_[rank] = true;
    arrived_.notify_all();
  }

 private:
  std::deque<std::string>& Queue(Channel channel, int src, int dst) {
    return queues_[static_cast<std::size_t>((channel * size_ + src) * size_ + dst)];
  }
  void ThrowIfAborted() const {
    if (aborted_) throw std::runtime_error(why_);
  }

  const int size_;
  std::mutex mutex_;
  std::condition_variable arrived_;
  std::vector<std::deque<std::string>> queues_;
  std::vector<bool> ended_;
  bool aborted_ = false;
  std::string why_;
};

class LocalCommunicator final : public Communicator {
 public:
  LocalCommunicator(Hub& hub, int rank) : hub_(hub), rank_(rank) {}

  int rank() const override { return rank_; }
  int size() const override { return hub_.size(); }

  std::vector<std::string> Exchange(const std::vector<std::pair<int, std::string>>& to,
                                    const std::vector<int>& from) override {
    hub_.CheckOpen();
    for (const auto& [dst, bytes] : to) hub_.Send(Hub::kPointToPoint, rank_, CheckRank(dst), bytes);
    std::vector<std::string> received;
    received.reserve(from.size());
    for (int src : from)
      received.push_back(hub_.Receive(Hub::kPointToPoint, CheckRank(src), rank_));
    return received;
  }

  std::vector<std::string> AllGather(const std::string& mine) override {
    hub_.CheckOpen();
    for (int q = 0; q < size(); ++q) hub_.Send(Hub::kCollective, rank_, q, mine);
    return ReceiveFromAll();
  }

  std::vector<std::string> AllToAll(const std::vector<std::string>& out) override {
    hub_.CheckOpen();
    if (static_cast<int>(out.size()) != size()) {
      throw std::invalid_argument("AllToAll: " + std::to_string(out.size()) + " messages for " +
                                  std::to_string(size()) + " ranks");
    }
    for (int q = 0; q < size(); ++q)
      hub_.Send(Hub::kCollective, rank_, q, out[static_cast<std::size_t>(q)]);
    return ReceiveFromAll();
  }

  [[noreturn]] void Abort(const std::string& why) override {
    hub_.AbortAll(why);
    throw std::runtime_error(why);
  }

 private:
  std::vector<std::string> ReceiveFromAll() {
    std::vector<std::string> received;
    received.reserve(static_cast<std::size_t>(size()));
    for (int q = 0; q < size(); ++q) received.push_back(hub_.Receive(Hub::kCollective, q, rank_));
    return received;
  }
  int CheckRank(int q) const {
    if (q < 0 || q >= size()) {
      throw std::out_of_range("rank " + std::to_string(q) + " outside 0.." +
                              std::to_string(size() - 1));
    }
    return q;
  }

  Hub& hub_;
  const int rank_;
};

}  // namespace

void RunOnLocalRanks(int ranks, const std::function<void(Communicator& comm)>& body) {
  if (ranks < 1) throw std::invalid_argument("RunOnLocalRanks: ranks must be at least 1");
  Hub hub(ranks);
  std::mutex first_mutex;
  std::exception_ptr first;
  auto run_rank = [&](int rank) {
    LocalCommunicator comm(hub, rank);
    try {
      body(comm);
    } catch (const std::exception& e) {
      {
        std::lock_guard lock(first_mutex);
        if (!first) first = std::current_exception();
      }
      hub.AbortAll(e.what());
    } catch (...) {
      {
        std::lock_guard lock(first_mutex);
        if (!first) first = std::current_exception();
      }
      hub.AbortAll("local rank " + std::to_string(rank) + " failed");
    }
    hub.MarkEnded(rank);
  };
  std::vector<std::thread> threads;
  threads.reserve(static_cast<std::size_t>(ranks - 1));
  try {
    for (int rank = 1; rank < ranks; ++rank) threads.emplace_back(run_rank, rank);
  } catch (...) {
    // No thread for a rank: the started ones must not wait for it.
    hub.AbortAll("RunOnLocalRanks: cannot start a thread per rank");
    for (std::thread& t : threads) t.join();
    throw;
  }
  run_rank(0);
  for (std::thread& t : threads) t.join();
  if (first) std::rethrow_exception(first);
}

}  // namespace gyrocomp::core
