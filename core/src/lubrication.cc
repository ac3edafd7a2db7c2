#include "gyrocomp/core/lubrication.h"

#include <cmath>
#include <numbers>

namespace gyrocomp::core {

LubricationForce LubricationPairForce(const LubricationState& s, const LubricationParams& p) {
  LubricationForce out;
  if (!p.enabled() || s.gap >= p.cutoff_max) return out;
  const double h = EffectiveGap(s.gap, p);
  const double r = s.effective_radius;
  const double six_pi_eta = 6.0 * std::numbers::pi * p.viscosity;

  const double dh_dt = Dot(s.relative_velocity, s.normal);
  out.force = s.normal * (-six_pi_eta * r * r * dh_dt / h);

  double bracket = (8.0 / 15.0) * std::log(r / h) + 0.9588;
  if (bracket < 0.0) bracket = 0.0;
  const Vec3 vt = s.relative_velocity - s.normal * dh_dt;
  out.tangential = vt * (-six_pi_eta * r * bracket);
  out.force += out.tangential;
  return out;
}

double LubricationMaxDamping(double effective_radius, const LubricationParams& p) {
  if (!p.enabled()) return 0.0;
  return 6.0 * std::numbers::pi * p.viscosity * effective_radius * effective_radius /
         p.cutoff_min;
}

}  // namespace gyrocomp::core
