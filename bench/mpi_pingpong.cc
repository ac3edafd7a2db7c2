// mpi_pingpong: the MPI figures the scaling model (bench/scaling_model.py)
// takes, measured between ranks 0 and 1 of `mpirun -np 2` (more ranks are
// allowed; the point-to-point figures are always 0 <-> 1, the collectives
// run over all ranks):
//   latency_us        half the round trip of an 8-byte message
//   bandwidth_GBps    one-way throughput of a 256 KiB message (half round trip; the size of a ghost layer's message at 10^5-10^6 spheres)
//   allreduce_us      an MPI_Allreduce of one int with MPI_LOR (the global OR)
//   bcast_us          an MPI_Bcast of 8 doubles from rank 0
// Prints one line of key=value tokens on rank 0, e.g.
//   pingpong ranks=2 latency_us=0.45 bandwidth_GBps=6.1 allreduce_us=0.7 bcast_us=0.5
//
// Build: mpicxx -O2 -o mpi_pingpong bench/mpi_pingpong.cc (bench/run_ranks.sh does it).
// usage: mpirun -np 2 mpi_pingpong [ITERATIONS] [LARGE_BYTES]
#include <mpi.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <vector>

namespace {

// Median of `reps` timings of `iters` round trips of `bytes` between ranks 0
// and 1, returned as seconds per one-way trip (half a round trip).
double HalfRoundTrip(int rank, int bytes, int iters, int reps) {
  std::vector<char> buf(static_cast<std::size_t>(std::max(bytes, 1)));
  std::vector<double> t;
  for (int r = 0; r < reps; ++r) {
    MPI_Barrier(MPI_COMM_WORLD);
    const double t0 = MPI_Wtime();
    for (int i = 0; i < iters; ++i) {
      if (rank == 0) {
        MPI_Send(buf.data(), bytes, MPI_CHAR, 1, 7, MPI_COMM_WORLD);
        MPI_Recv(buf.data(), bytes, MPI_CHAR, 1, 7, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
      } else if (rank == 1) {
        MPI_Recv(buf.data(), bytes, MPI_CHAR, 0, 7, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
        MPI_Send(buf.data(), bytes, MPI_CHAR, 0, 7, MPI_COMM_WORLD);
      }
    }
    t.push_back((MPI_Wtime() - t0) / (2.0 * iters));
  }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

template <typename F>
double PerCall(F&& call, int iters, int reps) {
  std::vector<double> t;
  for (int r = 0; r < reps; ++r) {
    MPI_Barrier(MPI_COMM_WORLD);
    const double t0 = MPI_Wtime();
    for (int i = 0; i < iters; ++i) call();
    double dt = (MPI_Wtime() - t0) / iters;
    double worst = 0.0;  // the slowest rank's figure: a collective is done when all are
    MPI_Allreduce(&dt, &worst, 1, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
    t.push_back(worst);
  }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  int rank = 0, size = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  if (size < 2) {
    if (rank == 0) std::fprintf(stderr, "mpi_pingpong: run it on 2 or more ranks (mpirun -np 2)\n");
    MPI_Finalize();
    return 2;
  }
  const int iters = argc > 1 ? std::max(1, std::atoi(argv[1])) : 20000;
  const int large = argc > 2 ? std::max(1024, std::atoi(argv[2])) : (256 << 10);
  const int reps = 5;

  HalfRoundTrip(rank, 8, iters / 10 + 1, 1);  // warm-up: connections, page faults
  const double latency = HalfRoundTrip(rank, 8, iters, reps);
  const int large_iters = std::max(4, static_cast<int>(2e8 / large));
  HalfRoundTrip(rank, large, 2, 1);
  const double large_time = HalfRoundTrip(rank, large, large_iters, reps);
  // One-way time of the large message less the latency = bytes / bandwidth.
  const double bandwidth = large / std::max(large_time - latency, 1e-12);

  int flag = 0, any = 0;
  const double allreduce =
      PerCall([&] { MPI_Allreduce(&flag, &any, 1, MPI_INT, MPI_LOR, MPI_COMM_WORLD); }, iters, reps);
  double eight[8] = {0, 1, 2, 3, 4, 5, 6, 7};
  const double bcast = PerCall([&] { MPI_Bcast(eight, 8, MPI_DOUBLE, 0, MPI_COMM_WORLD); }, iters, reps);

  if (rank == 0) {
    std::printf("pingpong ranks=%d latency_us=%.3f bandwidth_GBps=%.3f allreduce_us=%.3f bcast_us=%.3f "
                "large_bytes=%d iterations=%d\n",
                size, 1e6 * latency, 1e-9 * bandwidth, 1e6 * allreduce, 1e6 * bcast, large, iters);
  }
  MPI_Finalize();
  return 0;
}
