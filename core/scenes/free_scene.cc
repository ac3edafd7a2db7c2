#include "gyrocomp/core/free_scene.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>

#include "gyrocomp/core/insertion.h"
#include "gyrocomp/core/random.h"
#include "gyrocomp/core/simulation.h"

namespace gyrocomp::core {
namespace {

struct SceneParticles {
  std::vector<ParticleSpec> particles;
  std::string insertion_error;
};

// The explicit particles, then the random fill (ids continue in that order).
SceneParticles CollectParticles(const FreeSceneSpec& spec) {
  SceneParticles out;
  out.particles = spec.particles;
  if (!spec.random_fill) return out;
  const RandomFillSpec& fill = *spec.random_fill;
  Random rng(spec.seed);
  InsertionRegion region;
  region.kind = InsertionRegion::Kind::kBox;
  region.min = fill.box_min;
  region.max = fill.box_max;
  std::vector<InsertedSphere> existing;
  for (const ParticleSpec& ps : spec.particles) existing.push_back({ps.position, ps.radius});
  const InsertionResult placed =
      InsertRandomSpheres(fill.count, fill.radius_min, fill.radius_max, region, rng, existing);
  if (!placed.complete) out.insertion_error = "free_scene.random_fill: " + placed.message;
  for (const InsertedSphere& s : placed.spheres) {
    ParticleSpec ps;
    ps.radius = s.radius;
    ps.material = fill.material;
    ps.position = s.position;
    out.particles.push_back(ps);
  }
  return out;
}

TimeStepLimits TimeStepFor(const FreeSceneSpec& spec, const std::vector<Material>& materials,
                           const std::vector<ParticleSpec>& particles) {
  TimeStepInputs in;
  in.min_radius = std::numeric_limits<double>::max();
  double max_speed = 0.0;
  double lo = std::numeric_limits<double>::max(), hi = -lo;
  std::vector<bool> used(materials.size(), false);
  for (const ParticleSpec& p : particles) {
    in.min_radius = std::min(in.min_radius, p.radius);
    max_speed = std::max(max_speed, Norm(p.velocity));
    lo = std::min(lo, p.position.z);
    hi = std::max(hi, p.position.z);
    used[static_cast<std::size_t>(p.material)] = true;
  }
  for (std::size_t m = 0; m < materials.size(); ++m) {
    if (used[m]) in.materials.push_back(materials[m]);
  }
  in.rayleigh_fraction = spec.rayleigh_fraction;
  // Two spheres meeting head-on, or a fall through the scene's height.
  const double fall = std::sqrt(2.0 * Norm(spec.gravity) * std::max(0.0, hi - lo));
  in.impact_speed = spec.impact_speed > 0.0 ? spec.impact_speed
                                            : std::max({2.0 * max_speed, fall, 0.01});
  for (const PlaneSpec& plane : spec.planes) {
    if (plane.target_pressure > 0.0) {
      const double d = 2.0 * in.min_radius;
      in.contact_force = std::max(in.contact_force, 0.25 * plane.target_pressure *
                                                        std::numbers::pi * d * d);
    }
  }
  for (const PlaneSpec& w : spec.planes) {
    in.walls.push_back({materials[static_cast<std::size_t>(w.material)], w.rigid});
  }
  for (const CylinderSpec& w : spec.cylinders) {
    in.walls.push_back({materials[static_cast<std::size_t>(w.material)], w.rigid});
  }
  in.lubrication = spec.lubrication;
  TimeStepLimits limits = ChooseTimeStep(in);
  if (spec.time_step > 0.0) {
    limits.time_step = spec.time_step;
    limits.binding = "spec";
  }
  return limits;
}

void RecordStates(const Simulation& sim, const std::vector<std::int64_t>& ids,
                  std::vector<ParticleState>& out) {
  const Particles& p = sim.particles();
  for (std::int64_t id : ids) {
    const auto i = sim.IndexOf(id);
    if (!i) continue;
    out.push_back({id, sim.time(), p.position[*i], p.velocity[*i], p.angular_velocity[*i]});
  }
}

}  // namespace

FreeSceneResult RunFreeScene(const FreeSceneSpec& spec, const std::function<bool()>& cancelled,
                             const std::function<void(const Snapshot&)>& on_snapshot,
                             Communicator* communicator) {
  FreeSceneResult result;
  std::vector<Material> materials = spec.materials;
  if (materials.empty()) materials.emplace_back();
  const SceneParticles scene = CollectParticles(spec);
  if (!scene.insertion_error.empty()) {
    GuardTrip trip;
    trip.guard = "insertion";
    trip.message = scene.insertion_error;
    result.failure = trip;
    return result;
  }

  EngineConfig config;
  config.gravity = spec.gravity;
  config.skin = spec.skin;
  config.lubrication = spec.lubrication;
  config.guards = spec.guards;
  config.threads = spec.threads;
  config.communicator = communicator;
  result.statistics.time_step = TimeStepFor(spec, materials, scene.particles);
  config.time_step = result.statistics.time_step.time_step;

  Simulation sim(materials, config);
  for (std::size_t k = 0; k < scene.particles.size(); ++k) {
    const ParticleSpec& ps = scene.particles[k];
    sim.AddParticle(static_cast<std::int64_t>(k), ps.radius, ps.material, ps.position,
                    ps.velocity, ps.angular_velocity);
  }
  for (const PlaneSpec& ps : spec.planes) {
    const double friction =
        ps.friction >= 0.0 ? ps.friction : materials[static_cast<std::size_t>(ps.material)].friction;
    Wall w = MakePlane(ps.point, ps.normal, ps.material, friction);
    w.rigid = ps.rigid;
    w.velocity = ps.velocity;
    if (ps.target_pressure > 0.0) {
      w.servo = ServoControl{ps.target_pressure, ps.area, ps.mass, ps.damping_ratio};
      w.velocity = Vec3{};
    }
    sim.AddWall(w);
  }
  for (const CylinderSpec& cs : spec.cylinders) {
    const double friction =
        cs.friction >= 0.0 ? cs.friction : materials[static_cast<std::size_t>(cs.material)].friction;
    Wall w = MakeCylinder(cs.center, cs.axis, cs.radius, cs.material, friction);
    w.rigid = cs.rigid;
    if (SquaredNorm(cs.angular_velocity) > 0.0) w.rotation = SteadyRotation{cs.angular_velocity};
    sim.AddWall(w);
  }

  const auto start = std::chrono::steady_clock::now();
  sim.Initialize();
  result.initial_energy = MeasureEnergies(sim.Whole());
  const std::vector<std::int64_t>& ids = spec.output.trajectory_particles;
  RecordStates(sim.Whole(), ids, result.trajectory);

  const double interval = spec.output.trajectory_interval;
  double next_sample = interval > 0.0 ? interval : spec.duration;
  const double chunk = 1000.0 * sim.time_step();  // between polls of `cancelled`
  // Snapshots: the run stops at each one's step (stopping reads only).
  const std::vector<double> snapshot_times =
      on_snapshot ? SnapshotSchedule(spec.output.snapshot_times, spec.output.snapshot_interval,
                                     spec.duration)
                  : std::vector<double>{};
  std::size_t next_snapshot = 0;
  const auto take_due_snapshots = [&] {
    while (next_snapshot < snapshot_times.size() &&
           sim.time() >= snapshot_times[next_snapshot] - 0.5 * sim.time_step()) {
      Snapshot snapshot = CaptureSnapshot(sim.Whole());
      snapshot.index = static_cast<int>(next_snapshot);
      snapshot.stage = "free_scene";
      snapshot.scheduled_time = snapshot_times[next_snapshot];
      on_snapshot(snapshot);
      ++next_snapshot;
    }
  };
  take_due_snapshots();
  while (sim.time() < spec.duration - 0.5 * sim.time_step() && !result.failure) {
    // A sample time that this step already reached (an interval shorter than
    // the step) would repeat its row: take the next step's instead.
    if (!(sim.time() < next_sample - 0.5 * sim.time_step())) {
      next_sample = sim.time() + sim.time_step();
    }
    const double target = std::min(next_sample, spec.duration);
    while (sim.time() < target - 0.5 * sim.time_step()) {
      double stop = std::min(target, sim.time() + chunk);
      if (next_snapshot < snapshot_times.size()) stop = std::min(stop, snapshot_times[next_snapshot]);
      if (auto trip = sim.RunUntil(stop)) {
        result.failure = trip;
        break;
      }
      take_due_snapshots();
      if (cancelled && cancelled()) {
        result.cancelled = true;
        break;
      }
    }
    if (result.failure || result.cancelled) break;
    RecordStates(sim.Whole(), ids, result.trajectory);
    next_sample += interval > 0.0 ? interval : spec.duration;
  }
  const double wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  if (spec.output.final_state) {
    std::vector<std::int64_t> all(static_cast<std::size_t>(sim.Whole().particles().size()));
    for (std::size_t k = 0; k < all.size(); ++k) all[k] = static_cast<std::int64_t>(k);
    RecordStates(sim.Whole(), all, result.final_state);
  }
  for (std::size_t w = 0; w < sim.walls().size(); ++w) {
    const Wall& wall = sim.walls()[w];
    result.walls.push_back({w, wall.load, ServoPressure(wall), wall.point});
  }
  result.contacts = SummarizeContacts(sim.Whole());
  result.final_energy = MeasureEnergies(sim.Whole());

  RunStatistics& st = result.statistics;
  st.steps = sim.step_count();
  st.particles = static_cast<std::int64_t>(sim.Whole().particles().size());
  st.simulated_time = sim.time();
  st.wall_seconds = wall_seconds;
  st.neighbor_builds = sim.neighbor_list().build_count();
  if (st.steps > 0 && st.particles > 0) {
    st.ns_per_particle_step =
        1e9 * wall_seconds / (static_cast<double>(st.steps) * static_cast<double>(st.particles));
  }
  return result;
}

}  // namespace gyrocomp::core
