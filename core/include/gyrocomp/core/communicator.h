// The ranks of a job split over processes (MPI) or, in tests, over threads
// of one process: the few exchanges the engine's domain decomposition
// needs, as byte strings (byte_stream.h writes and reads them). Core knows
// no MPI: mpi/mpi_communicator.h implements this with MPI, and
// local_communicator.h with threads. Every call is collective over the
// ranks it names; between any two ranks messages are matched in order.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace gyrocomp::core {

class Communicator {
 public:
  virtual ~Communicator() = default;

  virtual int rank() const = 0;
  virtual int size() const = 0;

  // Sends each (rank, bytes) of `to` and receives one message from each rank
  // of `from`, returned in the order of `from`. The sends do not wait for
  // the receives (no two ranks can deadlock sending to each other first).
  virtual std::vector<std::string> Exchange(const std::vector<std::pair<int, std::string>>& to,
                                            const std::vector<int>& from) = 0;
  // Every rank's bytes, in rank order, on every rank.
  virtual std::vector<std::string> AllGather(const std::string& mine) = 0;
  // out[q] goes to rank q (out has size() entries); returns what each rank
  // sent this one, in rank order.
  virtual std::vector<std::string> AllToAll(const std::vector<std::string>& out) = 0;
  // Ends the whole job from any rank that cannot go on (the others would
  // wait for it forever): MPI_Abort under MPI, an exception on every rank
  // here.
  [[noreturn]] virtual void Abort(const std::string& why) = 0;
};

}  // namespace gyrocomp::core
