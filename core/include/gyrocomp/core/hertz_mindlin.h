// The Hertz-Mindlin contact law with Tsuji-type damping and Coulomb friction
// (PHYSICS.md section 2), as a pure kernel: one pair's state in, its force out.
#pragma once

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
double HertzNormalStiffness(double effective_youngs, double effective_radius);

// Computes the contact force on i and advances the tangential displacement
// history by one step: the history is rotated into the current tangent plane
// (keeping its length), incremented by the tangential part of the slip, and
// scaled back when the Coulomb limit is exceeded so the spring alone gives
// mu |F_n|.
ContactForce HertzMindlinForce(const ContactState& c, const HertzMindlinParams& p,
                               Vec3& tangential_history);

// Elastic energy stored in the normal spring: (2/5) k_n delta^(5/2).
double HertzNormalEnergy(double effective_youngs, double effective_radius, double overlap);

}  // namespace gyrocomp::core
