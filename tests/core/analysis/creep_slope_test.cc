// The creep slope d phi / d ln t and its error, on curves whose answer is known.
#include "gyrocomp/core/analysis/creep_slope.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace gyrocomp::core::analysis {
namespace {

TEST(CreepSlope, RecoversTheSlopeOfALogLinearCurveInItsWindow) {
  std::vector<double> t, phi;
  for (int i = 0; i <= 200; ++i) {
    t.push_back(0.005 * i);
    // A fast rise before 0.1 s (outside the window), then 2e-3 per e-fold.
    phi.push_back(t.back() < 0.1 ? 0.5 + t.back() : 0.6 + 2e-3 * std::log(t.back()));
  }
  const CreepSlope c = FitCreepSlope(t, phi, 0.1);
  ASSERT_TRUE(c.valid());
  EXPECT_NEAR(c.slope, 2e-3, 1e-12);
  EXPECT_NEAR(c.standard_error, 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(c.window_start, 0.1);
  EXPECT_DOUBLE_EQ(c.window_end, 1.0);
  EXPECT_EQ(c.points, 181u);
}

TEST(CreepSlope, ItsErrorCoversTheTruthForCorrelatedNoise) {
  // AR(1) noise (r = 0.9) on a known slope: the corrected error must cover
  // the truth about as often as a standard error should (the uncorrected
  // one, about 4x smaller here, would not).
  std::mt19937_64 rng(11);
  std::normal_distribution<double> gauss(0.0, 1e-4);
  int covered = 0;
  const int trials = 400;
  for (int k = 0; k < trials; ++k) {
    std::vector<double> t, phi;
    double noise = 0.0;
    for (int i = 1; i <= 300; ++i) {
      noise = 0.9 * noise + gauss(rng);
      t.push_back(0.01 * i);
      phi.push_back(0.58 + 1e-3 * std::log(t.back()) + noise);
    }
    const CreepSlope c = FitCreepSlope(t, phi, 0.0);
    if (std::abs(c.slope - 1e-3) <= 2.0 * c.standard_error) ++covered;
  }
  // Two standard errors cover 95% of a normal estimate; the AR(1) factor is approximate.
  EXPECT_GT(covered, 0.85 * trials);
}

TEST(CreepSlope, TooFewPointsOrNonPositiveTimesGiveNoSlope) {
  EXPECT_FALSE(FitCreepSlope({0.0, 0.1, 0.2}, {0.5, 0.51, 0.52}, 0.0).valid());
  EXPECT_FALSE(FitCreepSlope({0.1, 0.2, 0.3}, {0.5, NAN, 0.52}, 0.0).valid());
  EXPECT_TRUE(FitCreepSlope({0.1, 0.2, 0.3}, {0.5, 0.51, 0.52}, 0.0).valid());
}

}  // namespace
}  // namespace gyrocomp::core::analysis
