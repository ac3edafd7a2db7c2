#include "daemon/spec_check.h"

#include <optional>
#include <string>

#include "daemon/service_error.h"
#include "gyrocomp/core/free_scene.h"
#include "gyrocomp/core/gyratory_scene.h"
#include "gyrocomp/core/validation.h"
#include "spec_conversion.h"

namespace gyrocomp::server::daemon {

namespace {

std::string Text(double value) {
  std::string s = std::to_string(value);
  s.erase(s.find_last_not_of('0') + 1);
  if (!s.empty() && s.back() == '.') s.pop_back();
  return s;
}

void CheckLimits(const std::string& what, double particles, double duration,
                 const SpecLimits& limits) {
  if (particles > limits.max_particles) {
    throw LimitError(what + ": " + Text(particles) + " particles exceed this server's limit of " +
                     std::to_string(limits.max_particles));
  }
  if (duration > limits.max_duration_s) {
    throw LimitError(what + ": a duration of " + Text(duration) +
                     " s exceeds this server's limit of " + Text(limits.max_duration_s) + " s");
  }
}

}  // namespace

void CheckJobSpec(const v1::JobSpec& spec, const SpecLimits& limits) {
  switch (spec.scene_case()) {
    case v1::JobSpec::kGyratory: {
      const std::vector<core::Violation> violations = ValidateGyratoryScene(spec.gyratory());
      if (!violations.empty()) throw InvalidArgumentError(violations);
      const core::GyratorySpec core_spec = FromProto(spec.gyratory());
      CheckLimits("gyratory", core::GyratoryParticleCount(core_spec), core_spec.duration, limits);
      return;
    }
    case v1::JobSpec::kFreeScene: {
      const core::FreeSceneSpec core_spec = FromProto(spec.free_scene());
      const std::vector<core::Violation> violations = core::ValidateFreeScene(core_spec);
      if (!violations.empty()) throw InvalidArgumentError(violations);
      const double particles = static_cast<double>(spec.free_scene().particles_size()) +
                               spec.free_scene().random_fill().count();
      CheckLimits("free_scene", particles, spec.free_scene().duration(), limits);
      return;
    }
    case v1::JobSpec::SCENE_NOT_SET:
      break;
  }
  throw InvalidArgumentError({{"spec.scene", "unset", "one of free_scene, gyratory"}});
}

std::vector<v1::JobSpec> SweepPoints(const v1::SweepSpec& sweep) {
  if (!sweep.base().has_gyratory()) {
    throw InvalidArgumentError(
        {{"spec.base.scene", sweep.base().has_free_scene() ? "free_scene" : "unset", "gyratory"}});
  }
  // An empty list keeps the base's value: one "no override" entry.
  auto values = [](const google::protobuf::RepeatedField<double>& list) {
    std::vector<std::optional<double>> out(list.begin(), list.end());
    if (out.empty()) out.push_back(std::nullopt);
    return out;
  };
  std::vector<v1::JobSpec> points;
  for (const std::optional<double>& pressure : values(sweep.pressures_kpa())) {
    for (const std::optional<double>& speed : values(sweep.speeds_rpm())) {
      for (const std::optional<double>& viscosity : values(sweep.viscosities_cp())) {
        v1::JobSpec point = sweep.base();
        v1::GyratoryScene* scene = point.mutable_gyratory();
        if (pressure) scene->set_pressure_kpa(*pressure);
        if (speed) scene->set_speed_rpm(*speed);
        if (viscosity) scene->set_viscosity_cp(*viscosity);
        points.push_back(std::move(point));
      }
    }
  }
  return points;
}

}  // namespace gyrocomp::server::daemon
