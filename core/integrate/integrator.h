// Velocity Verlet for translation and rotation of spheres (isotropic inertia,
// so no gyroscopic term): kick half a step, drift, new forces, kick again.
// The range forms let a thread team split the particles; each particle's
// update is independent, so any split gives the same numbers. With AVX2
// they run four spheres at a time, with the same operations (same bits).
#pragma once

#include <cstddef>

#include "gyrocomp/core/particles.h"

namespace gyrocomp::core {

// v += dt/2 F/m; and w += dt/2 T/I when rotation is on, for [begin, end).
void HalfKick(Particles& p, double dt, bool rotation, std::size_t begin, std::size_t end);
// The velocities half a step on, v + dt/2 F/m and (with rotation, else w)
// w + dt/2 T/I, written to velocity and angular_velocity, for [begin, end).
void PredictVelocities(const Particles& p, double dt, bool rotation, Vec3* velocity,
                       Vec3* angular_velocity, std::size_t begin, std::size_t end);
// force = m g and torque = 0, for [begin, end): the start of a force pass.
void ResetForces(Particles& p, const Vec3& gravity, std::size_t begin, std::size_t end);
// x += dt v, for [begin, end).
void Drift(Particles& p, double dt, std::size_t begin, std::size_t end);

// Every local particle.
inline void HalfKick(Particles& p, double dt, bool rotation) {
  HalfKick(p, dt, rotation, 0, p.local_count());
}
inline void Drift(Particles& p, double dt) { Drift(p, dt, 0, p.local_count()); }

}  // namespace gyrocomp::core
