// Velocity Verlet for translation and rotation of spheres (isotropic inertia,
// so no gyroscopic term): kick half a step, drift, new forces, kick again.
// The range forms let a thread team split the particles; each particle's
// update is independent, so any split gives the same numbers.
#pragma once

#include <cstddef>

#include "gyrocomp/core/particles.h"

namespace gyrocomp::core {

// v += dt/2 F/m; and w += dt/2 T/I when rotation is on, for [begin, end).
void HalfKick(Particles& p, double dt, bool rotation, std::size_t begin, std::size_t end);
// x += dt v, for [begin, end).
void Drift(Particles& p, double dt, std::size_t begin, std::size_t end);

// Every local particle.
inline void HalfKick(Particles& p, double dt, bool rotation) {
  HalfKick(p, dt, rotation, 0, p.local_count());
}
inline void Drift(Particles& p, double dt) { Drift(p, dt, 0, p.local_count()); }

}  // namespace gyrocomp::core
