// The Hertz-Mindlin contact law with Tsuji-type damping and Coulomb friction
// (docs/physics.md section 2), as a pure kernel: one pair's state in, its force out.
#pragma once

#include <cmath>

#include "gyrocomp/core/scalar_arithmetic.h"
#include "gyrocomp/core/triple.h"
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

// 2 sqrt(5/6), the prefactor of the Tsuji damping coefficients.
inline constexpr double kHertzDampingPrefactor = 1.8257418583505538;

#include "gyrocomp/core/hertz_mindlin_law.inc"

// The spring's tangent stiffness dF/d(delta) = 2 E* sqrt(R* delta), as the
// law has it (the servo and the contact models read it).
inline double HertzTangentStiffness(double effective_youngs, double effective_radius,
                                    double overlap) {
  return hertz_mindlin_law::TangentStiffness<DoubleArithmetic>(
      effective_youngs, std::sqrt(effective_radius * overlap));
}

// The law's normal part alone, in double: the spring's tangent stiffness
// dF/d(delta) and |F_n| (what the contact models read of the base law).
struct HertzNormal {
  double stiffness = 0.0;
  double force = 0.0;
};
inline HertzNormal HertzMindlinNormal(const ContactState& c, const HertzMindlinParams& p) {
  using A = DoubleArithmetic;
  hertz_mindlin_law::Input<A> in;
  in.n = ToTriple(c.normal);
  in.overlap = c.overlap;
  in.mass = c.effective_mass;
  in.rel = ToTriple(c.relative_velocity);
  in.p = {p.effective_youngs, p.effective_shear, p.damping_factor, p.friction};
  const hertz_mindlin_law::Normal<A> out =
      hertz_mindlin_law::NormalForce<A>(in, std::sqrt(c.effective_radius * c.overlap));
  return {out.sn, out.fn};
}

// Computes the contact force on i and advances the tangential displacement
// history by one step (hertz_mindlin_law.inc's Force in double): the
// history is rotated into the current tangent plane (keeping its length),
// incremented by the tangential part of the slip, and scaled back when the
// Coulomb limit is exceeded so the spring alone gives mu |F_n|.
// Inline: it is the innermost call of the force loop.
inline ContactForce HertzMindlinForce(const ContactState& c, const HertzMindlinParams& p,
                                      Vec3& history) {
  using A = DoubleArithmetic;
  hertz_mindlin_law::Input<A> in;
  in.n = ToTriple(c.normal);
  in.overlap = c.overlap;
  in.r_star = c.effective_radius;
  in.mass = c.effective_mass;
  in.slip = ToTriple(c.slip);
  in.rel = ToTriple(c.relative_velocity);
  in.p = {p.effective_youngs, p.effective_shear, p.damping_factor, p.friction};
  in.contact = true;
  const hertz_mindlin_law::Output<A> out = hertz_mindlin_law::Force<A>(in, ToTriple(history));
  history = ToVec3(out.history);
  ContactForce f;
  f.force = ToVec3(out.force);
  f.tangential = ToVec3(out.tangential);
  f.normal_magnitude = out.fn;
  f.sliding = out.sliding;
  return f;
}

// Clears a contact's tangential history once it has opened. Most open pairs
// hold none already, and reading costs less than dirtying the cache line.
inline void ClearTangentialHistory(Vec3& history) {
  if (history.x != 0.0 || history.y != 0.0 || history.z != 0.0) history = Vec3{};
}

// Elastic energy stored in the normal spring: (2/5) k_n delta^(5/2).
double HertzNormalEnergy(double effective_youngs, double effective_radius, double overlap);

}  // namespace gyrocomp::core
