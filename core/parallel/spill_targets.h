// Where a threaded force pass's block of rows puts the forces on particles
// past its own rows (its partners in later blocks): buffers of its own,
// added to those particles in block order after the pass, so that the sums
// do not depend on which thread ran which block.
#pragma once

#include <cstddef>
#include <cstdint>

#include "parallel/fluid_load.h"
#include "gyrocomp/core/vec3.h"

namespace gyrocomp::core {

struct SpillTargets {
  std::size_t from = SIZE_MAX;  // the first particle past the rows (SIZE_MAX: none)
  Vec3* force = nullptr;
  Vec3* torque = nullptr;
  FluidLoad* fluid = nullptr;  // with lubrication
};

}  // namespace gyrocomp::core
