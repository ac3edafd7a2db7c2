#include "daemon/spec_check.h"

#include <algorithm>
#include <optional>
#include <sstream>
#include <string>

#include "daemon/job_cost.h"
#include "daemon/service_error.h"
#include "gyrocomp/core/free_scene.h"
#include "gyrocomp/core/gyratory_scene.h"
#include "gyrocomp/core/validation.h"
#include "spec_conversion.h"

namespace gyrocomp::server::daemon {

namespace {

// Three significant digits: an estimate claims no more.
std::string Text(double value) {
  std::ostringstream out;
  out.precision(3);
  out << value;
  return out.str();
}

void CheckLimits(const std::string& what, const JobCost& cost, const SpecLimits& limits) {
  if (cost.particles > limits.max_particles) {
    throw LimitError(what + ": " + Text(cost.particles) +
                     " particles exceed this server's limit of " +
                     std::to_string(limits.max_particles) + " (max-particles)");
  }
  if (cost.simulated_time > limits.max_duration_s) {
    throw LimitError(
        what + ": " + Text(cost.simulated_time) + " simulated s" +
        (what == "gyratory" ? " (settle_max_time + tilt_time + stage IV from duration or "
                              "gyrations / speed)"
                            : "") +
        " exceed this server's limit of " + Text(limits.max_duration_s) + " s (max-duration-s)");
  }
  if (!(cost.particle_steps <= limits.max_particle_steps)) {
    throw LimitError(what + ": an estimated " + Text(cost.particle_steps) + " particle-steps (" +
                     Text(cost.particles) + " particles x " + Text(cost.steps) +
                     " steps, at a time step of " + Text(cost.time_step) +
                     " s) exceed this server's limit of " + Text(limits.max_particle_steps) +
                     " (max-particle-steps); a larger time_step or rayleigh_fraction, or a "
                     "shorter run, costs less");
  }
  if (!(cost.result_rows <= static_cast<double>(limits.max_result_rows))) {
    throw LimitError(
        what + ": an estimated " + Text(cost.result_rows) +
        " result rows exceed this server's limit of " + std::to_string(limits.max_result_rows) +
        (what == "gyratory" ? " (max-result-rows; a snapshot counts a row per particle); a longer "
                              "sample_interval gives fewer samples, fewer snapshots fewer rows"
                            : " (max-result-rows; a snapshot counts a row per particle); fewer "
                              "trajectory_particles or snapshots, or a longer trajectory_interval, "
                              "give fewer states"));
  }
}

double StageFourCap(const core::GyratorySpec& s, const SpecLimits& limits) {
  return std::max(0.0, limits.max_duration_s - (s.settle_max_time + s.tilt_time));
}

bool TargetOnly(const v1::GyratoryScene& g) {
  return g.target_solid_fraction() > 0 && !(g.duration() > 0) && !(g.gyrations() > 0);
}

// Whether a material of the scene has rolling resistance, which the
// engine runs (as a contact model) on one rank only.
bool HasRollingFriction(const v1::JobSpec& spec) {
  if (spec.has_gyratory()) return spec.gyratory().material().rolling_friction() > 0;
  for (const v1::Material& m : spec.free_scene().materials()) {
    if (m.rolling_friction() > 0) return true;
  }
  return false;
}

// JobSpec.ranks: 1 to max_ranks_per_job, whatever the scene (the engine
// splits a free scene over ranks as it does a gyratory one), and 1 with
// rolling resistance (else every rank would fail at its start). Below 1 is
// a violation, listed with the scene's; above the server's limit, a LimitError.
std::optional<core::Violation> RanksViolation(const v1::JobSpec& spec, const SpecLimits& limits) {
  if (!spec.has_ranks()) return std::nullopt;
  const int ranks = spec.ranks();
  if (ranks < 1) {
    return core::Violation{
        "ranks", std::to_string(ranks),
        "1 to " + std::to_string(limits.max_ranks_per_job) + " (this server's max-ranks-per-job)"};
  }
  if (ranks > 1 && HasRollingFriction(spec)) {
    return core::Violation{"ranks", std::to_string(ranks),
                           "1 with a material's rolling_friction > 0 (contact models run on one "
                           "rank only)"};
  }
  return std::nullopt;
}

void CheckRanksLimit(const v1::JobSpec& spec, const SpecLimits& limits) {
  if (JobRanks(spec) > limits.max_ranks_per_job) {
    throw LimitError(
        "ranks: " + std::to_string(JobRanks(spec)) + " MPI ranks exceed this server's limit of " +
        std::to_string(limits.max_ranks_per_job) + " per job (max-ranks-per-job; allowed: 1 to " +
        std::to_string(limits.max_ranks_per_job) + ")");
  }
}

}  // namespace

v1::JobSpec AdmittedSpec(const v1::JobSpec& spec, const SpecLimits& limits) {
  if (!spec.has_gyratory() || !TargetOnly(spec.gyratory())) return spec;
  v1::JobSpec admitted = spec;
  admitted.mutable_gyratory()->set_duration(StageFourCap(FromProto(spec.gyratory()), limits));
  return admitted;
}

void CheckJobSpec(const v1::JobSpec& spec, const SpecLimits& limits) {
  switch (spec.scene_case()) {
    case v1::JobSpec::kGyratory: {
      std::vector<core::Violation> violations = ValidateGyratoryScene(spec.gyratory());
      if (auto ranks = RanksViolation(spec, limits)) violations.push_back(std::move(*ranks));
      if (!violations.empty()) throw InvalidArgumentError(violations);
      CheckRanksLimit(spec, limits);
      const core::GyratorySpec core_spec = FromProto(spec.gyratory());
      CheckLimits("gyratory", EstimateGyratoryCost(core_spec, StageFourCap(core_spec, limits)),
                  limits);
      return;
    }
    case v1::JobSpec::kFreeScene: {
      const core::FreeSceneSpec core_spec = FromProto(spec.free_scene());
      std::vector<core::Violation> violations = core::ValidateFreeScene(core_spec);
      if (auto ranks = RanksViolation(spec, limits)) violations.push_back(std::move(*ranks));
      if (!violations.empty()) throw InvalidArgumentError(violations);
      CheckRanksLimit(spec, limits);
      CheckLimits("free_scene", EstimateFreeSceneCost(core_spec), limits);
      return;
    }
    case v1::JobSpec::SCENE_NOT_SET:
      break;
  }
  throw InvalidArgumentError({{"spec.scene", "unset", "one of free_scene, gyratory"}});
}

double SweepPointCount(const v1::SweepSpec& sweep) {
  const auto axis = [](int size) { return static_cast<double>(std::max(size, 1)); };
  return axis(sweep.pressures_kpa_size()) * axis(sweep.speeds_rpm_size()) *
         axis(sweep.viscosities_cp_size()) * axis(sweep.seeds_size());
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
  std::vector<std::optional<std::uint64_t>> seeds(sweep.seeds().begin(), sweep.seeds().end());
  if (seeds.empty()) seeds.push_back(std::nullopt);
  std::vector<v1::JobSpec> points;
  for (const std::optional<double>& pressure : values(sweep.pressures_kpa())) {
    for (const std::optional<double>& speed : values(sweep.speeds_rpm())) {
      for (const std::optional<double>& viscosity : values(sweep.viscosities_cp())) {
        for (const std::optional<std::uint64_t>& seed : seeds) {
          v1::JobSpec point = sweep.base();
          v1::GyratoryScene* scene = point.mutable_gyratory();
          if (pressure) scene->set_pressure_kpa(*pressure);
          if (speed) scene->set_speed_rpm(*speed);
          if (viscosity) scene->set_viscosity_cp(*viscosity);
          if (seed) scene->set_seed(*seed);
          points.push_back(std::move(point));
        }
      }
    }
  }
  return points;
}

}  // namespace gyrocomp::server::daemon
