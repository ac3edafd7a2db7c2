#include "gyrocomp/core/integrator.h"

namespace gyrocomp::core {

void HalfKick(Particles& p, double dt, bool rotation) {
  const double half = 0.5 * dt;
  const std::size_t n = p.local_count();
  for (std::size_t i = 0; i < n; ++i) p.velocity[i] += p.force[i] * (half * p.inv_mass[i]);
  if (!rotation) return;
  for (std::size_t i = 0; i < n; ++i) {
    p.angular_velocity[i] += p.torque[i] * (half * p.inv_inertia[i]);
  }
}

void Drift(Particles& p, double dt) {
  const std::size_t n = p.local_count();
  for (std::size_t i = 0; i < n; ++i) p.position[i] += p.velocity[i] * dt;
}

}  // namespace gyrocomp::core
