// The ranks of a job as MPI processes: the engine's Communicator
// (core/include/gyrocomp/core/communicator.h) over MPI, and the MPI
// session a program opens once. Only programs built with GYROCOMP_MPI link
// this; core knows nothing of it.
#pragma once

#include <mpi.h>

#include <list>
#include <string>
#include <utility>
#include <vector>

#include "gyrocomp/core/communicator.h"

namespace gyrocomp::mpi {

// MPI_Init_thread on construction, MPI_Finalize on destruction (unless MPI
// was initialised already, by someone else who then finalises it). It asks
// for MPI_THREAD_SERIALIZED (calls from any thread, one at a time) and
// accepts FUNNELED (calls from the main thread only), which is all a
// program needs whose engine calls the communicator from the main thread.
class MpiSession {
 public:
  MpiSession(int* argc, char*** argv);
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;

  // The number of processes the launcher (mpirun, mpiexec, srun) started,
  // read from its environment before MPI is initialised; 0 when none did.
  static int LaunchedSize();
  // Whether this process is one of several started by a launcher: only then
  // is MPI worth initialising (a plain run, or mpirun -np 1, stays serial).
  static bool Launched() { return LaunchedSize() > 1; }

  // MPI_COMM_WORLD's size, as MPI sees it.
  int size() const;

 private:
  bool owns_ = false;
};

// A Communicator over its own duplicate of MPI_COMM_WORLD, so its messages
// never match anyone else's. Destroy it before the MpiSession.
class MpiCommunicator final : public core::Communicator {
 public:
  MpiCommunicator();
  ~MpiCommunicator() override;
  MpiCommunicator(const MpiCommunicator&) = delete;
  MpiCommunicator& operator=(const MpiCommunicator&) = delete;

  int rank() const override { return rank_; }
  int size() const override { return size_; }

  std::vector<std::string> Exchange(const std::vector<std::pair<int, std::string>>& to,
                                    const std::vector<int>& from) override;
  std::vector<std::string> AllGather(const std::string& mine) override;
  std::vector<std::string> AllToAll(const std::vector<std::string>& out) override;
  // Prints why on stderr (C stdio: a program may have silenced std::cerr on
  // this rank) and ends every rank with MPI_Abort(comm, 1).
  [[noreturn]] void Abort(const std::string& why) override;

 private:
  int CheckedCount(std::size_t bytes, const char* what);
  void CheckRank(int q, const char* what);

  // Drops the sends that have completed.
  void ReapSends();

  struct PendingSend {
    std::string bytes;
    MPI_Request request = MPI_REQUEST_NULL;
  };
  std::list<PendingSend> pending_;  // sends not known to be complete, oldest first
  MPI_Comm comm_ = MPI_COMM_NULL;
  int rank_ = 0;
  int size_ = 1;
};

}  // namespace gyrocomp::mpi
