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

  const double dh_dt = Dot(s.relative_velocity, s.normal);
  out.force = s.normal * (-six_pi_eta * r * r * dh_dt / h);

  double bracket = (8.0 / 15.0) * LogRatio(r, h) + 0.9588;
  if (bracket < 0.0) bracket = 0.0;
  const Vec3 vt = s.relative_velocity - s.normal * dh_dt;
  out.tangential = vt * (-six_pi_eta * r * bracket);
  out.force += out.tangential;
  return out;
}

// Normal damping coefficient 6 pi eta R*^2 / h_min of a pair at the closest
// gap: the explicit-integration limit is dt < 2 m* / (sum of these).
double LubricationMaxDamping(double effective_radius, const LubricationParams& p);

}  // namespace gyrocomp::core
