#include "mpi_communicator.h"

#include <climits>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

namespace gyrocomp::mpi {

namespace {

constexpr int kExchangeTag = 1;

int PositiveInt(const char* name) {
  const char* value = std::getenv(name);
  if (value == nullptr || *value == '\0') return 0;
  char* end = nullptr;
  const long number = std::strtol(value, &end, 10);
  return *end == '\0' && number > 0 && number < INT_MAX ? static_cast<int>(number) : 0;
}

// The launcher's process count from the variable it sets: Open MPI's
// mpirun, PMI launchers (MPICH's, srun --mpi=pmi2), srun --mpi=pmix (its
// step's size, trusted only beside PMIx's rank: srun alone starts
// independent tasks). 0 when none is set.
int SizeFromEnvironment() {
  if (const int size = PositiveInt("OMPI_COMM_WORLD_SIZE")) return size;
  if (const int size = PositiveInt("PMI_SIZE")) return size;
  if (std::getenv("PMIX_RANK") != nullptr) return PositiveInt("SLURM_STEP_NUM_TASKS");
  return 0;
}

}  // namespace

MpiSession::MpiSession(int* argc, char*** argv) {
  int initialized = 0;
  MPI_Initialized(&initialized);
  if (initialized) return;
  int provided = MPI_THREAD_SINGLE;
  if (MPI_Init_thread(argc, argv, MPI_THREAD_SERIALIZED, &provided) != MPI_SUCCESS) {
    throw std::runtime_error("MPI_Init_thread failed");
  }
  owns_ = true;
  if (provided < MPI_THREAD_FUNNELED) {
    MPI_Finalize();
    owns_ = false;
    throw std::runtime_error(
        "this MPI does not support threads (MPI_THREAD_FUNNELED), and the engine runs some");
  }
}

MpiSession::~MpiSession() {
  int finalized = 0;
  MPI_Finalized(&finalized);
  if (owns_ && !finalized) MPI_Finalize();
}

int MpiSession::LaunchedSize() { return SizeFromEnvironment(); }

int MpiSession::size() const {
  int size = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  return size;
}

MpiCommunicator::MpiCommunicator() {
  MPI_Comm_dup(MPI_COMM_WORLD, &comm_);
  MPI_Comm_rank(comm_, &rank_);
  MPI_Comm_size(comm_, &size_);
}

MpiCommunicator::~MpiCommunicator() {
  int finalized = 0;
  MPI_Finalized(&finalized);
  if (finalized) return;
  // Every send is received by the end of a job (the ranks end together).
  for (PendingSend& send : pending_) MPI_Wait(&send.request, MPI_STATUS_IGNORE);
  if (comm_ != MPI_COMM_NULL) MPI_Comm_free(&comm_);
}

// MPI counts are ints: a message of 2 GiB or more ends the job rather than
// being cut short (the engine's messages are far smaller).
int MpiCommunicator::CheckedCount(std::size_t bytes, const char* what) {
  if (bytes > static_cast<std::size_t>(INT_MAX)) {
    Abort(std::string(what) + ": " + std::to_string(bytes) + " bytes, over MPI's 2 GiB count");
  }
  return static_cast<int>(bytes);
}

void MpiCommunicator::CheckRank(int q, const char* what) {
  if (q < 0 || q >= size_) {
    Abort(std::string(what) + ": rank " + std::to_string(q) + " outside 0.." +
          std::to_string(size_ - 1));
  }
}

// All sends are posted first and waited for last, so two ranks sending to
// each other cannot block; each receive takes the next message from its
// rank (matched probe: its size, then the message itself).
std::vector<std::string> MpiCommunicator::Exchange(
    const std::vector<std::pair<int, std::string>>& to, const std::vector<int>& from) {
  // The sends are left pending with their own copy of the bytes: a caller
  // may send, work, then receive, and a large message waits for its
  // receiver (two ranks that both sent first would wait for each other).
  ReapSends();
  for (const auto& [dst, bytes] : to) {
    CheckRank(dst, "Exchange");
    PendingSend& send = pending_.emplace_back();
    send.bytes = bytes;
    MPI_Isend(send.bytes.data(), CheckedCount(send.bytes.size(), "Exchange"), MPI_BYTE, dst,
              kExchangeTag, comm_, &send.request);
  }
  std::vector<std::string> received;
  received.reserve(from.size());
  for (int src : from) {
    CheckRank(src, "Exchange");
    MPI_Message message = MPI_MESSAGE_NULL;
    MPI_Status status;
    MPI_Mprobe(src, kExchangeTag, comm_, &message, &status);
    int count = 0;
    MPI_Get_count(&status, MPI_BYTE, &count);
    std::string bytes(static_cast<std::size_t>(count), '\0');
    MPI_Mrecv(bytes.data(), count, MPI_BYTE, &message, MPI_STATUS_IGNORE);
    received.push_back(std::move(bytes));
  }
  ReapSends();
  return received;
}

void MpiCommunicator::ReapSends() {
  for (auto it = pending_.begin(); it != pending_.end();) {
    int done = 0;
    MPI_Test(&it->request, &done, MPI_STATUS_IGNORE);
    it = done ? pending_.erase(it) : std::next(it);
  }
}

namespace {

// Cuts `buffer` into size() strings of `counts` bytes at `offsets`.
std::vector<std::string> Split(const std::string& buffer, const std::vector<int>& counts,
                               const std::vector<int>& offsets) {
  std::vector<std::string> parts;
  parts.reserve(counts.size());
  for (std::size_t q = 0; q < counts.size(); ++q) {
    parts.push_back(
        buffer.substr(static_cast<std::size_t>(offsets[q]), static_cast<std::size_t>(counts[q])));
  }
  return parts;
}

}  // namespace

std::vector<std::string> MpiCommunicator::AllGather(const std::string& mine) {
  const int count = CheckedCount(mine.size(), "AllGather");
  std::vector<int> counts(static_cast<std::size_t>(size_));
  MPI_Allgather(&count, 1, MPI_INT, counts.data(), 1, MPI_INT, comm_);
  std::vector<int> offsets(counts.size());
  std::size_t total = 0;
  for (std::size_t q = 0; q < counts.size(); ++q) {
    offsets[q] = CheckedCount(total, "AllGather");
    total += static_cast<std::size_t>(counts[q]);
  }
  CheckedCount(total, "AllGather");
  std::string buffer(total, '\0');
  MPI_Allgatherv(mine.data(), count, MPI_BYTE, buffer.data(), counts.data(), offsets.data(),
                 MPI_BYTE, comm_);
  return Split(buffer, counts, offsets);
}

std::vector<std::string> MpiCommunicator::AllToAll(const std::vector<std::string>& out) {
  if (static_cast<int>(out.size()) != size_) {
    Abort("AllToAll: " + std::to_string(out.size()) + " messages for " + std::to_string(size_) +
          " ranks");
  }
  std::vector<int> send_counts(out.size());
  std::vector<int> send_offsets(out.size());
  std::string send;
  for (std::size_t q = 0; q < out.size(); ++q) {
    send_counts[q] = CheckedCount(out[q].size(), "AllToAll");
    send_offsets[q] = CheckedCount(send.size(), "AllToAll");
    send += out[q];
  }
  CheckedCount(send.size(), "AllToAll");
  std::vector<int> receive_counts(out.size());
  MPI_Alltoall(send_counts.data(), 1, MPI_INT, receive_counts.data(), 1, MPI_INT, comm_);
  std::vector<int> receive_offsets(out.size());
  std::size_t total = 0;
  for (std::size_t q = 0; q < out.size(); ++q) {
    receive_offsets[q] = CheckedCount(total, "AllToAll");
    total += static_cast<std::size_t>(receive_counts[q]);
  }
  CheckedCount(total, "AllToAll");
  std::string buffer(total, '\0');
  MPI_Alltoallv(send.data(), send_counts.data(), send_offsets.data(), MPI_BYTE, buffer.data(),
                receive_counts.data(), receive_offsets.data(), MPI_BYTE, comm_);
  return Split(buffer, receive_counts, receive_offsets);
}

void MpiCommunicator::Abort(const std::string& why) {
  std::fprintf(stderr, "gyrocomp: rank %d of %d ends the job: %s\n", rank_, size_, why.c_str());
  std::fflush(stderr);
  MPI_Abort(comm_ == MPI_COMM_NULL ? MPI_COMM_WORLD : comm_, 1);
  std::abort();  // MPI_Abort does not return; this tells the compiler so
}

}  // namespace gyrocomp::mpi
