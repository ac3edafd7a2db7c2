// Lubrication against the formulas of PHYSICS.md section 3, at, inside and
// beyond both cut-offs, and through the engine for a pair in fluid.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <numbers>

#include "gyrocomp/core/log_positive.h"
#include "gyrocomp/core/lubrication.h"
#include "gyrocomp/core/random.h"
#include "gyrocomp/core/simulation.h"

namespace gyrocomp::core {
namespace {

constexpr double kD = 2e-3;  // mean diameter
LubricationParams Fluid() { return {0.1, kD, 0.1 * kD, false}; }

// The formulas, written out for the test.
Vec3 Expected(double gap, const Vec3& n, const Vec3& v, double r_star, const LubricationParams& p) {
  if (gap >= p.cutoff_max) return {};
  const double h = std::max(gap, p.cutoff_min);
  const double vn = Dot(v, n);
  const Vec3 vt = v - n * vn;
  const Vec3 normal = n * (-6 * std::numbers::pi * p.viscosity * r_star * r_star * vn / h);
  const double bracket = std::max(0.0, 8.0 / 15.0 * std::log(r_star / h) + 0.9588);
  return normal + vt * (-6 * std::numbers::pi * p.viscosity * r_star * bracket);
}

// Units in the last place between two doubles of the same sign.
std::int64_t UlpDistance(double a, double b) {
  const auto ia = std::bit_cast<std::int64_t>(a), ib = std::bit_cast<std::int64_t>(b);
  return ia > ib ? ia - ib : ib - ia;
}

TEST(LogPositive, WithinFourUlpOfLibm) {
  Random rng(3);
  std::int64_t worst = 0;
  for (int k = 0; k < 200000; ++k) {
    // Across 40 decades, and densely near 1 (where ln x is small) and sqrt(2).
    const double x = k % 3 == 0   ? std::pow(10.0, rng.Uniform(-20.0, 20.0))
                     : k % 3 == 1 ? rng.Uniform(0.5, 2.0)
                                  : 1.4142135623730951 * (1.0 + rng.Uniform(-1e-12, 1e-12));
    const double want = std::log(x);
    const double got = LogPositive(x);
    if (std::abs(want) < 1e-300) continue;
    ASSERT_EQ(std::signbit(got), std::signbit(want)) << x;
    worst = std::max(worst, UlpDistance(got, want));
  }
  EXPECT_LE(worst, 4);  // 3 seen, near x = 1 where ln x is small
  EXPECT_EQ(LogPositive(1.0), 0.0);
  EXPECT_EQ(LogPositive(2.0), std::log(2.0));
  // Outside the positive normal range it is libm's.
  EXPECT_TRUE(std::isnan(LogPositive(-1.0)));
  EXPECT_EQ(LogPositive(0.0), -INFINITY);
  EXPECT_EQ(LogPositive(5e-324), std::log(5e-324));
  EXPECT_EQ(LogPositive(INFINITY), INFINITY);
}

// ln(a / b) against the exact value in long double: ln a - ln b, or where
// a is near b (the log small, the difference cancelling) log1p of
// (a - b) / b, which keeps its digits there.
TEST(LogRatio, WithinFourUlpOfTheExactLogOfTheRatio) {
  Random rng(5);
  std::int64_t worst = 0;
  for (int k = 0; k < 300000; ++k) {
    double a, b;
    if (k % 3 == 0) {  // across decades, both ways
      a = std::pow(10.0, rng.Uniform(-30.0, 30.0));
      b = std::pow(10.0, rng.Uniform(-30.0, 30.0));
    } else if (k % 3 == 1) {  // the lubrication law's: R* over h_eff
      a = rng.Uniform(1e-4, 5e-3);
      b = rng.Uniform(1e-5, 1e-2);
    } else {  // a near b, and near the reduction's bounds sqrt(2) and 1/sqrt(2)
      b = std::pow(10.0, rng.Uniform(-10.0, 10.0));
      const double f = k % 9 == 2 ? 1.0 : (k % 9 == 5 ? 1.4142135623730951 : 0.7071067811865476);
      a = b * f * (1.0 + rng.Uniform(-1e-9, 1e-9));
    }
    const long double la = a, lb = b;
    const long double far = std::log(la) - std::log(lb);
    const double want =
        static_cast<double>(std::abs(far) > 0.5L ? far : std::log1p((la - lb) / lb));
    const double got = LogRatio(a, b);
    if (want == 0.0) {
      EXPECT_EQ(got, 0.0) << a << " " << b;
      continue;
    }
    ASSERT_EQ(std::signbit(got), std::signbit(want)) << a << " " << b;
    worst = std::max(worst, UlpDistance(got, want));
  }
  EXPECT_LE(worst, 4);
  EXPECT_EQ(LogRatio(3.0, 3.0), 0.0);
  EXPECT_EQ(LogRatio(8.0, 4.0), std::log(2.0));
  EXPECT_EQ(LogRatio(4.0, 8.0), -std::log(2.0));
  // Where a or b is not a positive normal number it is std::log(a / b).
  EXPECT_TRUE(std::isnan(LogRatio(-1.0, 2.0)));
  EXPECT_EQ(LogRatio(0.0, 2.0), -INFINITY);
  EXPECT_EQ(LogRatio(1.0, 0.0), INFINITY);
  EXPECT_EQ(LogRatio(5e-324, 1.0), std::log(5e-324));
}

TEST(LubricationKernel, MatchesFormulasAcrossTheCutoffs) {
  const LubricationParams p = Fluid();
  const Vec3 n = Normalized({1, 2, -0.5});
  const Vec3 v{0.03, -0.02, 0.05};
  const double r_star = 0.5e-3;
  for (double gap : {-1e-5, 0.0, 0.05 * kD, 0.1 * kD, 0.1 * kD + 1e-9, 0.3 * kD, 0.5 * kD,
                     0.999 * kD, kD, 1.001 * kD, 3 * kD}) {
    LubricationState s{n, gap, v, r_star};
    const LubricationForce f = LubricationPairForce(s, p);
    const Vec3 e = Expected(gap, n, v, r_star, p);
    EXPECT_NEAR(Norm(f.force - e), 0.0, 1e-12 * (Norm(e) + 1e-30)) << "gap " << gap;
    if (gap < kD) {
      EXPECT_GT(Norm(f.force), 0.0) << "gap " << gap;
    } else {
      EXPECT_EQ(Norm(f.force), 0.0) << "gap " << gap;
    }
  }
}

TEST(LubricationKernel, SaturatesBelowTheRoughnessCutoff) {
  const LubricationParams p = Fluid();
  const Vec3 n{0, 0, 1};
  const Vec3 v{0.01, 0, -0.02};
  const auto at = [&](double gap) { return LubricationPairForce({n, gap, v, 0.5e-3}, p).force; };
  EXPECT_EQ(at(0.1 * kD), at(0.01 * kD));
  EXPECT_EQ(at(0.1 * kD), at(-0.001 * kD));
  // It resists approach (dh/dt < 0 gives a repulsive force) and separation.
  EXPECT_GT(at(0.2 * kD).z, 0.0);
  EXPECT_LT(LubricationPairForce({n, 0.2 * kD, {0, 0, 0.02}, 0.5e-3}, p).force.z, 0.0);
}

TEST(LubricationKernel, TangentialBracketIsClampedAtZero) {
  // With R* / h small the log term turns the bracket negative: no force then.
  LubricationParams p{0.1, 10 * kD, 1e-6, false};
  const double r_star = 0.5e-3;
  const double gap = 5 * kD;  // ln(0.5e-3 / 1e-2) * 8/15 + 0.9588 < 0
  ASSERT_LT(8.0 / 15.0 * std::log(r_star / gap) + 0.9588, 0.0);
  const LubricationForce f = LubricationPairForce({{0, 0, 1}, gap, {0.1, 0, 0}, r_star}, p);
  EXPECT_EQ(Norm(f.tangential), 0.0);
}

TEST(LubricationKernel, OffWithoutViscosity) {
  LubricationParams p = Fluid();
  p.viscosity = 0.0;
  EXPECT_EQ(Norm(LubricationPairForce({{0, 0, 1}, 0.2 * kD, {0, 0, -1}, 0.5e-3}, p).force), 0.0);
}

// Two spheres approaching through the fluid: the engine applies the squeeze
// force, equal and opposite, and only while the gap is below h_max.
TEST(LubricationEngine, PairForceInTheEngine) {
  for (double gap : {0.05 * kD, 0.5 * kD, 0.99 * kD, 1.2 * kD}) {
    Material m{"m", 3e10, 0.2, 2650.0, 0.0, 0.5};
    EngineConfig config;
    config.time_step = 1e-7;
    config.lubrication = Fluid();
    Simulation sim({m}, config);
    const double r = 1e-3;
    sim.AddParticle(0, r, 0, {0, 0, 0}, {0, 0, 0.01});
    sim.AddParticle(1, r, 0, {0, 0, 2 * r + gap}, {0, 0, -0.01});
    sim.Initialize();
    const Particles& p = sim.particles();
    const std::size_t a = *sim.IndexOf(0), b = *sim.IndexOf(1);
    const Vec3 n{0, 0, -1};  // from 1 to 0
    const Vec3 expected = Expected(gap, n, p.velocity[a] - p.velocity[b], 0.5 * r, Fluid());
    EXPECT_NEAR(Norm(p.force[a] - expected), 0.0, 1e-12 * (Norm(expected) + 1e-30)) << gap;
    EXPECT_NEAR(Norm(p.force[a] + p.force[b]), 0.0, 1e-15);
    if (gap < kD) {
      EXPECT_LT(p.force[a].z, 0.0);  // pushes the approaching sphere back
    } else {
      EXPECT_EQ(Norm(p.force[a]), 0.0);
    }
  }
}

TEST(LubricationEngine, ShearingPairGetsTangentialForceAndTorque) {
  Material m{"m", 3e10, 0.2, 2650.0, 0.0, 0.5};
  EngineConfig config;
  config.time_step = 1e-7;
  config.lubrication = Fluid();
  Simulation sim({m}, config);
  const double r = 1e-3, gap = 0.3 * kD;
  sim.AddParticle(0, r, 0, {0, 0, 0}, {0.02, 0, 0});
  sim.AddParticle(1, r, 0, {0, 0, 2 * r + gap});
  sim.Initialize();
  const Particles& p = sim.particles();
  const std::size_t a = *sim.IndexOf(0);
  EXPECT_LT(p.force[a].x, 0.0);
  EXPECT_NEAR(p.force[a].z, 0.0, 1e-15);
  // Lever arm R + h_eff / 2 about the centre; the drag slows the top of
  // sphere 0 moving along +x, so the torque is about -y.
  const double lever = r + 0.5 * gap;
  EXPECT_NEAR(p.torque[a].y, lever * p.force[a].x, 1e-18);
}

TEST(LubricationEngine, DryRunsHaveNoExtraNeighbourRange) {
  Material m;
  EngineConfig config;
  Simulation dry({m}, config);
  dry.AddParticle(0, 1e-3, 0, {0, 0, 0});
  dry.Initialize();
  EXPECT_EQ(dry.neighbor_list().extra_range(), 0.0);
  config.lubrication = Fluid();
  Simulation wet({m}, config);
  wet.AddParticle(0, 1e-3, 0, {0, 0, 0});
  wet.Initialize();
  EXPECT_EQ(wet.neighbor_list().extra_range(), kD);
}

}  // namespace
}  // namespace gyrocomp::core
