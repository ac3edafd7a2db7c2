// The lubrication force and torque on one particle, summed apart from the
// contact forces during a force pass (pair_kernel.h says why) and added to
// them after it. One cache line per particle, the pads zero: the vector
// loops add a pair's share to a partner with one load, add and store of
// (-f, 0, t, 0), which gives the same bits as subtracting f and adding t.
#pragma once

#include "gyrocomp/core/vec3.h"

namespace gyrocomp::core {

struct alignas(64) FluidLoad {
  Vec3 force;
  double force_pad = 0.0;  // stays zero
  Vec3 torque;
  double torque_pad = 0.0;  // stays zero
};
static_assert(sizeof(FluidLoad) == 64, "one cache line, the layout the vector loops add");

}  // namespace gyrocomp::core
