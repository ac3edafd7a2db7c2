#include "gyrocomp/core/gyratory_scene.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "scenes/compactor.h"

namespace gyrocomp::core {

using compactor::Compactor;
using compactor::kExpectedSolidFraction;
using compactor::MeanVolume;

std::vector<double> GyratorySnapshotTimes(const GyratorySpec& s) {
  const double horizon =
      s.duration > 0.0
          ? s.duration
          : (s.gyrations > 0.0 && s.gyration_speed > 0.0 ? s.gyrations / s.gyration_speed : 0.0);
  return SnapshotSchedule(s.snapshot_times, s.snapshot_interval, horizon);
}

int GyratoryParticleCount(const GyratorySpec& s) {
  if (s.fill_height <= 0.0) return s.particle_count;
  const double r = 0.5 * GyratoryMoldDiameter(s);
  return static_cast<int>(std::lround(kExpectedSolidFraction * std::numbers::pi * r * r *
                                      s.fill_height / MeanVolume(s)));
}

double GyratoryMoldDiameter(const GyratorySpec& s) {
  return s.mold_diameter > 0.0 ? s.mold_diameter : kDefaultMoldDiameterD * s.mean_diameter;
}

double GyratoryLoadTime(const GyratorySpec& s) {
  if (s.load_time) return *s.load_time;
  return kLoadTimeInertialTimes * s.mean_diameter * std::sqrt(s.material.density / s.pressure);
}

double GyratoryCoreMargin(const GyratorySpec& s) {
  return s.core_margin > 0.0 ? s.core_margin : kDefaultCoreMarginD * s.mean_diameter;
}

double SpecimenSolidFraction(double solids_volume, double mold_diameter, double height,
                             double tilt) {
  const double r = 0.5 * mold_diameter;
  return solids_volume / (std::numbers::pi * r * r * height / std::cos(tilt));
}

TimeScales ComputeTimeScales(const GyratorySpec& s) {
  TimeScales t;
  t.shear_rate = 2.0 * std::numbers::pi * s.tilt * s.gyration_speed;
  t.shear_time = t.shear_rate > 0.0 ? 1.0 / t.shear_rate : INFINITY;
  t.viscous_time = s.lubrication.viscosity / s.pressure;
  t.inertial_time = s.mean_diameter / std::sqrt(s.pressure / s.material.density);
  t.viscous_number = s.lubrication.viscosity * t.shear_rate / s.pressure;
  t.inertial_number = t.shear_rate * s.mean_diameter * std::sqrt(s.material.density / s.pressure);
  return t;
}

GyratoryResult RunGyratory(const GyratorySpec& spec, const GyratoryHooks& hooks,
                           const std::string* resume_from) {
  GyratoryResult result;
  if (spec.gradation) result.fines_volume_fraction = SimulatedSizes(*spec.gradation).fines_fraction;
  Compactor(spec, hooks, result).Run(resume_from);
  return result;
}

}  // namespace gyrocomp::core
