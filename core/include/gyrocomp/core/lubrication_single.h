// The pair lubrication law in single precision: a knob that trades a
// measured error for speed (docs/physics.md section 3, docs/accuracy.md),
// off by default. The pair's relative position and its dampers' relative
// velocity are formed in double, as the exact law forms them, and rounded
// to float; the law (lubrication.h's operations in their order, its log
// with a series as long as float needs) runs in float; the force and
// torques come back as doubles and are summed in double. The vector pair
// loops run it sixteen lanes (AVX-512) or eight (AVX2) at a time with the
// same operations, so every width gives these bits.
//
// Why only lubrication: float carries 24 bits, so a relative position of
// one diameter (2 mm) is resolved to about 1e-10 m. The lubrication law
// never sees a gap below h_min = 0.1 d = 2e-4 m: a relative error of 1e-6.
// A contact's overlap at 10 kPa on 30 GPa spheres is about 5e-8 m, which
// float would resolve to 0.2-0.5%: the contact law stays in double.
#pragma once

#include <bit>
#include <cmath>
#include <cstdint>
#include <numbers>

#include "gyrocomp/core/lubrication.h"
#include "gyrocomp/core/vec3.h"

namespace gyrocomp::core {

using FloatArithmetic = ScalarArithmetic<float, &LogRatioSingle>;

inline Triple<float> ToSingle(const Vec3& v) {
  return {static_cast<float>(v.x), static_cast<float>(v.y), static_cast<float>(v.z)};
}
inline Vec3 ToDouble(const Triple<float>& v) {
  return {static_cast<double>(v.x), static_cast<double>(v.y), static_cast<double>(v.z)};
}

// A pair's lubrication force on i and the torques on i and j.
struct LubricationPairLoad {
  Vec3 force, torque_i, torque_j;
};

// The law for particles i and j: dx = x_i - x_j, dv = v_i - v_j (the
// dampers'), w_i and w_j their angular velocities, all in double; the
// pair's geometry as the double loops form it, in float.
inline LubricationPairLoad LubricationPairForceSingle(const Vec3& dx, double ri, double rj,
                                                      const Vec3& dv, const Vec3& wi,
                                                      const Vec3& wj, const LubricationParams& p) {
  using A = FloatArithmetic;
  using lubrication_law::FusedCross;
  const Triple<float> d = ToSingle(dx);
  const float r_i = static_cast<float>(ri), r_j = static_cast<float>(rj);
  const float rsum = r_i + r_j;
  const float dist = std::sqrt((d.x * d.x + d.y * d.y) + d.z * d.z);
  const float inv_dist = 1.0f / dist;
  const Triple<float> n = {d.x * inv_dist, d.y * inv_dist, d.z * inv_dist};
  const float gap = -(rsum - dist);
  const float r_star = (r_i * r_j) / rsum;
  const float h = A::Larger(gap, A::Constant(p.cutoff_min));
  const float half_gap = 0.5f * h;
  const float ai = r_i + half_gap;
  const float aj = r_j + half_gap;
  const Triple<float> rel =
      lubrication_law::SurfaceVelocity<A>(ToSingle(dv), ToSingle(wi), ToSingle(wj), ai, aj, n);
  const auto f = lubrication_law::PairForce<A>(n, gap, rel, r_star, true, p);
  const Triple<float> t = FusedCross<A>(f.tangential, n);
  return {ToDouble(f.force), ToDouble({t.x * ai, t.y * ai, t.z * ai}),
          ToDouble({t.x * aj, t.y * aj, t.z * aj})};
}

}  // namespace gyrocomp::core
