#include "gyrocomp/core/integrator.h"

namespace gyrocomp::core {

void HalfKick(Particles& p, double dt, bool rotation, std::size_t begin, std::size_t end) {
  const double half = 0.5 * dt;
  for (std::size_t i = begin; i < end; ++i) p.velocity[i] += p.force[i] * (half * p.inv_mass[i]);
  if (!rotation) return;
  for (std::size_t i = begin; i < end; ++i) {
    p.angular_velocity[i] += p.torque[i] * (half * p.inv_inertia[i]);
  }
}

void Drift(Particles& p, double dt, std::size_t begin, std::size_t end) {
  for (std::size_t i = begin; i < end; ++i) p.position[i] += p.velocity[i] * dt;
}

}  // namespace gyrocomp::core
