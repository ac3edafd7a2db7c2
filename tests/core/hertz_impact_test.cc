// Undamped normal impacts against Hertz theory: contact duration and peak
// overlap within 0.5%, kinetic energy recovered within 0.1%.
#include <gtest/gtest.h>

#include "impact_harness.h"

namespace gyrocomp::core::testing {
namespace {

struct Case {
  Material material;
  double speed;
  bool wall;
};

class HertzImpact : public ::testing::TestWithParam<Case> {};

TEST_P(HertzImpact, MatchesTheory) {
  const Case& c = GetParam();
  ImpactSetup s;
  s.material = c.material;
  s.velocity = {0, 0, -c.speed};
  s.against_wall = c.wall;
  const ImpactResult r = RunImpact(s);
  const double vn = c.wall ? c.speed : 2.0 * c.speed;
  const double tc = TheoryContactDuration(r.effective_youngs, r.effective_radius,
                                          r.effective_mass, vn);
  const double dmax = TheoryPeakOverlap(r.effective_youngs, r.effective_radius, r.effective_mass, vn);
  EXPECT_NEAR(r.duration / tc, 1.0, 0.005) << "duration " << r.duration << " vs " << tc;
  EXPECT_NEAR(r.peak_overlap / dmax, 1.0, 0.005) << "peak " << r.peak_overlap << " vs " << dmax;
  EXPECT_NEAR(r.kinetic_after / r.kinetic_before, 1.0, 0.001);
  // Head-on: the rebound is straight back.
  EXPECT_NEAR(r.velocity_after.z / c.speed, 1.0, 0.001);
}

std::vector<Case> Cases() {
  std::vector<Case> out;
  for (const Material& m : {Glass(), Steel(), Letter(), Rubber()}) {
    for (double v : {0.01, 0.1, 1.0, 3.0}) {
      out.push_back({m, v, false});
      out.push_back({m, v, true});
    }
  }
  return out;
}

INSTANTIATE_TEST_SUITE_P(MaterialsSpeedsWalls, HertzImpact, ::testing::ValuesIn(Cases()),
                         [](const auto& test_info) {
                           const Case& c = test_info.param;
                           return c.material.name + "_" +
                                  std::to_string(static_cast<int>(c.speed * 1000)) + "mm_s_" +
                                  (c.wall ? "wall" : "pair");
                         });

}  // namespace
}  // namespace gyrocomp::core::testing
