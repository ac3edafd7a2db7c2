// The neighbour list's uniform grid of cells: over the particles' bounding
// box, cells at least one interaction range wide, ordered with z slowest.
// Ranks of a split scene (domain.h) build the same grid from the global box,
// so that a cell, and a layer of cells along z, is the same on every rank.
#pragma once

#include <array>
#include <cstddef>
#include <vector>

#include "gyrocomp/core/vec3.h"

namespace gyrocomp::core {

struct CellGrid {
  Vec3 origin;
  double cell = 1.0;
  std::array<long, 3> dims{1, 1, 1};

  long CellOf(const Vec3& x) const;
  // The cell's layer along z (its index in the slowest dimension).
  long LayerOf(const Vec3& x) const { return CellOf(x) / (dims[0] * dims[1]); }
  long count() const { return dims[0] * dims[1] * dims[2]; }
};

struct Box {
  Vec3 lo, hi;
};
// The bounding box of `positions` (an empty list gives lo > hi).
Box BoundsOf(const std::vector<Vec3>& positions);
// The grid over `box` for `particles` particles with cells at least
// `min_cell` wide; the cells grow where their count would pass about twice
// the particle count (a particle flung far away must not make it huge).
CellGrid MakeCellGrid(const Box& box, std::size_t particles, double min_cell);

}  // namespace gyrocomp::core
