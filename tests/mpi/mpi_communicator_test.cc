// The MPI Communicator under mpirun: the semantics every implementation
// shares (tests/core/communicator_checks.h), checked on every rank. A plain
// main, not GoogleTest: a failed check ends the whole job through Abort
// (its message on stderr), so no rank waits for a failed one, and only rank
// 0 prints. Modes:
//   mpi_communicator_test RANKS      the checks, on RANKS ranks
//   mpi_communicator_test --abort    rank 1 aborts while rank 0 waits for it
//   mpi_communicator_test --serial   no launcher: Launched() is false
#include "mpi_communicator.h"

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "communicator_checks.h"

namespace {

using gyrocomp::mpi::MpiCommunicator;
using gyrocomp::mpi::MpiSession;

int RunChecks(MpiCommunicator& comm, int expected_ranks) {
  namespace checks = gyrocomp::core::testing;
  try {
    checks::Require(
        comm.size() == expected_ranks, comm,
        "size " + std::to_string(comm.size()) + ", expected " + std::to_string(expected_ranks));
    checks::Require(MpiSession::Launched() && MpiSession::LaunchedSize() == expected_ranks, comm,
                    "the launcher's size is " + std::to_string(MpiSession::LaunchedSize()));
    checks::CheckAll(comm);
    // 1 MiB each way at once, past any eager limit: a blocking send would
    // deadlock here.
    checks::CheckExchangeAllPairs(comm, 1u << 20);
  } catch (const std::exception& e) {
    comm.Abort(std::string("check failed: ") + e.what());
  }
  // Every rank passed before rank 0 says so.
  comm.AllGather("");
  if (comm.rank() == 0)
    std::printf("mpi_communicator_test: all checks passed on %d ranks\n", comm.size());
  return 0;
}

void AbortFromRankOne(MpiCommunicator& comm) {
  if (comm.rank() == 1) comm.Abort("rank 1 aborts on purpose");
  comm.Exchange({}, {1});  // waits for rank 1, which never sends
  std::fprintf(stderr, "mpi_communicator_test: rank %d went on after the abort\n", comm.rank());
}

}  // namespace

int main(int argc, char** argv) {
  const std::string mode = argc > 1 ? argv[1] : "";
  if (mode == "--serial") {
    if (MpiSession::Launched()) {
      std::fprintf(stderr, "mpi_communicator_test: Launched() without a launcher\n");
      return 1;
    }
    std::printf("mpi_communicator_test: not launched, as expected\n");
    return 0;
  }
  MpiSession session(&argc, &argv);
  MpiCommunicator comm;
  if (mode == "--abort") {
    AbortFromRankOne(comm);
    return 1;
  }
  return RunChecks(comm, mode.empty() ? 2 : std::atoi(mode.c_str()));
}
