// One particle's position and radius, and its damper velocities, packed
// for the wet vector pass (pair_kernel.h): one aligned load per lane and a
// transpose instead of a gather from each of four arrays. The force pass's
// start writes them from the particles' arrays where that pass runs.
#pragma once

#include "gyrocomp/core/vec3.h"

namespace gyrocomp::core {

struct alignas(32) LaneSite {
  Vec3 x;
  double radius = 0.0;
};
static_assert(sizeof(LaneSite) == 32, "half a cache line: one 256-bit load");

struct alignas(64) LaneDamper {
  Vec3 v;  // the dampers' velocity (predicted, or the velocity itself)
  double v_pad = 0.0;
  Vec3 w;  // and angular velocity
  double w_pad = 0.0;
};
static_assert(sizeof(LaneDamper) == 64, "one cache line: two 256-bit loads");

}  // namespace gyrocomp::core
