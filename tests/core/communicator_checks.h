// The Communicator's semantics as checks any implementation must pass, on
// any number of ranks: the thread one (local_communicator_test.cc) and the
// MPI one under mpirun (tests/mpi/). Each throws std::runtime_error naming
// the rank and what differed; none uses GoogleTest, so an MPI main can run
// them too.
#pragma once

#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "gyrocomp/core/communicator.h"

namespace gyrocomp::core::testing {

inline void Require(bool ok, const Communicator& comm, const std::string& what) {
  if (!ok) throw std::runtime_error("rank " + std::to_string(comm.rank()) + ": " + what);
}

// A payload that says who sent it to whom, of a length that differs per
// pair (empty for some), with bytes that are not text.
inline std::string Payload(int src, int dst, int index, std::size_t extra = 0) {
  std::string bytes = std::to_string(src) + ">" + std::to_string(dst) + "#" + std::to_string(index);
  bytes.append(static_cast<std::size_t>(((src * 7 + dst * 3 + index) % 5 + 5) % 5) + extra, '\0');
  bytes.push_back(static_cast<char>(0xff));
  return bytes;
}

// Every rank sends to every rank (itself too) in one call and receives from
// all, in reverse rank order: both directions of every pair at once.
// `extra` bytes make the messages large (past MPI's eager limit).
inline void CheckExchangeAllPairs(Communicator& comm, std::size_t extra = 0) {
  std::vector<std::pair<int, std::string>> to;
  std::vector<int> from;
  for (int q = 0; q < comm.size(); ++q) to.emplace_back(q, Payload(comm.rank(), q, 0, extra));
  for (int q = comm.size() - 1; q >= 0; --q) from.push_back(q);
  std::vector<std::string> got = comm.Exchange(to, from);
  Require(got.size() == from.size(), comm,
          "Exchange returned " + std::to_string(got.size()) + " messages");
  for (std::size_t i = 0; i < from.size(); ++i) {
    Require(got[i] == Payload(from[i], comm.rank(), 0, extra), comm,
            "Exchange: wrong message from rank " + std::to_string(from[i]));
  }
}

// Several messages to the same rank in one call, and more in a second
// call, arrive in the order they were sent; a rank may send without
// receiving and receive without sending.
inline void CheckExchangeOrder(Communicator& comm) {
  const int n = comm.size();
  const int next = (comm.rank() + 1) % n;
  const int prev = (comm.rank() + n - 1) % n;
  constexpr int kCount = 5;
  for (int call = 0; call < 2; ++call) {
    std::vector<std::pair<int, std::string>> to;
    for (int i = 0; i < kCount; ++i)
      to.emplace_back(next, Payload(comm.rank(), next, call * kCount + i));
    std::vector<std::string> got = comm.Exchange(to, std::vector<int>(kCount, prev));
    Require(got.size() == kCount, comm,
            "Exchange returned " + std::to_string(got.size()) + " messages");
    for (int i = 0; i < kCount; ++i) {
      Require(got[static_cast<std::size_t>(i)] == Payload(prev, comm.rank(), call * kCount + i),
              comm,
              "Exchange: message " + std::to_string(i) + " of call " + std::to_string(call) +
                  " out of order");
    }
  }
  // One way only: rank 0 sends to the last rank, which receives; the others
  // take part with empty lists.
  const bool sender = comm.rank() == 0;
  const bool receiver = comm.rank() == n - 1;
  std::vector<std::pair<int, std::string>> to;
  if (sender) to.emplace_back(n - 1, "one way");
  std::vector<std::string> got =
      comm.Exchange(to, receiver ? std::vector<int>{0} : std::vector<int>{});
  Require(got.size() == (receiver ? 1u : 0u), comm, "one-way Exchange: wrong count");
  if (receiver) Require(got[0] == "one way", comm, "one-way Exchange: wrong message");
}

inline void CheckAllGather(Communicator& comm) {
  std::string mine = comm.rank() % 2 == 1 ? std::string() : Payload(comm.rank(), -1, 0);
  std::vector<std::string> all = comm.AllGather(mine);
  Require(static_cast<int>(all.size()) == comm.size(), comm, "AllGather: wrong count");
  for (int q = 0; q < comm.size(); ++q) {
    std::string expected = q % 2 == 1 ? std::string() : Payload(q, -1, 0);
    Require(all[static_cast<std::size_t>(q)] == expected, comm,
            "AllGather: wrong entry " + std::to_string(q));
  }
}

inline void CheckAllToAll(Communicator& comm) {
  std::vector<std::string> out;
  for (int q = 0; q < comm.size(); ++q) out.push_back(Payload(comm.rank(), q, 1));
  std::vector<std::string> got = comm.AllToAll(out);
  Require(static_cast<int>(got.size()) == comm.size(), comm, "AllToAll: wrong count");
  for (int q = 0; q < comm.size(); ++q) {
    Require(got[static_cast<std::size_t>(q)] == Payload(q, comm.rank(), 1), comm,
            "AllToAll: wrong message from rank " + std::to_string(q));
  }
}

// All of the above, twice over, interleaved: the calls keep matching.
inline void CheckAll(Communicator& comm) {
  for (int round = 0; round < 2; ++round) {
    CheckExchangeAllPairs(comm);
    CheckAllGather(comm);
    CheckExchangeOrder(comm);
    CheckAllToAll(comm);
  }
}

}  // namespace gyrocomp::core::testing
