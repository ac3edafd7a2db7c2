#include "gyrocomp/core/gradation.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace gyrocomp::core {
namespace {

// Moments of a class whose volume is uniform in ln d over [a, b]: the number
// density is then ~ d^-4, and per unit of volume fraction it holds
// count = (a^-3 - b^-3) / (3 ln(b / a)) / (pi / 6) spheres (as a weight).
struct ClassMoments {
  double count_per_volume = 0.0;  // spheres per m^3 of the class's solid
  double d2_per_volume = 0.0;     // sum of d^2 per m^3 of solid
};

ClassMoments Moments(double a, double b) {
  const double log_ratio = std::log(b / a);
  const double k = 1.0 / (std::numbers::pi / 6.0 * log_ratio);  // density of d^-4, per m^3
  ClassMoments m;
  m.count_per_volume = k * (std::pow(a, -3.0) - std::pow(b, -3.0)) / 3.0;
  m.d2_per_volume = k * (1.0 / a - 1.0 / b);
  return m;
}

}  // namespace

double PercentPassing(const Gradation& g, double size) {
  const std::vector<Sieve>& s = g.sieves;
  if (s.empty()) return 0.0;
  if (size >= s.front().size) return 100.0;
  for (std::size_t k = 1; k < s.size(); ++k) {
    if (size >= s[k].size) {
      const double w = std::log(size / s[k].size) / std::log(s[k - 1].size / s[k].size);
      return s[k].percent_passing + w * (s[k - 1].percent_passing - s[k].percent_passing);
    }
  }
  return s.back().percent_passing;
}

SizeDistribution SimulatedSizes(const Gradation& g) {
  SizeDistribution out;
  const double fines = PercentPassing(g, g.cut);
  out.fines_fraction = fines / 100.0;
  out.min_diameter = g.cut;
  const double coarse = 100.0 - fines;
  double count = 0.0, d2 = 0.0;
  for (std::size_t k = 1; k < g.sieves.size(); ++k) {
    const double upper = g.sieves[k - 1].size;
    const double lower = std::max(g.sieves[k].size, g.cut);
    if (upper <= g.cut) break;
    const double retained = PercentPassing(g, upper) - PercentPassing(g, lower);
    if (!(retained > 0.0)) continue;
    SizeClass c{lower, upper, retained / coarse, 0.0};
    const ClassMoments m = Moments(lower, upper);
    c.number_fraction = c.volume_fraction * m.count_per_volume;  // normalised below
    count += c.number_fraction;
    d2 += c.volume_fraction * m.d2_per_volume;
    if (out.classes.empty()) out.max_diameter = upper;
    out.classes.push_back(c);
  }
  for (SizeClass& c : out.classes) c.number_fraction /= count;
  // Per m^3 of simulated solid: `count` spheres; d32 = 6 V / (pi sum d^2).
  out.mean_volume = 1.0 / count;
  out.sauter_diameter = 6.0 / (std::numbers::pi * d2);
  return out;
}

double DrawDiameter(const SizeDistribution& sizes, Random& rng) {
  const double pick = rng.Uniform();
  const double u = rng.Uniform();
  std::size_t k = 0;
  double below = sizes.classes[0].number_fraction;
  while (pick >= below && k + 1 < sizes.classes.size()) below += sizes.classes[++k].number_fraction;
  const SizeClass& c = sizes.classes[k];
  // Inverse of the d^-4 distribution's CDF on [lower, upper].
  const double a3 = std::pow(c.lower, -3.0), b3 = std::pow(c.upper, -3.0);
  return std::pow(a3 - u * (a3 - b3), -1.0 / 3.0);
}

}  // namespace gyrocomp::core
