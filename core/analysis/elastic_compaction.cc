#include "gyrocomp/core/analysis/elastic_compaction.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include "gyrocomp/core/hertz_mindlin.h"
#include "gyrocomp/core/random.h"

namespace gyrocomp::core::analysis {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// Solid fraction of touching equal spheres in HCP (and FCC).
constexpr double kPhiHcp = std::numbers::pi / (3.0 * std::numbers::sqrt2);
// Three mutually touching neighbours (an equilateral triangle of side
// a = d - delta, circumradius a / sqrt 3) share a point once a / sqrt 3 < r,
// i.e. delta / r > 2 - sqrt 3; below it pairwise inclusion-exclusion is exact.
constexpr double kClosedFormMaxRatio = 2.0 - std::numbers::sqrt3;
// The Monte Carlo needs no such limit; it stops where the overlap is no
// longer a contact (overlap = radius).
constexpr double kMonteCarloMaxRatio = 1.0;

struct Vec3 {
  double x, y, z;
};

// Centres (in units of d, spheres touching) of every HCP site within
// `cutoff` of the site at the origin. All HCP sites are equivalent under the
// space group, so one site's environment is the whole crystal's.
std::vector<Vec3> HcpNeighbours(double cutoff) {
  const double c = std::sqrt(8.0 / 3.0);  // ideal c / a
  const std::array<Vec3, 2> basis = {Vec3{0.0, 0.0, 0.0},
                                     Vec3{0.5, std::numbers::sqrt3 / 6.0, 0.5 * c}};
  std::vector<Vec3> out;
  const int n = static_cast<int>(std::ceil(cutoff)) + 1;
  for (int i = -n; i <= n; ++i) {
    for (int j = -n; j <= n; ++j) {
      for (int k = -n; k <= n; ++k) {
        for (const Vec3& b : basis) {
          const Vec3 v{i + 0.5 * j + b.x, 0.5 * std::numbers::sqrt3 * j + b.y, k * c + b.z};
          const double r2 = v.x * v.x + v.y * v.y + v.z * v.z;
          if (r2 > 1e-12 && r2 < cutoff * cutoff) out.push_back(v);
        }
      }
    }
  }
  return out;
}

}  // namespace

double HertzOverlapUnderPressure(double pressure, double diameter, const Material& m) {
  if (!(pressure >= 0.0) || !(diameter > 0.0) || !std::isfinite(pressure) ||
      !std::isfinite(diameter)) {
    return kNaN;
  }
  const double contact_force = 0.25 * pressure * std::numbers::pi * diameter * diameter;
  const double effective_radius = 0.25 * diameter;  // R* = r / 2 for equal spheres
  const double k_n = HertzNormalStiffness(EffectiveYoungsModulus(m, m), effective_radius);
  return std::pow(contact_force / k_n, 2.0 / 3.0);
}

// Per sphere of radius r, with x = delta / r and a = d - delta = d (1 - x/2)
// the nearest-neighbour distance:
//   cell volume per sphere  a^3 / sqrt 2,
//   lens of two spheres     V_lens = pi (6 r - delta) delta^2 / 12 = V_s (6 - x) x^2 / 16,
//   solid per sphere        V_s - 12 V_lens / 2   (each lens shared by two),
// so phi = phi_hcp (1 - 3 (6 - x) x^2 / 8) / (1 - x/2)^3. Subtracting phi_hcp
// and expanding (1 - x/2)^3 cancels the 1 exactly, which keeps small x accurate:
//   Delta phi = phi_hcp x (3 - 6 x + x^2) / (2 (1 - x/2)^3)  ~  3 phi_hcp delta / d.
double HcpSolidFractionChangeClosedForm(double overlap_ratio) {
  const double x = overlap_ratio;
  if (!(x >= 0.0) || x > kClosedFormMaxRatio) return kNaN;
  const double shrink = 1.0 - 0.5 * x;
  return kPhiHcp * x * (3.0 - 6.0 * x + x * x) / (2.0 * shrink * shrink * shrink);
}

// Estimate the difference directly. Scale the compressed cell back by
// d / (d - delta): the centres sit on the touching HCP lattice and each sphere
// grows to r' = r / (1 - x/2); volume fractions do not change under scaling.
// Then phi(delta) - phi_hcp is the volume fraction of U(r') \ U(r), U(rho) the
// union of radius-rho spheres, and that set lies in the shells r <= |p - c| < r'.
// Sample the shell of one site uniformly; a point counts 1 / m if it is in no
// radius-r sphere and in m shells (so points shared by shells count once):
//   Delta phi = V_shell / V_site * E[w],  V_site = d^3 / sqrt 2.
// Unbiased, and w = 1 except near the contacts, so the relative error is
// small even for tiny overlaps where naive counting in the cell would fail.
MonteCarloEstimate HcpSolidFractionChangeMonteCarlo(double overlap_ratio, std::int64_t samples,
                                                    std::uint64_t seed) {
  MonteCarloEstimate out;
  const double x = overlap_ratio;
  if (!(x >= 0.0) || x > kMonteCarloMaxRatio || samples < 2) {
    out.value = kNaN;
    out.standard_error = std::numeric_limits<double>::infinity();
    return out;
  }
  out.samples = samples;
  if (x == 0.0) return out;  // the shell is empty

  // Units of d: spheres of radius 1/2 touch at distance 1.
  const double r = 0.5;
  const double r_grown = r / (1.0 - 0.5 * x);
  const double r2 = r * r;
  const double r_grown2 = r_grown * r_grown;
  const double r3 = r2 * r;
  const double shell_cubes = r_grown2 * r_grown - r3;
  // Another sphere reaches a point of this shell only if its centre is closer than 2 r'.
  const std::vector<Vec3> neighbours = HcpNeighbours(2.0 * r_grown);

  Random random(seed);
  double sum = 0.0;
  double sum_sq = 0.0;
  for (std::int64_t s = 0; s < samples; ++s) {
    const double rho = std::cbrt(r3 + random.Uniform() * shell_cubes);
    const double cos_theta = 2.0 * random.Uniform() - 1.0;
    const double sin_theta = std::sqrt(std::max(0.0, 1.0 - cos_theta * cos_theta));
    const double azimuth = 2.0 * std::numbers::pi * random.Uniform();
    const Vec3 p{rho * sin_theta * std::cos(azimuth), rho * sin_theta * std::sin(azimuth),
                 rho * cos_theta};
    int shells = 1;
    bool covered = false;
    for (const Vec3& c : neighbours) {
      const double dx = p.x - c.x;
      const double dy = p.y - c.y;
      const double dz = p.z - c.z;
      const double dist2 = dx * dx + dy * dy + dz * dz;
      if (dist2 < r_grown2) {
        if (dist2 < r2) {
          covered = true;
          break;
        }
        ++shells;
      }
    }
    const double w = covered ? 0.0 : 1.0 / shells;
    sum += w;
    sum_sq += w * w;
  }
  const double n = static_cast<double>(samples);
  const double mean = sum / n;
  const double variance = std::max(0.0, (sum_sq - n * mean * mean) / (n - 1.0));
  // V_shell / V_site with V_shell = 4/3 pi (r'^3 - r^3), V_site = 1 / sqrt 2.
  const double scale = (4.0 / 3.0) * std::numbers::pi * shell_cubes * std::numbers::sqrt2;
  out.value = scale * mean;
  out.standard_error = scale * std::sqrt(variance / n);
  return out;
}

ElasticCompaction ComputeElasticCompaction(double pressure, double diameter, const Material& m,
                                           std::int64_t samples, std::uint64_t seed) {
  ElasticCompaction out;
  out.overlap = HertzOverlapUnderPressure(pressure, diameter, m);
  out.overlap_ratio = out.overlap / (0.5 * diameter);
  out.delta_phi = HcpSolidFractionChangeClosedForm(out.overlap_ratio);
  out.monte_carlo = HcpSolidFractionChangeMonteCarlo(out.overlap_ratio, samples, seed);
  return out;
}

}  // namespace gyrocomp::core::analysis
