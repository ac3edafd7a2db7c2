// The ranks of a job as threads of one process, for tests of the domain
// decomposition without MPI: the same Communicator semantics, in memory.
#pragma once

#include <functional>

#include "gyrocomp/core/communicator.h"

namespace gyrocomp::core {

// Runs body on `ranks` threads (the caller's thread is rank 0), each with
// its own Communicator of one group, and returns when all have ended. The
// first exception thrown by any rank is rethrown here; it also aborts the
// group, so the others throw from their next call instead of waiting for
// the failed rank. A rank that waits for a message from a rank whose body
// has already returned throws too (a mismatched exchange, not a hang).
void RunOnLocalRanks(int ranks, const std::function<void(Communicator& comm)>& body);

}  // namespace gyrocomp::core
