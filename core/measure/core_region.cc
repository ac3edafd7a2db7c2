#include "gyrocomp/core/core_region.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

namespace gyrocomp::core {
namespace {

constexpr double kPi = std::numbers::pi;

// Four-point Gauss-Legendre nodes and weights on [-1, 1].
constexpr std::array<double, 4> kNodes = {-0.8611363115940526, -0.3399810435848563,
                                          0.3399810435848563, 0.8611363115940526};
constexpr std::array<double, 4> kWeights = {0.3478548451374538, 0.6521451548625461,
                                            0.6521451548625461, 0.3478548451374538};
// Panels between the kinks of the slice area (below), over the polar angle.
constexpr int kPanels = 8;

// Volume of a sphere of radius r between heights lo and hi, measured from its centre.
double SliceVolume(double r, double lo, double hi) {
  auto primitive = [r](double u) { return r * r * u - u * u * u / 3.0; };
  return kPi * (primitive(hi) - primitive(lo));
}

}  // namespace

double CoreRegion::Volume() const {
  if (empty()) return 0.0;
  return kPi * radius * radius * (z_high - z_low) / axis.z;
}

double DiskIntersectionArea(double a, double b, double distance) {
  const double d = distance;
  if (a <= 0.0 || b <= 0.0 || d >= a + b) return 0.0;
  if (d <= std::abs(a - b)) {
    const double r = std::min(a, b);
    return kPi * r * r;
  }
  const double ca = std::clamp((d * d + a * a - b * b) / (2.0 * d * a), -1.0, 1.0);
  const double cb = std::clamp((d * d + b * b - a * a) / (2.0 * d * b), -1.0, 1.0);
  const double k = (-d + a + b) * (d + a - b) * (d - a + b) * (d + a + b);
  return a * a * std::acos(ca) + b * b * std::acos(cb) - 0.5 * std::sqrt(std::max(0.0, k));
}

double SphereVolumeInRegion(const Vec3& center, double radius, const CoreRegion& region) {
  if (region.empty() || radius <= 0.0) return 0.0;
  const double r = radius;
  const double lo = std::max(region.z_low, center.z - r) - center.z;
  const double hi = std::min(region.z_high, center.z + r) - center.z;
  if (hi <= lo) return 0.0;

  const Vec3& a = region.axis;
  const double sin_tilt = std::sqrt(std::max(0.0, 1.0 - a.z * a.z));
  // The axis at the height of z (its horizontal position moves with z when tilted).
  auto offset_at = [&](double z) {
    const Vec3 on_axis = region.axis_point + a * ((z - region.axis_point.z) / a.z);
    return std::hypot(center.x - on_axis.x, center.y - on_axis.y);
  };
  const double drift = r * sin_tilt / a.z;  // of the axis over +-r in z
  const double offset = offset_at(center.z);
  // The horizontal section is an ellipse, R / cos(theta) along the tilt and
  // R across it. A slice is small against it, so near the sphere it is the
  // circle through the ellipse's point in the sphere's direction phi:
  // R / sqrt(1 - cos^2(phi) sin^2(theta)).
  double section_radius = region.radius;
  const double horizontal = std::hypot(a.x, a.y);
  if (horizontal > 0.0 && offset > 0.0) {
    const Vec3 on_axis = region.axis_point + a * ((center.z - region.axis_point.z) / a.z);
    const double cos_phi =
        ((center.x - on_axis.x) * a.x + (center.y - on_axis.y) * a.y) / (horizontal * offset);
    section_radius = region.radius / std::sqrt(1.0 - cos_phi * cos_phi * sin_tilt * sin_tilt);
  }
  if (offset - r - drift >= section_radius) return 0.0;
  if (offset + r + drift <= section_radius) return SliceVolume(r, lo, hi);

  // The sphere crosses the cylinder: integrate the slices' cut areas over
  // the polar angle u (z = r sin u), which removes the slices' square-root
  // behaviour at the poles. The cut area has kinks where a slice's radius
  // r cos u passes |R - offset| or R + offset (it starts or stops crossing
  // the section); the panels break there (at the centre's offset: the
  // axis moves by r tan(theta) over the sphere, a shift the panels absorb).
  const double u_lo = std::asin(std::clamp(lo / r, -1.0, 1.0));
  const double u_hi = std::asin(std::clamp(hi / r, -1.0, 1.0));
  std::vector<double> breaks = {u_lo, u_hi};
  for (double radius_at_kink : {std::abs(section_radius - offset), section_radius + offset}) {
    if (radius_at_kink >= r) continue;
    const double u = std::acos(radius_at_kink / r);
    for (double b : {-u, u}) {
      if (b > u_lo && b < u_hi) breaks.push_back(b);
    }
  }
  std::sort(breaks.begin(), breaks.end());
  double total = 0.0;
  for (std::size_t i = 0; i + 1 < breaks.size(); ++i) {
    const double h = (breaks[i + 1] - breaks[i]) / kPanels;
    double sum = 0.0;
    for (int p = 0; p < kPanels; ++p) {
      const double mid = breaks[i] + (p + 0.5) * h;
      for (std::size_t k = 0; k < kNodes.size(); ++k) {
        const double u = mid + 0.5 * h * kNodes[k];
        const double slice = r * std::cos(u);
        const double z = center.z + r * std::sin(u);
        sum += kWeights[k] * DiskIntersectionArea(slice, section_radius, offset_at(z)) * slice;
      }
    }
    total += 0.5 * h * sum;
  }
  return total;
}

double SolidsVolumeInRegion(const std::vector<Vec3>& centers, const std::vector<double>& radii,
                            const CoreRegion& region) {
  double total = 0.0;
  for (std::size_t i = 0; i < centers.size() && i < radii.size(); ++i) {
    total += SphereVolumeInRegion(centers[i], radii[i], region);
  }
  return total;
}

}  // namespace gyrocomp::core
