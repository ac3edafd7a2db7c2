#include "gyrocomp/core/material.h"

#include <cmath>

namespace gyrocomp::core {

double EffectiveYoungsModulus(const Material& a, const Material& b) {
  const double inv = (1.0 - a.poisson_ratio * a.poisson_ratio) / a.youngs_modulus +
                     (1.0 - b.poisson_ratio * b.poisson_ratio) / b.youngs_modulus;
  return 1.0 / inv;
}

double EffectiveShearModulus(const Material& a, const Material& b) {
  const double inv =
      2.0 * (2.0 - a.poisson_ratio) * (1.0 + a.poisson_ratio) / a.youngs_modulus +
      2.0 * (2.0 - b.poisson_ratio) * (1.0 + b.poisson_ratio) / b.youngs_modulus;
  return 1.0 / inv;
}

double EffectiveYoungsModulusOnRigid(const Material& p) {
  return p.youngs_modulus / (1.0 - p.poisson_ratio * p.poisson_ratio);
}

double EffectiveShearModulusOnRigid(const Material& p) {
  return p.youngs_modulus / (2.0 * (2.0 - p.poisson_ratio) * (1.0 + p.poisson_ratio));
}

double ShearModulus(const Material& m) { return m.youngs_modulus / (2.0 * (1.0 + m.poisson_ratio)); }

double PairRestitution(const Material& a, const Material& b) {
  return a.restitution == b.restitution ? a.restitution : std::sqrt(a.restitution * b.restitution);
}

double PairFriction(const Material& a, const Material& b) {
  return a.friction == b.friction ? a.friction : std::sqrt(a.friction * b.friction);
}

double PairRollingFriction(const Material& a, const Material& b) {
  return a.rolling_friction == b.rolling_friction ? a.rolling_friction
                                                  : std::sqrt(a.rolling_friction * b.rolling_friction);
}

}  // namespace gyrocomp::core
