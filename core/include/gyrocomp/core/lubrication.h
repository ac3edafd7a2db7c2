// Lubrication between two spheres in a viscous fluid (docs/physics.md section 3),
// as a pure kernel. Active while the surface gap h < h_max; uses
// h_eff = max(h, h_min) so that it stays finite in and near contact.
#pragma once

#include <cmath>
#include <numbers>

#include "gyrocomp/core/log_positive.h"
#include "gyrocomp/core/scalar_arithmetic.h"
#include "gyrocomp/core/triple.h"
#include "gyrocomp/core/vec3.h"

namespace gyrocomp::core {

struct LubricationParams {
  double viscosity = 0.0;  // eta_f, Pa s; 0 switches lubrication off
  double cutoff_max = 0.0; // h_max, m (default: the mean diameter)
  double cutoff_min = 0.0; // h_min, m (default: 0.1 mean diameter)
  bool walls = false;      // also between particles and walls (R* = R_i)
  // The pair law in single precision (lubrication_single.h; a knob, off by
  // default): the walls' law stays in double.
  bool single_precision = false;
  bool enabled() const { return viscosity > 0.0; }
};

struct LubricationState {
  Vec3 normal;             // unit vector from j to i
  double gap = 0.0;        // h = |r_i - r_j| - R_i - R_j, negative in contact
  Vec3 relative_velocity;  // (v_i - v_j) at the surfaces, lever arm R + h_eff/2
  double effective_radius = 0.0;  // R*
};

struct LubricationForce {
  Vec3 force;       // total on i
  Vec3 tangential;  // its tangential part (for torques)
};

#include "gyrocomp/core/lubrication_law.inc"

// Fused a * b + c per component, a . b and a x b (std::fma: one rounding
// where the plain expressions round twice), as lubrication_law.inc does
// them; the vector loops do the same fused operations, so they give these
// bits, and with fewer instructions than the plain ones.
inline Vec3 FusedMulAdd(const Vec3& a, double b, const Vec3& c) {
  return ToVec3(lubrication_law::FusedMulAdd<DoubleArithmetic>(ToTriple(a), b, ToTriple(c)));
}
inline double FusedDot(const Vec3& a, const Vec3& b) {
  return lubrication_law::FusedDot<DoubleArithmetic>(ToTriple(a), ToTriple(b));
}
inline Vec3 FusedCross(const Vec3& a, const Vec3& b) {
  return ToVec3(lubrication_law::FusedCross<DoubleArithmetic>(ToTriple(a), ToTriple(b)));
}
// The velocity of i's surface point minus j's, lever arms ai and aj, for
// the lubrication law: (v_i - v_j) - (w_i ai + w_j aj) x n, fused.
inline Vec3 LubricationSurfaceVelocity(const Vec3& vi, const Vec3& vj, const Vec3& wi,
                                       const Vec3& wj, double ai, double aj, const Vec3& n) {
  return ToVec3(lubrication_law::SurfaceVelocity<DoubleArithmetic>(
      ToTriple(vi - vj), ToTriple(wi), ToTriple(wj), ai, aj, ToTriple(n)));
}

// Effective gap max(h, h_min).
inline double EffectiveGap(double gap, const LubricationParams& p) {
  return gap > p.cutoff_min ? gap : p.cutoff_min;
}

// Zero beyond h_max (or without fluid); otherwise lubrication_law.inc's
// PairForce in double.
inline LubricationForce LubricationPairForce(const LubricationState& s, const LubricationParams& p) {
  if (!p.enabled()) return {};
  const auto f = lubrication_law::PairForce<DoubleArithmetic>(
      ToTriple(s.normal), s.gap, ToTriple(s.relative_velocity), s.effective_radius, true, p);
  return {ToVec3(f.force), ToVec3(f.tangential)};
}

// Normal damping coefficient 6 pi eta R*^2 / h_min of a pair at the closest
// gap: the explicit-integration limit is dt < 2 m* / (sum of these).
double LubricationMaxDamping(double effective_radius, const LubricationParams& p);

}  // namespace gyrocomp::core
