// The particle-wall force loop: every particle against every wall (walls
// are few; no list needed). Accumulates each wall's load for the servo.
#include <algorithm>
#include <cmath>

#include "gyrocomp/core/simulation.h"

namespace gyrocomp::core {

void Simulation::ComputeWallForces() {
  Particles& p = particles_;
  const double dt = config_.time_step;
  const LubricationParams& lub = config_.lubrication;
  const bool fluid = lub.enabled() && lub.walls;
  const std::size_t n = p.size();
  // Dampers see the velocities at the end of the step, springs the mid-step slip.
  const std::vector<Vec3>& vd = predict_velocities_ ? predicted_velocity_ : p.velocity;
  const std::vector<Vec3>& wd =
      predict_velocities_ ? predicted_angular_velocity_ : p.angular_velocity;

  for (std::size_t w = 0; w < walls_.size(); ++w) {
    Wall& wall = walls_[w];
    std::vector<Vec3>& history = wall_history_[w];
    Vec3 load;
    double normal_load = 0.0;
    double stiffness = 0.0;
    int contacts = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const double ri = p.radius[i];
      if (!NearWall(wall, p.position[i], ri, fluid ? lub.cutoff_max : 0.0)) {
        history[i] = Vec3{};
        continue;
      }
      const WallContact wc = SphereWallContact(wall, p.position[i], ri);
      if (wc.overlap <= 0.0) {
        history[i] = Vec3{};
        if (!fluid || wc.gap >= lub.cutoff_max) continue;
      }
      Vec3 force;
      if (wc.overlap > 0.0) {
        // The contact point lies on the wall surface: lever arm R - delta.
        const double ai = ri - wc.overlap;
        const HertzMindlinParams& params = WallParams(p.material[i], w);
        ContactState c;
        c.normal = wc.normal;
        c.overlap = wc.overlap;
        c.slip = (p.velocity[i] - Cross(p.angular_velocity[i] * ai, wc.normal) - wc.wall_velocity) *
                 dt;
        c.relative_velocity = vd[i] - Cross(wd[i] * ai, wc.normal) - wc.wall_velocity;
        c.effective_radius = ri;
        c.effective_mass = p.Mass(i);
        const ContactForce f = HertzMindlinForce(c, params, history[i]);
        force = f.force;
        if (rotation_) p.torque[i] += Cross(f.tangential, wc.normal) * ai;
        sliding_contacts_ += f.sliding ? 1 : 0;
        // dF/d(delta) of the Hertz spring: 2 E* sqrt(R delta).
        stiffness += 2.0 * params.effective_youngs * std::sqrt(ri * wc.overlap);
        ++contacts;
        const double ratio = wc.overlap / ri;
        if (ratio > max_overlap_ratio_) {
          max_overlap_ratio_ = ratio;
          max_overlap_particle_ = p.id[i];
        }
      }
      if (fluid) {
        const double h_eff = EffectiveGap(wc.gap, lub);
        const double ai = ri + 0.5 * h_eff;
        LubricationState s;
        s.normal = wc.normal;
        s.gap = wc.gap;
        s.relative_velocity = vd[i] - Cross(wd[i] * ai, wc.normal) - wc.wall_velocity;
        s.effective_radius = ri;
        const LubricationForce f = LubricationPairForce(s, lub);
        force += f.force;
        p.torque[i] += Cross(f.tangential, wc.normal) * ai;
      }
      p.force[i] += force;
      load -= force;
      normal_load += Dot(force, wc.normal);
    }
    wall.load = load;
    wall.normal_load = normal_load;
    wall.contact_stiffness = stiffness;
    wall.contacts = contacts;
  }
}

}  // namespace gyrocomp::core
