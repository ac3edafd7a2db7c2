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

namespace log_single {
inline constexpr std::uint32_t kMantissaBits = 0x007fffffu;
inline constexpr std::uint32_t kExponentOfOne = 0x3f800000u;
inline constexpr std::uint32_t kTwoPow23Bits = 0x4b000000u;  // 2^23
inline constexpr float kTwoPow23PlusBias = 8388608.0f + 127.0f;
inline constexpr float kSqrt2 = 1.41421356f;
// ln 2 split so that e * kLn2High is exact for |e| < 2^8 (its low 12 bits zero).
inline constexpr float kLn2High = 6.9313812256e-01f;
inline constexpr float kLn2Low = 9.0580006145e-06f;
// ln m = 2 s (1 + z/3 + z^2/5 + z^3/7 + z^4/9), z = s^2 < 0.0295: the next
// term, z^5/11, is below 2e-9 of the sum, under float's rounding.
inline constexpr float kSeries[5] = {1.0f, 1.0f / 3.0f, 1.0f / 5.0f, 1.0f / 7.0f, 1.0f / 9.0f};

// The series' polynomial by Estrin's scheme, one fused operation per a b + c.
inline float SeriesPolynomial(float z) {
  const float z2 = z * z;
  const float z4 = z2 * z2;
  const float p01 = std::fma(kSeries[1], z, kSeries[0]);
  const float p23 = std::fma(kSeries[3], z, kSeries[2]);
  return p01 + std::fma(p23, z2, kSeries[4] * z4);
}
// x = 2^e m, m in [1, 2), for positive normal x.
inline void SplitExponent(float x, float& m, float& e) {
  const std::uint32_t bits = std::bit_cast<std::uint32_t>(x);
  m = std::bit_cast<float>((bits & kMantissaBits) | kExponentOfOne);
  e = std::bit_cast<float>((bits >> 23) | kTwoPow23Bits) - kTwoPow23PlusBias;
}
}  // namespace log_single

// ln(a / b) in float as log_positive.h's LogRatio does it in double, for
// positive normal a and b (R* and h_eff >= h_min always are).
inline float LogRatioSingle(float a, float b) {
  using namespace log_single;
  float ma, ea, mb, eb;
  SplitExponent(a, ma, ea);
  SplitExponent(b, mb, eb);
  float e = ea - eb;
  if (ma > kSqrt2 * mb) {
    mb = mb * 2.0f;
    e = e + 1.0f;
  } else if (mb > kSqrt2 * ma) {
    ma = ma * 2.0f;
    e = e - 1.0f;
  }
  const float s = (ma - mb) / (ma + mb);
  const float p = SeriesPolynomial(s * s);
  return std::fma(e, kLn2High, std::fma(2.0f * s, p, e * kLn2Low));
}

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
