// Runs of split_scenes.h's scenes on one rank and on local ranks (threads
// of this process), for domain_test.cc and domain_threads_test.cc.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <functional>
#include <mutex>
#include <string>
#include <vector>

#include "gyrocomp/core/gyratory_scene.h"
#include "gyrocomp/core/local_communicator.h"
#include "split_scenes.h"

namespace gyrocomp::core::testing {

// The whole state of `c` after its steps on one rank.
inline std::string OneRank(const Column& c) {
  auto sim = MakeColumn(c, nullptr);
  for (int s = 0; s < c.steps; ++s) sim->Step();
  if (c.threads > 1) {
    EXPECT_TRUE(sim->threads_active());
  }
  return StateOf(*sim);
}

struct SplitRun {
  std::string state;
  std::size_t min_owned = SIZE_MAX;  // the fewest particles a rank owned at the end
  std::uint64_t builds = 0;
  std::int64_t crossed_in_contact = 0;  // particles that changed rank under a contact
};

// The same on `ranks` ranks (each rank's copy of the gathered state, which
// must agree).
inline SplitRun Ranks(const Column& c, int ranks) {
  SplitRun out;
  std::mutex mutex;
  RunOnLocalRanks(ranks, [&](Communicator& comm) {
    auto sim = MakeColumn(c, &comm);
    EXPECT_TRUE(sim->split());
    for (int s = 0; s < c.steps; ++s) sim->Step();
    if (c.threads > 1) {
      EXPECT_TRUE(sim->threads_active());
    }
    const std::string state = StateOf(*sim);
    std::lock_guard<std::mutex> lock(mutex);
    if (comm.rank() == 0) out.state = state;
    EXPECT_EQ(state, StateOf(*sim)) << "a second gather differs";
    out.min_owned = std::min(out.min_owned, sim->owned_end() - sim->owned_begin());
    out.builds = sim->neighbor_list().build_count();
    out.crossed_in_contact += sim->split_statistics().crossed_in_contact;
  });
  return out;
}

inline bool SameSamples(const std::vector<CompactionSample>& a,
                        const std::vector<CompactionSample>& b) {
  return a.size() == b.size() &&
         std::memcmp(a.data(), b.data(), a.size() * sizeof(CompactionSample)) == 0;
}

// A split run's result is the one-rank run's: samples, stop, histograms, builds.
inline void ExpectSameRun(const GyratoryResult& r, const GyratoryResult& one) {
  ASSERT_FALSE(r.failure.has_value()) << r.failure->message;
  EXPECT_TRUE(SameSamples(r.samples, one.samples));
  EXPECT_EQ(r.stop_reason, one.stop_reason);
  ASSERT_EQ(r.histograms.size(), one.histograms.size());
  for (std::size_t h = 0; h < r.histograms.size(); ++h) {
    EXPECT_EQ(r.histograms[h].counts, one.histograms[h].counts);
  }
  EXPECT_EQ(r.statistics.neighbor_builds, one.statistics.neighbor_builds);
}

// Each rank's result of `spec` on `ranks` ranks (with `hooks` on every rank).
inline std::vector<GyratoryResult> GyratoryOnRanks(const GyratorySpec& spec, int ranks,
                                                   const std::function<GyratoryHooks()>& hooks = {},
                                                   const std::string* resume = nullptr) {
  std::vector<GyratoryResult> out(static_cast<std::size_t>(ranks));
  RunOnLocalRanks(ranks, [&](Communicator& comm) {
    GyratoryHooks h = hooks ? hooks() : GyratoryHooks{};
    h.communicator = &comm;
    out[static_cast<std::size_t>(comm.rank())] = RunGyratory(spec, h, resume);
  });
  return out;
}

}  // namespace gyrocomp::core::testing
