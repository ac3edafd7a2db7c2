#include "gyrocomp/core/insertion.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <unordered_map>

namespace gyrocomp::core {
namespace {

// Sparse hash grid of placed spheres, cell = largest diameter.
class PlacementGrid {
 public:
  explicit PlacementGrid(double cell) : cell_(cell) {}

  void Insert(const InsertedSphere& s, std::size_t index) {
    cells_[Key(s.position)].push_back(index);
  }

  bool Overlaps(const InsertedSphere& s, const std::vector<InsertedSphere>& all) const {
    const long cx = Coord(s.position.x), cy = Coord(s.position.y), cz = Coord(s.position.z);
    for (long dz = -1; dz <= 1; ++dz) {
      for (long dy = -1; dy <= 1; ++dy) {
        for (long dx = -1; dx <= 1; ++dx) {
          auto it = cells_.find(Pack(cx + dx, cy + dy, cz + dz));
          if (it == cells_.end()) continue;
          for (std::size_t k : it->second) {
            const double reach = s.radius + all[k].radius;
            if (SquaredNorm(s.position - all[k].position) < reach * reach) return true;
          }
        }
      }
    }
    return false;
  }

 private:
  long Coord(double v) const { return static_cast<long>(std::floor(v / cell_)); }
  static std::uint64_t Pack(long x, long y, long z) {
    auto u = [](long v) { return static_cast<std::uint64_t>(v + (1L << 20)) & 0x1FFFFF; };
    return (u(x) << 42) | (u(y) << 21) | u(z);
  }
  std::uint64_t Key(const Vec3& p) const { return Pack(Coord(p.x), Coord(p.y), Coord(p.z)); }

  double cell_;
  std::unordered_map<std::uint64_t, std::vector<std::size_t>> cells_;
};

Vec3 DrawCentre(const InsertionRegion& region, double r, Random& rng) {
  if (region.kind == InsertionRegion::Kind::kBox) {
    return {rng.Uniform(region.min.x + r, region.max.x - r),
            rng.Uniform(region.min.y + r, region.max.y - r),
            rng.Uniform(region.min.z + r, region.max.z - r)};
  }
  // Uniform over the disc of radius (R - r): sqrt for the radial coordinate.
  const double rho = (region.radius - r) * std::sqrt(rng.Uniform());
  const double phi = 2.0 * std::numbers::pi * rng.Uniform();
  const double z = rng.Uniform(region.base_center.z + r, region.base_center.z + region.height - r);
  return {region.base_center.x + rho * std::cos(phi), region.base_center.y + rho * std::sin(phi), z};
}

// Random sequential addition; next_radius() is called once per sphere,
// before its centre is drawn (the uniform fill's draw order).
template <typename NextRadius>
InsertionResult Insert(int count, double largest_radius, NextRadius next_radius,
                       const InsertionRegion& region, Random& rng,
                       const std::vector<InsertedSphere>& existing, int max_attempts_per_sphere) {
  double largest = largest_radius;
  for (const auto& s : existing) largest = std::max(largest, s.radius);
  PlacementGrid grid(2.0 * largest);
  std::vector<InsertedSphere> all = existing;
  for (std::size_t k = 0; k < all.size(); ++k) grid.Insert(all[k], k);

  InsertionResult result;
  for (int placed = 0; placed < count; ++placed) {
    const double r = next_radius(placed);
    bool ok = false;
    for (int attempt = 0; attempt < max_attempts_per_sphere && !ok; ++attempt) {
      InsertedSphere s{DrawCentre(region, r, rng), r};
      if (!grid.Overlaps(s, all)) {
        grid.Insert(s, all.size());
        all.push_back(s);
        result.spheres.push_back(s);
        ok = true;
      }
    }
    if (!ok) {
      result.message = "placed " + std::to_string(placed) + " of " + std::to_string(count) +
                       " spheres: the region is too small for a random loose fill";
      return result;
    }
  }
  result.complete = true;
  return result;
}

}  // namespace

InsertionResult InsertRandomSpheres(int count, double radius_min, double radius_max,
                                    const InsertionRegion& region, Random& rng,
                                    const std::vector<InsertedSphere>& existing,
                                    int max_attempts_per_sphere) {
  return Insert(
      count, radius_max, [&](int) { return rng.Uniform(radius_min, radius_max); }, region, rng,
      existing, max_attempts_per_sphere);
}

InsertionResult InsertRandomSpheres(const std::vector<double>& radii, const InsertionRegion& region,
                                    Random& rng, const std::vector<InsertedSphere>& existing,
                                    int max_attempts_per_sphere) {
  double largest = 0.0;
  for (double r : radii) largest = std::max(largest, r);
  return Insert(
      static_cast<int>(radii.size()), largest, [&](int k) { return radii[k]; }, region, rng,
      existing, max_attempts_per_sphere);
}

}  // namespace gyrocomp::core
