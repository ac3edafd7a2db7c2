// Velocity Verlet for translation and rotation of spheres (isotropic inertia,
// so no gyroscopic term): kick half a step, drift, new forces, kick again.
#pragma once

#include "gyrocomp/core/particles.h"

namespace gyrocomp::core {

// v += dt/2 F/m; and w += dt/2 T/I when rotation is on.
void HalfKick(Particles& p, double dt, bool rotation);
// x += dt v.
void Drift(Particles& p, double dt);

}  // namespace gyrocomp::core
