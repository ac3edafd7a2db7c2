#include "walls/wall_candidates.h"

#include <algorithm>
#include <cmath>

namespace gyrocomp::core {

WallCandidates FindWallCandidates(const Wall& wall, const Particles& p, double range,
                                  std::size_t begin, std::size_t end) {
  WallCandidates out;
  out.reference = wall;
  const Vec3 origin = wall.kind == WallKind::kPlane ? wall.point : wall.center;
  double extent = 0.0;
  for (std::size_t i = begin; i < std::min(end, p.size()); ++i) {
    extent = std::max(extent, Norm(p.position[i] - origin) + p.radius[i]);
    if (NearWall(wall, p.position[i], p.radius[i], range)) {
      out.particles.push_back(static_cast<std::uint32_t>(i));
    }
  }
  // Particles drift up to `range` before the list is rebuilt.
  out.extent = extent + range;
  return out;
}

double WallDisplacementBound(const Wall& now, const Wall& then, double extent) {
  if (now.kind != then.kind) return INFINITY;
  if (now.kind == WallKind::kPlane) {
    // A point at distance <= extent from the origin moves by at most the
    // origin's shift plus the normal's turn times the distance.
    return Norm(now.point - then.point) + Norm(now.normal - then.normal) * extent;
  }
  return Norm(now.center - then.center) + Norm(now.axis - then.axis) * extent +
         std::abs(now.radius - then.radius);
}

}  // namespace gyrocomp::core
