// The in-process Communicator (ranks as threads): the semantics every
// implementation shares (communicator_checks.h), and that no rank hangs
// when another aborts, fails or ends early.
#include "gyrocomp/core/local_communicator.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <future>
#include <stdexcept>
#include <string>
#include <thread>

#include "communicator_checks.h"

namespace gyrocomp::core::testing {
namespace {

// Runs fn on a thread and fails the test, ending the process, if it has not
// returned in 20 s: a hang fails fast instead of at ctest's timeout.
void Bounded(const std::function<void()>& fn) {
  std::packaged_task<void()> task(fn);
  std::future<void> done = task.get_future();
  std::thread runner(std::move(task));
  if (done.wait_for(std::chrono::seconds(20)) != std::future_status::ready) {
    ADD_FAILURE() << "a rank hung";
    std::_Exit(1);
  }
  runner.join();
  done.get();
}

TEST(LocalCommunicator, SemanticsOnOneToFourRanks) {
  for (int ranks = 1; ranks <= 4; ++ranks) {
    SCOPED_TRACE(ranks);
    std::atomic<int> seen{0};
    Bounded([&] {
      RunOnLocalRanks(ranks, [&](Communicator& comm) {
        EXPECT_EQ(comm.size(), ranks);
        seen.fetch_or(1 << comm.rank());
        CheckAll(comm);
      });
    });
    EXPECT_EQ(seen.load(), (1 << ranks) - 1);  // each rank once
  }
}

TEST(LocalCommunicator, LargeMessagesBothWaysAtOnce) {
  Bounded([] {
    RunOnLocalRanks(2, [](Communicator& comm) { CheckExchangeAllPairs(comm, 1u << 20); });
  });
}

TEST(LocalCommunicator, AbortMakesTheWaitingRanksThrow) {
  std::atomic<int> threw{0};
  try {
    Bounded([&] {
      RunOnLocalRanks(3, [&](Communicator& comm) {
        if (comm.rank() == 1) comm.Abort("rank 1 gives up");
        try {
          // Ranks 0 and 2 wait for rank 1, in a collective and an exchange.
          if (comm.rank() == 0) comm.AllGather("x");
          if (comm.rank() == 2) comm.Exchange({}, {1});
        } catch (const std::runtime_error& e) {
          EXPECT_STREQ(e.what(), "rank 1 gives up");
          ++threw;
          throw;
        }
      });
    });
    FAIL() << "RunOnLocalRanks returned";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "rank 1 gives up");
  }
  EXPECT_EQ(threw.load(), 2);
}

TEST(LocalCommunicator, AbortReachesTheNextCall) {
  std::atomic<bool> aborted{false};
  EXPECT_THROW(Bounded([&] {
                 RunOnLocalRanks(2, [&](Communicator& comm) {
                   if (comm.rank() == 0) {
                     aborted = true;
                     comm.Abort("stop");
                   }
                   while (!aborted) std::this_thread::yield();
                   EXPECT_THROW(comm.AllToAll({"a", "b"}), std::runtime_error);
                   EXPECT_THROW(comm.Exchange({{0, "late"}}, {}), std::runtime_error);
                 });
               }),
               std::runtime_error);
}

TEST(LocalCommunicator, ARanksExceptionPropagatesAndFreesTheOthers) {
  std::atomic<bool> other_threw{false};
  try {
    Bounded([&] {
      RunOnLocalRanks(2, [&](Communicator& comm) {
        if (comm.rank() == 1) throw std::logic_error("bad rank 1");
        try {
          comm.Exchange({{1, "hello"}}, {1});
        } catch (const std::runtime_error& e) {
          other_threw = true;
          EXPECT_STREQ(e.what(), "bad rank 1");
        }
      });
    });
    FAIL() << "RunOnLocalRanks returned";
  } catch (const std::logic_error& e) {  // the first exception, its type kept
    EXPECT_STREQ(e.what(), "bad rank 1");
  }
  EXPECT_TRUE(other_threw);
}

TEST(LocalCommunicator, WaitingForARankThatEndedThrows) {
  EXPECT_THROW(Bounded([] {
                 RunOnLocalRanks(2, [](Communicator& comm) {
                   if (comm.rank() == 0) comm.Exchange({}, {1});  // rank 1 never sends
                 });
               }),
               std::runtime_error);
}

TEST(LocalCommunicator, RejectsBadArguments) {
  EXPECT_THROW(RunOnLocalRanks(0, [](Communicator&) {}), std::invalid_argument);
  EXPECT_THROW(RunOnLocalRanks(2,
                               [](Communicator& comm) {
                                 comm.Exchange({{2, "x"}}, {});
                               }),
               std::out_of_range);
  EXPECT_THROW(RunOnLocalRanks(2, [](Communicator& comm) { comm.AllToAll({"only one"}); }),
               std::invalid_argument);
}

}  // namespace
}  // namespace gyrocomp::core::testing
