// The Hertz-Mindlin contact law with Tsuji-type damping and Coulomb friction
// (docs/physics.md section 2), as a pure kernel: one pair's state in, its force out.
#pragma once

#include <cmath>

#include "gyrocomp/core/vec3.h"

namespace gyrocomp::core {

// Constants of one material pair (or particle-wall pair).
struct HertzMindlinParams {
  double effective_youngs = 0.0;  // E*
  double effective_shear = 0.0;   // G*
  double damping_factor = 0.0;    // b >= 0, from DampingFactorForRestitution
  double friction = 0.0;          // Coulomb coefficient mu
};

// The geometry and kinematics of one contact.
struct ContactState {
  Vec3 normal;              // unit vector from j to i (from the wall to i)
  double overlap = 0.0;     // delta_n > 0
  // Velocity of i's contact point minus j's at the time of the force (the
  // engine predicts it to the end of the step), for the dampers.
  Vec3 relative_velocity;
  // Relative displacement of the contact points over this step (the engine
  // uses the mid-step velocity times dt), for the tangential spring.
  Vec3 slip;
  double effective_radius = 0.0;  // R*
  double effective_mass = 0.0;    // m*
};

struct ContactForce {
  Vec3 force;             // total force on i (normal + tangential)
  Vec3 tangential;        // the tangential part of it (for torques)
  double normal_magnitude = 0.0;  // |F_n|, >= 0
  bool sliding = false;   // Coulomb limit reached this step
};

// Normal stiffness coefficient k_n = (4/3) E* sqrt(R*), so F = k_n delta^(3/2).
inline double HertzNormalStiffness(double effective_youngs, double effective_radius) {
  return (4.0 / 3.0) * effective_youngs * std::sqrt(effective_radius);
}

// Computes the contact force on i and advances the tangential displacement
// history by one step: the history is rotated into the current tangent plane
// (keeping its length), incremented by the tangential part of the slip, and
// scaled back when the Coulomb limit is exceeded so the spring alone gives
// mu |F_n|.
// Inline: it is the innermost call of the force loop.
inline ContactForce HertzMindlinForce(const ContactState& c, const HertzMindlinParams& p,
                                      Vec3& history);

// 2 sqrt(5/6), the prefactor of the Tsuji damping coefficients.
inline constexpr double kHertzDampingPrefactor = 1.8257418583505538;

inline ContactForce HertzMindlinForce(const ContactState& c, const HertzMindlinParams& p,
                                      Vec3& history) {
  const Vec3& n = c.normal;
  const double sqrt_rd = std::sqrt(c.effective_radius * c.overlap);

  // Normal: Hertz spring plus damping against the overlap rate, never attractive.
  const double vn = Dot(c.relative_velocity, n);  // < 0 while approaching
  const double sn = 2.0 * p.effective_youngs * sqrt_rd;
  const double kn_delta = (2.0 / 3.0) * sn * c.overlap;  // (4/3) E* sqrt(R*) delta^(3/2)
  const double gamma_n = kHertzDampingPrefactor * p.damping_factor * std::sqrt(sn * c.effective_mass);
  double fn = kn_delta - gamma_n * vn;
  if (fn < 0.0) fn = 0.0;

  ContactForce out;
  out.normal_magnitude = fn;
  out.force = n * fn;
  if (p.friction <= 0.0) {
    history = Vec3{};
    return out;
  }

  // Tangential: keep the history in the current tangent plane at its length.
  const Vec3 vt = c.relative_velocity - n * vn;
  const double h2 = SquaredNorm(history);
  if (h2 > 0.0) {
    Vec3 projected = history - n * Dot(history, n);
    const double p2 = SquaredNorm(projected);
    history = p2 > 0.0 ? projected * std::sqrt(h2 / p2) : Vec3{};
  }
  history += c.slip - n * Dot(c.slip, n);

  const double st = 8.0 * p.effective_shear * sqrt_rd;  // k_t delta^(1/2)
  const double gamma_t = kHertzDampingPrefactor * p.damping_factor * std::sqrt(st * c.effective_mass);
  Vec3 ft = history * (-st) - vt * gamma_t;

  const double limit = p.friction * fn;
  const double ft2 = SquaredNorm(ft);
  if (ft2 > limit * limit) {
    // Gross sliding: the force is mu |F_n| along the trial force, and the
    // spring is shortened so that it alone would give that force.
    if (ft2 > 0.0) {
      ft *= limit / std::sqrt(ft2);
      history = ft * (-1.0 / st);
    } else {
      history = Vec3{};
    }
    out.sliding = true;
  }
  out.tangential = ft;
  out.force += ft;
  return out;
}

// Clears a contact's tangential history once it has opened. Most open pairs
// hold none already, and reading costs less than dirtying the cache line.
inline void ClearTangentialHistory(Vec3& history) {
  if (history.x != 0.0 || history.y != 0.0 || history.z != 0.0) history = Vec3{};
}

// Elastic energy stored in the normal spring: (2/5) k_n delta^(5/2).
double HertzNormalEnergy(double effective_youngs, double effective_radius, double overlap);

}  // namespace gyrocomp::core
