// Lubrication between two spheres in a viscous fluid (PHYSICS.md section 3),
// as a pure kernel. Active while the surface gap h < h_max; uses
// h_eff = max(h, h_min) so that it stays finite in and near contact.
#pragma once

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
LubricationForce LubricationPairForce(const LubricationState& s, const LubricationParams& p);

// Normal damping coefficient 6 pi eta R*^2 / h_min of a pair at the closest
// gap: the explicit-integration limit is dt < 2 m* / (sum of these).
double LubricationMaxDamping(double effective_radius, const LubricationParams& p);

}  // namespace gyrocomp::core
