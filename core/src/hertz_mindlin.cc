#include "gyrocomp/core/hertz_mindlin.h"

#include <cmath>

namespace gyrocomp::core {
namespace {
// 2 sqrt(5/6), the prefactor of the Tsuji damping coefficients.
constexpr double kDampingPrefactor = 1.8257418583505538;
}  // namespace

double HertzNormalStiffness(double effective_youngs, double effective_radius) {
  return (4.0 / 3.0) * effective_youngs * std::sqrt(effective_radius);
}

double HertzNormalEnergy(double effective_youngs, double effective_radius, double overlap) {
  if (overlap <= 0.0) return 0.0;
  return 0.4 * HertzNormalStiffness(effective_youngs, effective_radius) * overlap * overlap *
         std::sqrt(overlap);
}

ContactForce HertzMindlinForce(const ContactState& c, const HertzMindlinParams& p,
                               Vec3& history) {
  const Vec3& n = c.normal;
  const double sqrt_rd = std::sqrt(c.effective_radius * c.overlap);

  // Normal: Hertz spring plus damping against the overlap rate, never attractive.
  const double vn = Dot(c.relative_velocity, n);  // < 0 while approaching
  const double sn = 2.0 * p.effective_youngs * sqrt_rd;
  const double kn_delta = (2.0 / 3.0) * sn * c.overlap;  // (4/3) E* sqrt(R*) delta^(3/2)
  const double gamma_n = kDampingPrefactor * p.damping_factor * std::sqrt(sn * c.effective_mass);
  double fn = kn_delta - gamma_n * vn;
  if (fn < 0.0) fn = 0.0;

  ContactForce out;
  out.normal_magnitude = fn;
  out.force = n * fn;
  if (p.friction <= 0.0) {
    history = Vec3{};
    return out;
  }

  // Tangential: keep the history in the current tangent plane at its length.
  const Vec3 vt = c.relative_velocity - n * vn;
  const double h2 = SquaredNorm(history);
  if (h2 > 0.0) {
    Vec3 projected = history - n * Dot(history, n);
    const double p2 = SquaredNorm(projected);
    history = p2 > 0.0 ? projected * std::sqrt(h2 / p2) : Vec3{};
  }
  history += c.slip - n * Dot(c.slip, n);

  const double st = 8.0 * p.effective_shear * sqrt_rd;  // k_t delta^(1/2)
  const double gamma_t = kDampingPrefactor * p.damping_factor * std::sqrt(st * c.effective_mass);
  Vec3 ft = history * (-st) - vt * gamma_t;

  const double limit = p.friction * fn;
  const double ft2 = SquaredNorm(ft);
  if (ft2 > limit * limit) {
    // Gross sliding: the force is mu |F_n| along the trial force, and the
    // spring is shortened so that it alone would give that force.
    if (ft2 > 0.0) {
      ft *= limit / std::sqrt(ft2);
      history = ft * (-1.0 / st);
    } else {
      history = Vec3{};
    }
    out.sliding = true;
  }
  out.tangential = ft;
  out.force += ft;
  return out;
}

}  // namespace gyrocomp::core
