// Lubrication between two spheres in a viscous fluid (docs/physics.md section 3),
// as a pure kernel. Active while the surface gap h < h_max; uses
// h_eff = max(h, h_min) so that it stays finite in and near contact.
#pragma once

#include <cmath>
#include <numbers>

#include "gyrocomp/core/log_positive.h"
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

// Fused a * b + c per component, a . b and a x b (std::fma: one rounding
// where the plain expressions round twice). The vector loops do the same
// fused operations, so they give these bits; and they need fewer
// instructions than the plain ones.
inline Vec3 FusedMulAdd(const Vec3& a, double b, const Vec3& c) {
  return {std::fma(a.x, b, c.x), std::fma(a.y, b, c.y), std::fma(a.z, b, c.z)};
}
inline double FusedDot(const Vec3& a, const Vec3& b) {
  return std::fma(a.z, b.z, std::fma(a.y, b.y, a.x * b.x));
}
inline Vec3 FusedCross(const Vec3& a, const Vec3& b) {
  return {std::fma(a.y, b.z, -(a.z * b.y)), std::fma(a.z, b.x, -(a.x * b.z)),
          std::fma(a.x, b.y, -(a.y * b.x))};
}
// The velocity of i's surface point minus j's, lever arms ai and aj, for
// the lubrication law: (v_i - v_j) - (w_i ai + w_j aj) x n, fused.
inline Vec3 LubricationSurfaceVelocity(const Vec3& vi, const Vec3& vj, const Vec3& wi,
                                       const Vec3& wj, double ai, double aj, const Vec3& n) {
  return (vi - vj) - FusedCross(FusedMulAdd(wi, ai, wj * aj), n);
}

// Effective gap max(h, h_min).
inline double EffectiveGap(double gap, const LubricationParams& p) {
  return gap > p.cutoff_min ? gap : p.cutoff_min;
}

// Zero beyond h_max; otherwise the normal squeeze force
// -6 pi eta R*^2 (dh/dt) / h_eff n and the tangential force
// -6 pi eta R* v_t [(8/15) ln(R*/h_eff) + 0.9588], the bracket clamped at >= 0.
inline LubricationForce LubricationPairForce(const LubricationState& s, const LubricationParams& p) {
  LubricationForce out;
  if (!p.enabled() || s.gap >= p.cutoff_max) return out;
  const double h = EffectiveGap(s.gap, p);
  const double r = s.effective_radius;
  const double six_pi_eta = 6.0 * std::numbers::pi * p.viscosity;

  const double dh_dt = FusedDot(s.relative_velocity, s.normal);
  const double squeeze = -six_pi_eta * r * r * dh_dt / h;

  double bracket = std::fma(8.0 / 15.0, LogRatio(r, h), 0.9588);
  if (bracket < 0.0) bracket = 0.0;
  const Vec3 vt = FusedMulAdd(s.normal, -dh_dt, s.relative_velocity);
  out.tangential = vt * (-six_pi_eta * r * bracket);
  out.force = FusedMulAdd(s.normal, squeeze, out.tangential);
  return out;
}

// Normal damping coefficient 6 pi eta R*^2 / h_min of a pair at the closest
// gap: the explicit-integration limit is dt < 2 m* / (sum of these).
double LubricationMaxDamping(double effective_radius, const LubricationParams& p);

}  // namespace gyrocomp::core
