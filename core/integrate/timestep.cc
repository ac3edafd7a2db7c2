#include "gyrocomp/core/timestep.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "gyrocomp/core/hertz_mindlin.h"

namespace gyrocomp::core {

double RayleighTime(double radius, const Material& m) {
  return std::numbers::pi * radius * std::sqrt(m.density / ShearModulus(m)) /
         (0.1631 * m.poisson_ratio + 0.8766);
}

double HertzPeakOverlap(double e_star, double r_star, double m_star, double v) {
  return std::pow(15.0 * m_star * v * v / (16.0 * e_star * std::sqrt(r_star)), 0.4);
}

double HertzContactDuration(double e_star, double r_star, double m_star, double v) {
  // t_c = 2 (delta_max / v) int_0^1 (1 - x^(5/2))^(-1/2) dx; the integral is
  // (2/5) B(2/5, 1/2) = 1.4716...
  const double integral = 0.4 * std::tgamma(0.4) * std::tgamma(0.5) / std::tgamma(0.9);
  return 2.0 * integral * HertzPeakOverlap(e_star, r_star, m_star, v) / v;
}

double StepsPerImpact(double restitution) {
  if (restitution >= kStepsPerContactRestitution) return kStepsPerContact;
  return kStepsPerContact * std::pow(kStepsPerContactRestitution / restitution, 0.9);
}

TimeStepLimits ChooseTimeStep(const TimeStepInputs& in) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  TimeStepLimits out;
  out.rayleigh = kInf;
  out.impact = kInf;
  out.loaded = kInf;
  out.lubrication = kInf;
  const double r = in.min_radius;
  for (const Material& m : in.materials) {
    out.rayleigh = std::min(out.rayleigh, in.rayleigh_fraction * RayleighTime(r, m));
    // The stiffest, lightest pair: two of the smallest spheres.
    const double e_star = EffectiveYoungsModulus(m, m);
    const double r_star = 0.5 * r;
    const double m_star = 0.5 * m.density * (4.0 / 3.0) * std::numbers::pi * r * r * r;
    if (in.impact_speed > 0.0) {
      out.impact = std::min(out.impact, HertzContactDuration(e_star, r_star, m_star,
                                                             in.impact_speed) /
                                            StepsPerImpact(m.restitution));
      // The smallest sphere on each wall: R* = R, m* = m.
      for (const WallStepInput& w : in.walls) {
        const double wall_e_star = w.rigid ? EffectiveYoungsModulusOnRigid(m)
                                           : EffectiveYoungsModulus(m, w.material);
        const double duration =
            HertzContactDuration(wall_e_star, r, 2.0 * m_star, in.impact_speed);
        out.impact =
            std::min(out.impact, duration / StepsPerImpact(PairRestitution(m, w.material)));
      }
    }
    if (in.contact_force > 0.0) {
      const double kn = HertzNormalStiffness(e_star, r_star);
      const double delta = std::pow(in.contact_force / kn, 2.0 / 3.0);
      const double tangent = 1.5 * kn * std::sqrt(delta);
      const double period = 2.0 * std::numbers::pi * std::sqrt(m_star / tangent);
      out.loaded = std::min(out.loaded, period / kStepsPerContact);
    }
    if (in.lubrication.enabled()) {
      const double c = in.max_lubricated_neighbours * LubricationMaxDamping(r_star, in.lubrication);
      out.lubrication = std::min(out.lubrication, 0.5 * (2.0 * m_star / c));
    }
  }
  out.time_step = out.rayleigh;
  out.binding = "rayleigh";
  auto bind = [&](double limit, const char* name) {
    if (limit < out.time_step) {
      out.time_step = limit;
      out.binding = name;
    }
  };
  bind(out.impact, "impact");
  bind(out.loaded, "loaded");
  bind(out.lubrication, "lubrication");
  return out;
}

}  // namespace gyrocomp::core
