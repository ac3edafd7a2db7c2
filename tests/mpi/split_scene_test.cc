// A scene split over MPI ranks gives one rank's bits (docs/parallel.md):
// every rank runs the scene alone in this process too and compares. Runs
// under mpirun with the rank count as its argument, and optionally the
// threads per rank (then the columns alone, against one rank of as many
// threads); exits nonzero on every rank if any check failed on any rank.
#include <cstdio>
#include <cstring>
#include <string>

#include "gyrocomp/core/gyratory_scene.h"
#include "mpi_communicator.h"
#include "split_scenes.h"

namespace {

namespace core = gyrocomp::core;
namespace testing = gyrocomp::core::testing;

int failures = 0;

void Check(bool ok, const std::string& what) {
  if (!ok) {
    std::fprintf(stderr, "FAIL: %s\n", what.c_str());
    ++failures;
  }
}

void Columns(core::Communicator& ranks, int threads) {
  for (const bool wet : {false, true}) {
    testing::Column c;
    c.wet = wet;
    c.steps = wet ? 800 : 3000;
    c.threads = threads;
    if (!wet) c.drift = {0, 0, -0.3};
    auto one = testing::MakeColumn(c, nullptr);
    auto split = testing::MakeColumn(c, &ranks);
    Check(split->split(), "the column is split");
    for (int s = 0; s < c.steps; ++s) {
      one->Step();
      split->Step();
    }
    Check(threads == 1 || (split->threads_active() && one->threads_active()), "the threads run");
    Check(testing::StateOf(*split) == testing::StateOf(*one),
          std::string(wet ? "wet" : "dry") + " column: one rank's state");
  }
}

bool SameSamples(const core::GyratoryResult& a, const core::GyratoryResult& b) {
  return a.samples.size() == b.samples.size() &&
         std::memcmp(a.samples.data(), b.samples.data(),
                     a.samples.size() * sizeof(core::CompactionSample)) == 0;
}

void Gyratory(core::Communicator& ranks) {
  const core::GyratoryResult one = core::RunGyratory(testing::Tiny());
  core::GyratoryHooks hooks;
  hooks.communicator = &ranks;
  const core::GyratoryResult split = core::RunGyratory(testing::Tiny(), hooks);
  Check(!split.failure.has_value(), "the split gyratory run ends without a guard");
  Check(SameSamples(split, one), "gyratory tiny run: one rank's samples");
}

}  // namespace

int main(int argc, char** argv) {
  gyrocomp::mpi::MpiSession session(&argc, &argv);
  gyrocomp::mpi::MpiCommunicator ranks;
  const int expected = argc > 1 ? std::atoi(argv[1]) : 0;
  const int threads = argc > 2 ? std::atoi(argv[2]) : 1;
  Check(ranks.size() == expected, "started on the ranks asked for");
  try {
    Columns(ranks, threads);
    if (threads == 1) Gyratory(ranks);
  } catch (const std::exception& e) {
    ranks.Abort(std::string("split_scene_test: ") + e.what());
  }
  // Every rank exits with the same code.
  int any = 0;
  for (const std::string& f : ranks.AllGather(std::to_string(failures))) any += std::stoi(f);
  if (ranks.rank() == 0) {
    std::printf("split scenes on %d ranks of %d threads: %s\n", ranks.size(), threads,
                any ? "FAILED" : "one rank's bits");
  }
  return any ? 1 : 0;
}
