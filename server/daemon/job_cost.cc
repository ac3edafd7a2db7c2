#include "daemon/job_cost.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "gyrocomp/core/snapshot.h"
#include "gyrocomp/core/timestep.h"

namespace gyrocomp::server::daemon {

namespace {

constexpr double kGravity = 9.81;
// As gyratory_scene.cc: the fill's solid fraction when it sizes the fill
// height, and its retries (a fill that jams is tried again 1.3 times
// taller, five times at most). The tallest fill falls fastest and so has
// the smallest step: assuming it bounds the steps from above.
constexpr double kFillSolidFraction = 0.3;
constexpr double kTallestFillFactor = 1.3 * 1.3 * 1.3 * 1.3 * 1.3;
// Settling checks its end every 2 ms of simulated time, so it may overrun
// settle_max_time by that much.
constexpr double kSettleCheckInterval = 2e-3;

// Steps to cover `time` at `step`: infinite for a step that is not positive
// or finite, so such a job is refused rather than admitted for free.
double Steps(double time, double step) {
  if (time <= 0.0) return 0.0;
  if (!(step > 0.0) || !std::isfinite(step)) return std::numeric_limits<double>::infinity();
  return std::ceil(time / step);
}

// Stage IV's length in simulated seconds: the first stop criterion that is set.
double StageFourTime(const core::GyratorySpec& s, double cap) {
  double time = std::numeric_limits<double>::infinity();
  if (s.duration > 0.0) time = std::min(time, s.duration);
  if (s.gyrations > 0.0) {
    time = std::min(time, s.gyration_speed > 0.0 ? s.gyrations / s.gyration_speed
                                                 : std::numeric_limits<double>::infinity());
  }
  // target_solid_fraction alone may never be reached: the server's cap.
  if (!std::isfinite(time)) time = cap;
  return time;
}

}  // namespace

JobCost EstimateGyratoryCost(const core::GyratorySpec& s, double stage_four_cap) {
  JobCost cost;
  const int n = core::GyratoryParticleCount(s);
  cost.particles = n;
  const double d = s.mean_diameter;
  double r_min = 0.5 * (1.0 - s.size_spread) * d;
  double r_max = 0.5 * (1.0 + s.size_spread) * d;
  const double a = 2.0 * r_min;
  const double b = 2.0 * r_max;
  const double mean_cube = b > a ? (b * b * b * b - a * a * a * a) / (4.0 * (b - a)) : a * a * a;
  double mean_volume = std::numbers::pi / 6.0 * mean_cube;
  if (s.gradation) {
    // A graded fill: its cut binds the step, its top size the fill's margin.
    const core::SizeDistribution sizes = core::SimulatedSizes(*s.gradation);
    r_min = 0.5 * sizes.min_diameter;
    r_max = 0.5 * sizes.max_diameter;
    mean_volume = sizes.mean_volume;
  }
  const double radius = 0.5 * core::GyratoryMoldDiameter(s);
  const double fill_height =
      kTallestFillFactor *
      (n * mean_volume / (kFillSolidFraction * std::numbers::pi * radius * radius) + 2.0 * r_max);

  core::Material m = s.material;
  m.youngs_modulus *= s.stiffness_scale;
  core::LubricationParams lub = s.lubrication;
  if (lub.cutoff_max <= 0.0) lub.cutoff_max = d;
  if (lub.cutoff_min <= 0.0) lub.cutoff_min = 0.1 * d;

  core::TimeStepInputs in;
  in.min_radius = r_min;
  in.materials = {m};
  in.rayleigh_fraction = s.rayleigh_fraction;
  in.impact_speed = std::sqrt(2.0 * kGravity * fill_height);
  if (s.settle_in_fluid) in.lubrication = lub;
  cost.preparation_time_step = core::ChooseTimeStep(in).time_step;

  in.lubrication = lub;
  in.impact_speed = 0.0;
  in.contact_force = 0.25 * s.pressure * std::numbers::pi * d * d;
  cost.time_step = core::ChooseTimeStep(in).time_step;
  if (s.time_step > 0.0) cost.time_step = cost.preparation_time_step = s.time_step;

  // Settling stops at settle_max_time at the latest (it may stop earlier);
  // the load ramp (load_time) lies inside stage IV and adds no time.
  const double preparation_time = s.settle_max_time + kSettleCheckInterval + s.tilt_time;
  cost.main_stage_time = StageFourTime(s, stage_four_cap);
  cost.simulated_time = s.settle_max_time + s.tilt_time + cost.main_stage_time;
  cost.steps = Steps(preparation_time, cost.preparation_time_step) +
               Steps(cost.main_stage_time, cost.time_step);
  cost.particle_steps = cost.particles * cost.steps;

  const double interval = s.sample_interval > 0.0 ? s.sample_interval : 0.01 / s.gyration_speed;
  const double samples = Steps(cost.main_stage_time, interval) + 1.0;
  const double gyration_rows = std::floor(cost.main_stage_time * s.gyration_speed) + 1.0;
  // Each snapshot stores a row's worth for every particle (about 60 bytes).
  const double snapshots =
      static_cast<double>(core::GyratorySnapshotTimes(s).size() + (s.snapshot_stages ? 3 : 0));
  cost.result_rows = samples + gyration_rows + snapshots * cost.particles;
  return cost;
}

JobCost EstimateFreeSceneCost(const core::FreeSceneSpec& s) {
  JobCost cost;
  std::vector<core::Material> materials = s.materials;
  if (materials.empty()) materials.emplace_back();
  std::vector<bool> used(materials.size(), false);
  auto use = [&](int material) {
    if (material >= 0 && static_cast<std::size_t>(material) < used.size()) {
      used[static_cast<std::size_t>(material)] = true;
    }
  };

  // As free_scene.cc's TimeStepFor, with the random fill's radius_min and box
  // standing in for the spheres it will insert.
  core::TimeStepInputs in;
  in.min_radius = std::numeric_limits<double>::max();
  double max_speed = 0.0;
  double lo = std::numeric_limits<double>::max();
  double hi = -lo;
  for (const core::ParticleSpec& p : s.particles) {
    in.min_radius = std::min(in.min_radius, p.radius);
    max_speed = std::max(max_speed, core::Norm(p.velocity));
    lo = std::min(lo, p.position.z);
    hi = std::max(hi, p.position.z);
    use(p.material);
  }
  double count = static_cast<double>(s.particles.size());
  if (s.random_fill && s.random_fill->count > 0) {
    const core::RandomFillSpec& fill = *s.random_fill;
    count += fill.count;
    in.min_radius = std::min(in.min_radius, fill.radius_min);
    lo = std::min(lo, fill.box_min.z);
    hi = std::max(hi, fill.box_max.z);
    use(fill.material);
  }
  cost.particles = count;
  for (std::size_t i = 0; i < materials.size(); ++i) {
    if (used[i]) in.materials.push_back(materials[i]);
  }
  if (in.materials.empty()) in.materials.push_back(materials.front());
  in.rayleigh_fraction = s.rayleigh_fraction;
  const double fall = std::sqrt(2.0 * core::Norm(s.gravity) * std::max(0.0, hi - lo));
  in.impact_speed = s.impact_speed > 0.0 ? s.impact_speed : std::max({2.0 * max_speed, fall, 0.01});
  for (const core::PlaneSpec& plane : s.planes) {
    if (plane.target_pressure > 0.0) {
      const double pd = 2.0 * in.min_radius;
      in.contact_force =
          std::max(in.contact_force, 0.25 * plane.target_pressure * std::numbers::pi * pd * pd);
    }
  }
  in.lubrication = s.lubrication;
  cost.time_step = s.time_step > 0.0 ? s.time_step
                   : count > 0.0     ? core::ChooseTimeStep(in).time_step
                                     : 1.0;
  cost.main_stage_time = cost.simulated_time = s.duration;
  cost.steps = Steps(s.duration, cost.time_step);
  cost.particle_steps = cost.particles * cost.steps;

  // Each trajectory particle is recorded at the interval, and at the start and the end.
  const double per_particle =
      (s.output.trajectory_interval > 0.0 ? Steps(s.duration, s.output.trajectory_interval) : 0.0) +
      2.0;
  const double snapshots = static_cast<double>(
      core::SnapshotSchedule(s.output.snapshot_times, s.output.snapshot_interval, s.duration).size());
  cost.result_rows = static_cast<double>(s.output.trajectory_particles.size()) * per_particle +
                     (s.output.final_state ? count : 0.0) + snapshots * count;
  return cost;
}

}  // namespace gyrocomp::server::daemon
