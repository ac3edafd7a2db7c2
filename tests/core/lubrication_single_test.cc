// The single-precision lubrication law (lubrication_single.h, the knob)
// against the double law: its log within a few float ulp of libm's, and a
// pair's force and torques within float's rounding of the exact law's, at
// gaps from inside h_min to beyond h_max, with sliding, rolling and
// squeezing pairs.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "gyrocomp/core/lubrication.h"
#include "gyrocomp/core/lubrication_single.h"
#include "gyrocomp/core/random.h"

namespace gyrocomp::core {
namespace {

constexpr double kD = 2e-3;
LubricationParams Fluid() { return {0.1, kD, 0.1 * kD, false, true}; }

TEST(LogRatioSingle, WithinThreeFloatUlpOfLibm) {
  Random rng(5);
  double worst = 0.0;
  for (int k = 0; k < 200000; ++k) {
    // R* / h_eff over the law's range (R* 0.2-0.3 d, h_eff 0.1-1.2 d) and beyond.
    const float a = static_cast<float>(rng.Uniform(1e-5, 1e-2));
    const float b = static_cast<float>(rng.Uniform(1e-5, 1e-2));
    const double exact = std::log(static_cast<double>(a) / static_cast<double>(b));
    const double got = LogRatioSingle(a, b);
    // In float ulp of the result, or of 1 near zero (where a ~ b).
    const double ulp = std::max(std::fabs(exact), 1.0) * 5.96e-8;
    worst = std::max(worst, std::fabs(got - exact) / ulp);
  }
  EXPECT_LT(worst, 3.0);
}

struct Exact {
  Vec3 force, torque_i, torque_j;
};
Exact ExactLaw(const Vec3& dx, double ri, double rj, const Vec3& vi, const Vec3& vj,
               const Vec3& wi, const Vec3& wj, const LubricationParams& p) {
  const double dist = std::sqrt(SquaredNorm(dx));
  const Vec3 n = dx * (1.0 / dist);
  LubricationState s;
  s.normal = n;
  s.gap = dist - ri - rj;
  const double h = EffectiveGap(s.gap, p);
  const double ai = ri + 0.5 * h, aj = rj + 0.5 * h;
  s.relative_velocity = LubricationSurfaceVelocity(vi, vj, wi, wj, ai, aj, n);
  s.effective_radius = ri * rj / (ri + rj);
  const LubricationForce f = LubricationPairForce(s, p);
  const Vec3 t = FusedCross(f.tangential, n);
  return {f.force, t * ai, t * aj};
}

TEST(LubricationSingle, WithinFloatRoundingOfTheExactLaw) {
  Random rng(11);
  const LubricationParams p = Fluid();
  double worst = 0.0;
  int active = 0, beyond = 0;
  for (int k = 0; k < 20000; ++k) {
    const double ri = 0.5 * kD * rng.Uniform(0.8, 1.2), rj = 0.5 * kD * rng.Uniform(0.8, 1.2);
    // Gaps from in contact (-0.01 d) to 1.2 h_max, somewhere in a mold (x ~ 2 cm).
    const double gap = kD * rng.Uniform(-0.01, 1.2);
    const Vec3 dir = Normalized({rng.Uniform(-1, 1), rng.Uniform(-1, 1), rng.Uniform(-1, 1)});
    const Vec3 xj{0.02 * rng.Uniform(), 0.02 * rng.Uniform(), 0.03 * rng.Uniform()};
    const Vec3 xi = xj + dir * (ri + rj + gap);
    const Vec3 vj{rng.Uniform(-1e-2, 1e-2), rng.Uniform(-1e-2, 1e-2), rng.Uniform(-1e-2, 1e-2)};
    const Vec3 vi = vj + Vec3{rng.Uniform(-1e-3, 1e-3), rng.Uniform(-1e-3, 1e-3),
                              rng.Uniform(-1e-3, 1e-3)};
    const Vec3 wi{rng.Uniform(-5, 5), rng.Uniform(-5, 5), rng.Uniform(-5, 5)};
    const Vec3 wj{rng.Uniform(-5, 5), rng.Uniform(-5, 5), rng.Uniform(-5, 5)};
    const Vec3 dx = xi - xj;
    const Exact e = ExactLaw(dx, ri, rj, vi, vj, wi, wj, p);
    const LubricationPairLoad s = LubricationPairForceSingle(dx, ri, rj, vi - vj, wi, wj, p);
    const double dist = std::sqrt(SquaredNorm(dx));
    if (dist - ri - rj >= p.cutoff_max * (1 + 1e-6)) {
      ++beyond;
      EXPECT_EQ(Norm(s.force), 0.0);
      EXPECT_EQ(Norm(e.force), 0.0);
      continue;
    }
    if (std::fabs(dist - ri - rj - p.cutoff_max) < 1e-6 * p.cutoff_max) continue;  // the edge
    ++active;
    // Relative to the pair's force and torque scales: the single law
    // carries about 24 bits, and its inputs are rounded to them.
    const double f_scale = Norm(e.force) + 1e-30;
    const double t_scale = std::max(Norm(e.torque_i), Norm(e.torque_j)) + 1e-30;
    worst = std::max({worst, Norm(s.force - e.force) / f_scale,
                      Norm(s.torque_i - e.torque_i) / t_scale,
                      Norm(s.torque_j - e.torque_j) / t_scale});
  }
  EXPECT_GT(active, 10000);
  EXPECT_GT(beyond, 500);
  EXPECT_LT(worst, 2e-5);
}

}  // namespace
}  // namespace gyrocomp::core
