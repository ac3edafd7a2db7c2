#include "gyrocomp/core/snapshot.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "gyrocomp/core/hertz_mindlin.h"
#include "gyrocomp/core/simulation.h"

namespace gyrocomp::core {
namespace {

std::string WallName(const std::vector<std::string>& names, std::size_t w, const char* kind,
                     int k) {
  if (w < names.size() && !names[w].empty()) return names[w];
  return std::string(kind) + "[" + std::to_string(k) + "]";
}

}  // namespace

Snapshot CaptureSnapshot(const Simulation& sim, const std::vector<std::string>& wall_names) {
  const Particles& p = sim.particles();
  const std::size_t n = p.size();
  Snapshot s;
  s.engine_time = s.time = s.scheduled_time = sim.time();
  s.step = sim.step_count();

  // Id order, whatever order the neighbour list keeps the arrays in.
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return p.id[a] < p.id[b]; });
  std::vector<std::uint32_t> slot(n);
  for (std::size_t k = 0; k < n; ++k) slot[order[k]] = static_cast<std::uint32_t>(k);
  s.id.resize(n);
  s.radius.resize(n);
  s.position.resize(n);
  s.velocity.resize(n);
  s.angular_velocity.resize(n);
  s.force.resize(n);
  s.coordination.assign(n, 0);
  Vec3 centroid;
  double r_max = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t i = order[k];
    s.id[k] = p.id[i];
    s.radius[k] = p.radius[i];
    s.position[k] = p.position[i];
    s.velocity[k] = p.velocity[i];
    s.angular_velocity[k] = p.angular_velocity[i];
    s.force[k] = p.force[i];
    centroid += p.position[i];
    r_max = std::max(r_max, p.radius[i]);
  }
  if (n > 0) centroid = centroid / static_cast<double>(n);

  // The touching pairs, as observables.cc counts them.
  const NeighborList& list = sim.neighbor_list();
  for (std::size_t i = 0; i < n; ++i) {
    for (std::uint32_t e = list.offsets()[i]; e < list.offsets()[i + 1]; ++e) {
      const std::size_t j = list.partners()[e];
      const double rsum = p.radius[i] + p.radius[j];
      const double overlap = rsum - Norm(p.position[i] - p.position[j]);
      if (overlap <= 0.0) continue;
      const double r_star = p.radius[i] * p.radius[j] / rsum;
      const HertzMindlinParams& params = sim.PairParams(p.material[i], p.material[j]);
      const double f = HertzNormalStiffness(params.effective_youngs, r_star) * overlap *
                       std::sqrt(overlap);
      std::uint32_t a = slot[i], b = slot[j];
      if (a > b) std::swap(a, b);
      s.contacts.push_back({a, b, f});
      ++s.coordination[a];
      ++s.coordination[b];
    }
  }
  std::sort(s.contacts.begin(), s.contacts.end(), [](const SnapshotContact& x, const SnapshotContact& y) {
    return x.first != y.first ? x.first < y.first : x.second < y.second;
  });

  // Geometry: cylinders first (the planes' discs cover them).
  const std::vector<Wall>& walls = sim.walls();
  double cover = 0.0;
  int planes = 0, cylinders = 0;
  for (std::size_t w = 0; w < walls.size(); ++w) {
    const Wall& wall = walls[w];
    if (wall.kind != WallKind::kCylinder) continue;
    SnapshotCylinder c;
    c.name = WallName(wall_names, w, "cylinder", cylinders++);
    c.center = wall.center;
    c.axis = Normalized(wall.axis);
    c.radius = wall.radius;
    // Drawn between the planes across it, else around the particles.
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (const Wall& other : walls) {
      if (other.kind != WallKind::kPlane) continue;
      const double across = Dot(c.axis, other.normal);
      if (std::abs(across) < 0.5) continue;
      const double along = Dot(other.point - c.center, other.normal) / across;
      lo = std::min(lo, along);
      hi = std::max(hi, along);
    }
    if (!(hi > lo)) {
      lo = std::numeric_limits<double>::infinity();
      hi = -lo;
      for (std::size_t k = 0; k < n; ++k) {
        const double along = Dot(s.position[k] - c.center, c.axis);
        lo = std::min(lo, along - r_max);
        hi = std::max(hi, along + r_max);
      }
      if (n == 0) lo = hi = 0.0;
    }
    c.bottom = lo;
    c.top = hi;
    cover = std::max(cover, c.radius);
    s.cylinders.push_back(c);
  }
  if (cover == 0.0) {
    for (std::size_t k = 0; k < n; ++k) {
      cover = std::max(cover, Norm(s.position[k] - centroid) + s.radius[k]);
    }
  }
  for (std::size_t w = 0; w < walls.size(); ++w) {
    const Wall& wall = walls[w];
    if (wall.kind != WallKind::kPlane) continue;
    SnapshotPlane d;
    d.name = WallName(wall_names, w, "plane", planes++);
    d.normal = Normalized(wall.normal);
    // Centred where the first cylinder's axis crosses it, else under the particles.
    Vec3 centre = centroid;
    Vec3 direction = d.normal;
    if (!s.cylinders.empty()) {
      centre = s.cylinders.front().center;
      direction = s.cylinders.front().axis;
    }
    const double across = Dot(direction, d.normal);
    if (std::abs(across) > 1e-6) {
      d.point = centre + direction * (Dot(wall.point - centre, d.normal) / across);
    } else {
      d.point = centre - d.normal * Dot(centre - wall.point, d.normal);
    }
    d.radius = 1.05 * cover;
    s.planes.push_back(d);
  }
  return s;
}

std::vector<double> SnapshotSchedule(const std::vector<double>& times, double interval,
                                     double horizon) {
  std::vector<double> out(times);
  if (interval > 0.0) {
    for (int k = 0; k < kMaxSnapshots; ++k) {
      const double t = k * interval;
      if (horizon > 0.0 && t > horizon * (1.0 + 1e-12)) break;
      out.push_back(t);
    }
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end(),
                        [](double a, double b) { return std::abs(a - b) <= 1e-12 * std::max(std::abs(a), std::abs(b)); }),
            out.end());
  if (out.size() > static_cast<std::size_t>(kMaxSnapshots)) out.resize(kMaxSnapshots);
  return out;
}

}  // namespace gyrocomp::core
