#include "gyrocomp/core/restitution.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace gyrocomp::core {
namespace {

// Acceleration of the dimensionless head-on impact: the clamped Hertz force
// with damping c x^(1/4) x', c = sqrt(5) b.
double Acceleration(double x, double v, double c) {
  if (x <= 0.0) return 0.0;
  const double f = x * std::sqrt(x) + c * std::sqrt(std::sqrt(x)) * v;
  return f > 0.0 ? -f : 0.0;
}

}  // namespace

double TsujiDampingFactor(double e) {
  const double l = std::log(e);
  return -l / std::sqrt(l * l + std::numbers::pi * std::numbers::pi);
}

double ClampedHertzRestitution(double b) {
  // RK4 in dimensionless time; the undamped contact lasts about 3.2 units.
  // A small step keeps the error of e near 1e-7 despite the x^(1/4) kink.
  const double c = std::sqrt(5.0) * b;
  const double h = 2e-4;
  double x = 0.0;
  double v = 1.0;
  for (int step = 0; step < 5'000'000; ++step) {
    const double k1x = v, k1v = Acceleration(x, v, c);
    const double k2x = v + 0.5 * h * k1v, k2v = Acceleration(x + 0.5 * h * k1x, k2x, c);
    const double k3x = v + 0.5 * h * k2v, k3v = Acceleration(x + 0.5 * h * k2x, k3x, c);
    const double k4x = v + h * k3v, k4v = Acceleration(x + h * k3x, k4x, c);
    const double x_next = x + h / 6.0 * (k1x + 2 * k2x + 2 * k3x + k4x);
    const double v_next = v + h / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v);
    if (x_next <= 0.0 && step > 0) {
      // Separation: interpolate the exit speed at x = 0 (the force there is 0).
      return -v_next;
    }
    x = x_next;
    v = v_next;
  }
  return 0.0;  // never separated within the horizon: a fully plastic impact
}

double DampingFactorForRestitution(double e) {
  if (e >= 1.0) return 0.0;
  // ClampedHertzRestitution decreases monotonically in b: bisect on the
  // interval around the Tsuji value, which always damps too little.
  double lo = 0.0;
  double hi = std::max(1.0, 4.0 * TsujiDampingFactor(e));
  while (ClampedHertzRestitution(hi) > e && hi < 1e3) hi *= 2.0;
  for (int it = 0; it < 40 && hi - lo > 1e-9 * hi; ++it) {
    const double mid = 0.5 * (lo + hi);
    if (ClampedHertzRestitution(mid) > e) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  return 0.5 * (lo + hi);
}

}  // namespace gyrocomp::core
