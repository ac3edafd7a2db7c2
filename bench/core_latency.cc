// How long a cache line takes to go from one core to another: two threads
// hand a counter back and forth, each waiting for the other's write. The
// two-thread figures depend on it (a team's members share force buffers and
// their blocks' edges every step), and a VM may place its two vCPUs on
// cores that share a cache one day and on cores that do not the next, so
// bench/run_targets.sh prints it beside them.
#include <atomic>
#include <chrono>
#include <cstdio>
#include <thread>

namespace {

alignas(64) std::atomic<long> counter{0};

// Waits for each odd value and answers with the next even one.
void Answer(long rounds) {
  for (long i = 0; i < rounds; ++i) {
    while (counter.load(std::memory_order_acquire) != 2 * i + 1) {
    }
    counter.store(2 * i + 2, std::memory_order_release);
  }
}

}  // namespace

int main() {
  constexpr long kRounds = 1'000'000;
  std::thread other(Answer, kRounds);
  const auto start = std::chrono::steady_clock::now();
  for (long i = 0; i < kRounds; ++i) {
    counter.store(2 * i + 1, std::memory_order_release);
    while (counter.load(std::memory_order_acquire) != 2 * i + 2) {
    }
  }
  const std::chrono::duration<double, std::nano> took = std::chrono::steady_clock::now() - start;
  other.join();
  const double round_trip = took.count() / kRounds;
  std::printf("core_to_core_ns=%.0f round_trip_ns=%.0f (one cache line, one way and back)\n",
              round_trip / 2, round_trip);
}
