// Material properties of particles and walls, and the pair quantities that
// the contact laws use (docs/physics.md section 1).
#pragma once

#include <string>
#include <vector>

namespace gyrocomp::core {

struct Material {
  std::string name = "default";
  double youngs_modulus = 30e9;  // Pa
  double poisson_ratio = 0.2;
  double density = 2650.0;     // kg/m^3
  double friction = 0.2;       // Coulomb coefficient
  double restitution = 0.5;    // normal coefficient of restitution, in (0, 1]
  // Rolling resistance coefficient mu_r (core/contact/rolling_resistance.h);
  // 0: none, the default.
  double rolling_friction = 0.0;
};

// Effective Young's modulus E* of a pair: 1/E* = (1-nu_i^2)/E_i + (1-nu_j^2)/E_j.
double EffectiveYoungsModulus(const Material& a, const Material& b);
// Effective shear modulus G*: 1/G* = 2(2-nu_i)(1+nu_i)/E_i + 2(2-nu_j)(1+nu_j)/E_j.
double EffectiveShearModulus(const Material& a, const Material& b);
// The same against a rigid wall, which adds no compliance: only the
// particle's term, 1/E* = (1-nu^2)/E and 1/G* = 2(2-nu)(1+nu)/E.
double EffectiveYoungsModulusOnRigid(const Material& particle);
double EffectiveShearModulusOnRigid(const Material& particle);
// Shear modulus G = E / (2 (1 + nu)).
double ShearModulus(const Material& m);

// Pair mixing rules where the letter gives none: the geometric mean of the
// two restitution and friction coefficients (equal materials: the value itself).
double PairRestitution(const Material& a, const Material& b);
double PairFriction(const Material& a, const Material& b);
double PairRollingFriction(const Material& a, const Material& b);

}  // namespace gyrocomp::core
