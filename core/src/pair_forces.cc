// The particle-particle force loop over the half neighbour list.
#include <algorithm>
#include <cmath>

#include "gyrocomp/core/simulation.h"

namespace gyrocomp::core {

void Simulation::ComputePairForces(std::size_t row_begin, std::size_t row_end, ForceSink& sink) {
  Particles& p = particles_;
  const double dt = config_.time_step;
  const LubricationParams& lub = config_.lubrication;
  const bool fluid = lub.enabled();
  const auto& offsets = neighbors_.offsets();
  const auto& partners = neighbors_.partners();
  auto& history = neighbors_.history();
  // Dampers see the velocities at the end of the step, springs the mid-step slip.
  const std::vector<Vec3>& vd = predict_velocities_ ? predicted_velocity_ : p.velocity;
  const std::vector<Vec3>& wd =
      predict_velocities_ ? predicted_angular_velocity_ : p.angular_velocity;

  std::vector<Vec3>& force = *sink.force;
  std::vector<Vec3>& torque = *sink.torque;
  for (std::size_t i = row_begin; i < row_end; ++i) {
    const Vec3 xi = p.position[i];
    const double ri = p.radius[i];
    for (std::uint32_t k = offsets[i]; k < offsets[i + 1]; ++k) {
      const std::size_t j = partners[k];
      const Vec3 d = xi - p.position[j];
      const double rsum = ri + p.radius[j];
      const double range = fluid ? rsum + lub.cutoff_max : rsum;
      const double dist2 = SquaredNorm(d);
      if (dist2 >= range * range) {
        history[k] = Vec3{};
        continue;
      }
      const double dist = std::sqrt(dist2);
      const Vec3 normal = d / dist;
      const double overlap = rsum - dist;
      const double rj = p.radius[j];
      const double r_star = ri * rj / rsum;
      const double m_star = 1.0 / (p.inv_mass[i] + p.inv_mass[j]);

      if (overlap > 0.0) {
        const double ai = ri - 0.5 * overlap;
        const double aj = rj - 0.5 * overlap;
        ContactState c;
        c.normal = normal;
        c.overlap = overlap;
        c.slip = (p.velocity[i] - p.velocity[j] -
                  Cross(p.angular_velocity[i] * ai + p.angular_velocity[j] * aj, normal)) *
                 dt;
        c.relative_velocity =
            predict_velocities_
                ? vd[i] - vd[j] - Cross(wd[i] * ai + wd[j] * aj, normal)
                : c.slip / dt;
        c.effective_radius = r_star;
        c.effective_mass = m_star;
        const ContactForce f =
            HertzMindlinForce(c, PairParams(p.material[i], p.material[j]), history[k]);
        force[i] += f.force;
        force[j] -= f.force;
        if (rotation_) {
          const Vec3 t = Cross(f.tangential, normal);
          torque[i] += t * ai;
          torque[j] += t * aj;
        }
        sink.sliding += f.sliding ? 1 : 0;
        const double ratio = overlap / std::min(ri, rj);
        if (ratio > sink.max_overlap_ratio) {
          sink.max_overlap_ratio = ratio;
          sink.max_overlap_particle = p.id[ri <= rj ? i : j];
        }
      } else {
        history[k] = Vec3{};
      }

      if (fluid) {
        const double h = -overlap;
        const double h_eff = EffectiveGap(h, lub);
        const double ai = ri + 0.5 * h_eff;
        const double aj = rj + 0.5 * h_eff;
        LubricationState s;
        s.normal = normal;
        s.gap = h;
        s.relative_velocity = vd[i] - vd[j] - Cross(wd[i] * ai + wd[j] * aj, normal);
        s.effective_radius = r_star;
        const LubricationForce f = LubricationPairForce(s, lub);
        force[i] += f.force;
        force[j] -= f.force;
        const Vec3 t = Cross(f.tangential, normal);
        torque[i] += t * ai;
        torque[j] += t * aj;
      }
    }
  }
}

}  // namespace gyrocomp::core
