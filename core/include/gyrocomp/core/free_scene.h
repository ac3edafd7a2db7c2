// A free scene: explicit particles and walls (or a random fill), optional
// gravity and fluid, run for a duration. The plain-struct form of the API's
// FreeScene message; the server and gyrocomp-sim convert the proto to this.
// Field names match the proto's so validation messages name the JSON field.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "gyrocomp/core/guards.h"
#include "gyrocomp/core/lubrication.h"
#include "gyrocomp/core/material.h"
#include "gyrocomp/core/observables.h"
#include "gyrocomp/core/snapshot.h"
#include "gyrocomp/core/timestep.h"
#include "gyrocomp/core/vec3.h"

namespace gyrocomp::core {

class Communicator;

struct ParticleSpec {
  double radius = 0.0;
  int material = 0;
  Vec3 position;
  Vec3 velocity;
  Vec3 angular_velocity;
};

struct RandomFillSpec {
  int count = 0;
  double radius_min = 0.0;
  double radius_max = 0.0;
  int material = 0;
  Vec3 box_min;
  Vec3 box_max;
};

struct PlaneSpec {
  Vec3 point;
  Vec3 normal{0, 0, 1};
  Vec3 velocity;
  int material = 0;
  double friction = -1.0;  // < 0: the material's
  // Stress control along the normal, when target_pressure > 0.
  double target_pressure = 0.0;
  double area = 0.0;
  double mass = 0.0;
  double damping_ratio = 0.5;
  bool rigid = false;  // true: adds no compliance to a contact (Wall::rigid)
};

struct CylinderSpec {
  Vec3 center;
  Vec3 axis{0, 0, 1};
  double radius = 0.0;
  Vec3 angular_velocity;  // rigid rotation about the centre
  int material = 0;
  double friction = -1.0;
  bool rigid = false;
};

struct OutputSpec {
  std::vector<std::int64_t> trajectory_particles;  // ids (spec order)
  double trajectory_interval = 0.0;                // s; 0: first and last only
  bool final_state = false;                        // every particle at the end
  // Snapshots (snapshot.h) at these times and every snapshot_interval from
  // t = 0 (0: none), handed to RunFreeScene's on_snapshot.
  std::vector<double> snapshot_times;  // s
  double snapshot_interval = 0.0;      // s
};

struct FreeSceneSpec {
  std::vector<Material> materials;
  std::vector<ParticleSpec> particles;
  std::optional<RandomFillSpec> random_fill;
  std::vector<PlaneSpec> planes;
  std::vector<CylinderSpec> cylinders;
  Vec3 gravity;            // m/s^2
  double duration = 0.0;   // s
  double time_step = 0.0;  // s; 0: chosen from the Rayleigh time
  double rayleigh_fraction = 0.15;
  double impact_speed = 0.0;  // for the time-step bound; 0: from the initial velocities
  double skin = 0.0;          // m; 0: 0.1 x the largest diameter
  LubricationParams lubrication;
  GuardConfig guards;
  std::uint64_t seed = 1;
  int threads = 1;  // threads for the force pass (deterministic for a fixed count)
  OutputSpec output;
};

struct ParticleState {
  std::int64_t id = 0;
  double time = 0.0;
  Vec3 position;
  Vec3 velocity;
  Vec3 angular_velocity;
};

struct RunStatistics {
  std::int64_t steps = 0;
  std::int64_t particles = 0;
  double simulated_time = 0.0;
  double wall_seconds = 0.0;
  double ns_per_particle_step = 0.0;
  std::uint64_t neighbor_builds = 0;
  TimeStepLimits time_step;
};

struct WallState {
  std::size_t index = 0;
  Vec3 load;             // force on the wall from the particles, N
  double pressure = 0.0; // servo plates: normal load / area, Pa
  Vec3 point;            // planes: current point
};

struct FreeSceneResult {
  std::vector<ParticleState> trajectory;  // in time order, then id order
  std::vector<ParticleState> final_state;
  std::vector<WallState> walls;
  ContactSummary contacts;
  Energies initial_energy;
  Energies final_energy;
  RunStatistics statistics;
  std::optional<GuardTrip> failure;  // set: the run stopped early, the rest is partial
  bool cancelled = false;            // stopped early on request; the rest is partial
};

// Runs a validated spec (see ValidateFreeScene) to its duration; `cancelled`
// (optional) is polled every thousand steps and stops the run when it says
// so; `on_snapshot` (optional) gets the snapshots spec.output asks for.
// With `communicator`, the scene is split over its ranks (docs/parallel.md),
// each calling this with its own: every rank gets one rank's result, bit
// for bit (`cancelled` must answer alike on every rank).
FreeSceneResult RunFreeScene(const FreeSceneSpec& spec,
                             const std::function<bool()>& cancelled = {},
                             const std::function<void(const Snapshot&)>& on_snapshot = {},
                             Communicator* communicator = nullptr);

}  // namespace gyrocomp::core
