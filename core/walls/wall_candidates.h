// The particles that may touch a wall before the list is next rebuilt, so
// the wall loop visits a layer of particles instead of all of them.
//
// A list holds every particle within `margin` (plus the force's own reach)
// of the wall when it is built. It stays valid while the particles and the
// wall together cannot have closed that margin: particles move at most one
// skin between neighbour rebuilds (half a skin since the pair list was built,
// counted from either end), so with margin = 2 skin the list is rebuilt once
// the wall itself has moved half a skin since the list was made.
#pragma once

#include <cstdint>
#include <vector>

#include "gyrocomp/core/particles.h"
#include "gyrocomp/core/walls.h"

namespace gyrocomp::core {

struct WallCandidates {
  std::vector<std::uint32_t> particles;  // ascending indices
  Wall reference;         // the wall as it was when the list was built
  double extent = 0.0;    // a bound on how far any particle lies from the wall's origin
};

// Every particle of [begin, end) whose surface is within `range` of the
// wall (a split scene's rank: its own particles, not its ghosts).
WallCandidates FindWallCandidates(const Wall& wall, const Particles& particles, double range,
                                  std::size_t begin = 0, std::size_t end = SIZE_MAX);

// A bound on how far any point of the wall surface within `extent` of its
// origin has moved from `then` to `now` (translation, turn of the normal or
// axis, change of radius).
double WallDisplacementBound(const Wall& now, const Wall& then, double extent);

}  // namespace gyrocomp::core
