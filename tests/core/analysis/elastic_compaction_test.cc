// Elastic compaction of HCP: the Hertz overlap under the plate pressure, the
// closed form (checked against its small-overlap limit and a brute-force
// count in the periodic cell) and the Monte Carlo (within 3 standard errors
// of the closed form).
#include "gyrocomp/core/analysis/elastic_compaction.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <numbers>

#include "gyrocomp/core/random.h"

namespace gyrocomp::core::analysis {
namespace {

const double kPhiHcp = std::numbers::pi / (3.0 * std::numbers::sqrt2);

TEST(HertzOverlapUnderPressure, InvertsTheHertzLaw) {
  Material glass;
  glass.youngs_modulus = 63e9;
  glass.poisson_ratio = 0.23;
  for (double pressure : {1e3, 1e5, 6e5, 1e7}) {
    for (double d : {1e-4, 5e-3, 2e-2}) {
      const double delta = HertzOverlapUnderPressure(pressure, d, glass);
      const double k_n = (4.0 / 3.0) * EffectiveYoungsModulus(glass, glass) * std::sqrt(d / 4.0);
      const double contact_force = 0.25 * pressure * std::numbers::pi * d * d;
      EXPECT_NEAR(k_n * std::pow(delta, 1.5) / contact_force, 1.0, 1e-12);
    }
  }
  EXPECT_EQ(HertzOverlapUnderPressure(0.0, 1e-3, glass), 0.0);
  EXPECT_TRUE(std::isnan(HertzOverlapUnderPressure(-1.0, 1e-3, glass)));
  EXPECT_TRUE(std::isnan(HertzOverlapUnderPressure(1e5, 0.0, glass)));
}

TEST(HcpClosedForm, SmallOverlapIsThreePhiHcpDeltaOverD) {
  for (double x : {1e-8, 1e-6, 1e-4, 1e-3}) {
    const double delta_over_d = 0.5 * x;  // x = delta / r
    const double linear = 3.0 * kPhiHcp * delta_over_d;
    // First order exact; the relative correction is -x/2.
    EXPECT_NEAR(HcpSolidFractionChangeClosedForm(x) / linear, 1.0, x) << x;
  }
  EXPECT_EQ(HcpSolidFractionChangeClosedForm(0.0), 0.0);
}

TEST(HcpClosedForm, OutsideItsRangeIsNan) {
  EXPECT_TRUE(std::isnan(HcpSolidFractionChangeClosedForm(-0.01)));
  // Past delta / r = 2 - sqrt 3 three neighbours share a point and the lens sum is wrong.
  EXPECT_FALSE(std::isnan(HcpSolidFractionChangeClosedForm(0.26)));
  EXPECT_TRUE(std::isnan(HcpSolidFractionChangeClosedForm(0.27)));
}

// Independent of the library's estimator: uniform points in the periodic
// orthorhombic 4-site HCP cell with lattice constant d - delta, counted inside
// radius-d/2 spheres of the cell and its 26 neighbouring images.
double BruteForcePhi(double x, int samples, std::uint64_t seed) {
  const double a = 1.0 - 0.5 * x;  // units of d
  const double c = a * std::sqrt(8.0 / 3.0);
  const double ly = std::numbers::sqrt3 * a;
  const std::array<std::array<double, 3>, 4> sites = {{{0.0, 0.0, 0.0},
                                                       {0.5 * a, 0.5 * ly, 0.0},
                                                       {0.5 * a, ly / 6.0, 0.5 * c},
                                                       {0.0, 2.0 * ly / 3.0, 0.5 * c}}};
  Random random(seed);
  int inside = 0;
  for (int s = 0; s < samples; ++s) {
    const double px = a * random.Uniform(), py = ly * random.Uniform(), pz = c * random.Uniform();
    bool hit = false;
    for (int i = -1; i <= 1 && !hit; ++i) {
      for (int j = -1; j <= 1 && !hit; ++j) {
        for (int k = -1; k <= 1 && !hit; ++k) {
          for (const auto& q : sites) {
            const double dx = px - q[0] - i * a, dy = py - q[1] - j * ly, dz = pz - q[2] - k * c;
            if (dx * dx + dy * dy + dz * dz < 0.25) {
              hit = true;
              break;
            }
          }
        }
      }
    }
    inside += hit ? 1 : 0;
  }
  return static_cast<double>(inside) / samples;
}

TEST(HcpClosedForm, AgreesWithBruteForceCountInThePeriodicCell) {
  const int n = 400'000;
  for (double x : {0.0, 0.05, 0.2}) {
    const double phi = BruteForcePhi(x, n, 7);
    const double se = std::sqrt(phi * (1.0 - phi) / n);
    EXPECT_NEAR(phi - kPhiHcp, HcpSolidFractionChangeClosedForm(x), 3.0 * se) << x;
  }
}

TEST(HcpMonteCarlo, AgreesWithClosedFormWithinThreeStandardErrors) {
  for (double x : {1e-4, 1e-3, 1e-2, 0.05, 0.1, 0.2}) {
    const MonteCarloEstimate mc = HcpSolidFractionChangeMonteCarlo(x, 1'000'000, 2024);
    const double exact = HcpSolidFractionChangeClosedForm(x);
    EXPECT_EQ(mc.samples, 1'000'000);
    EXPECT_GT(mc.standard_error, 0.0);
    EXPECT_NEAR(mc.value, exact, 3.0 * mc.standard_error) << "delta/r = " << x;
    // Variance reduction: a tight test even at the smallest overlap.
    EXPECT_LT(mc.standard_error, 2e-3 * exact) << "delta/r = " << x;
  }
}

TEST(HcpMonteCarlo, ReproducibleForASeed) {
  const MonteCarloEstimate a = HcpSolidFractionChangeMonteCarlo(0.03, 100'000, 5);
  const MonteCarloEstimate b = HcpSolidFractionChangeMonteCarlo(0.03, 100'000, 5);
  const MonteCarloEstimate c = HcpSolidFractionChangeMonteCarlo(0.03, 100'000, 6);
  EXPECT_EQ(a.value, b.value);
  EXPECT_EQ(a.standard_error, b.standard_error);
  EXPECT_NE(a.value, c.value);
}

TEST(HcpMonteCarlo, EdgeCases) {
  const MonteCarloEstimate zero = HcpSolidFractionChangeMonteCarlo(0.0, 1000, 1);
  EXPECT_EQ(zero.value, 0.0);
  EXPECT_EQ(zero.standard_error, 0.0);
  EXPECT_TRUE(std::isnan(HcpSolidFractionChangeMonteCarlo(-0.1, 1000, 1).value));
  EXPECT_TRUE(std::isnan(HcpSolidFractionChangeMonteCarlo(0.01, 1, 1).value));
  // Beyond the closed form's range the Monte Carlo still counts the union:
  // triple overlaps make it exceed the pairwise lens formula.
  const double x = 0.4;
  const double shrink = 1.0 - 0.5 * x;
  const double pairwise = kPhiHcp * x * (3.0 - 6.0 * x + x * x) / (2.0 * shrink * shrink * shrink);
  const MonteCarloEstimate mc = HcpSolidFractionChangeMonteCarlo(x, 200'000, 3);
  EXPECT_GT(mc.value, pairwise + 5.0 * mc.standard_error);
  const double brute = BruteForcePhi(x, 200'000, 9) - kPhiHcp;
  EXPECT_NEAR(mc.value, brute, 3.0 * std::hypot(mc.standard_error, std::sqrt(0.25 / 200'000)));
}

TEST(ComputeElasticCompaction, GlassBeadsUnderPlatePressure) {
  Material glass;
  glass.youngs_modulus = 63e9;
  glass.poisson_ratio = 0.23;
  const double d = 5e-3;
  double previous = 0.0;
  for (double pressure : {1e5, 3e5, 6e5}) {
    const ElasticCompaction e = ComputeElasticCompaction(pressure, d, glass, 500'000, 1);
    EXPECT_DOUBLE_EQ(e.overlap, HertzOverlapUnderPressure(pressure, d, glass));
    EXPECT_DOUBLE_EQ(e.overlap_ratio, e.overlap / (0.5 * d));
    EXPECT_DOUBLE_EQ(e.delta_phi, HcpSolidFractionChangeClosedForm(e.overlap_ratio));
    EXPECT_NEAR(e.monte_carlo.value, e.delta_phi, 3.0 * e.monte_carlo.standard_error);
    // Delta phi grows as sigma^(2/3) and is small at these pressures.
    EXPECT_GT(e.delta_phi, previous);
    EXPECT_LT(e.delta_phi, 0.01);
    previous = e.delta_phi;
  }
}

}  // namespace
}  // namespace gyrocomp::core::analysis
