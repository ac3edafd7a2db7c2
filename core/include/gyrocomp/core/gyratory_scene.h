// The gyratory compaction experiment (docs/physics.md sections 4-5, Fig. 1):
//   I   fill: random insertion without overlap in a tall upright mold;
//   II  settle under gravity to a loose random packing (kinetic energy negligible);
//   III place the top plate on the packing and tilt the mold to theta;
//   IV  load the bottom plate under stress control and gyrate at n.
// Time t = 0 at the start of stage IV. Samples the observables as it goes.
#pragma once

#include <cstdint>
#include <functional>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include "gyrocomp/core/force_histogram.h"
#include "gyrocomp/core/free_scene.h"
#include "gyrocomp/core/gradation.h"
#include "gyrocomp/core/guards.h"
#include "gyrocomp/core/lubrication.h"
#include "gyrocomp/core/material.h"
#include "gyrocomp/core/snapshot.h"

namespace gyrocomp::core {

class Communicator;

inline constexpr double kDegree = std::numbers::pi / 180.0;

// Defaults that are multiples of the mean diameter d: a GyratorySpec field
// left at 0 takes this many d when the run starts (the server's effective
// spec shows them so).
inline constexpr double kDefaultMoldDiameterD = 20.0;
inline constexpr double kDefaultCoreMarginD = 2.0;
inline constexpr double kDefaultLubricationCutoffMaxD = 1.0;
inline constexpr double kDefaultLubricationCutoffMinD = 0.1;

// SI units throughout; defaults are the letter's baseline case.
struct GyratorySpec {
  // Particles: diameters uniform in [(1 - size_spread) d, (1 + size_spread) d].
  double mean_diameter = 2e-3;  // d, m
  double size_spread = 0.2;
  // Set: the diameters follow this gradation above its cut instead
  // (gradation.h); mean_diameter is then its Sauter mean d32, the length
  // scale d of the rest of the spec, and size_spread is not used.
  std::optional<Gradation> gradation;
  Material material;            // 30 GPa, 0.2, 2650 kg/m^3, friction 0.2, e 0.5
  double wall_friction = -1.0;  // plates and mold; < 0: the material's
  int particle_count = 2000;    // used when fill_height == 0
  double fill_height = 0.0;     // target specimen height, m (> 0: sets the count)

  // Compactor.
  double mold_diameter = 0.0;    // D, m (0: 20 d)
  double tilt = 0.25 * kDegree;  // theta, rad
  double gyration_speed = 0.5;   // n, rev/s (30 rpm)
  double pressure = 1e5;         // sigma_n, Pa

  // Interstitial fluid (viscosity 0: dry); cut-offs 0 mean d and 0.1 d.
  LubricationParams lubrication{0.1, 0.0, 0.0, false};

  // Numerics.
  double rayleigh_fraction = 0.15;
  double time_step = 0.0;        // s; 0: chosen from the Rayleigh time
  double stiffness_scale = 1.0;  // opt-in softening: E x scale (1: the spec's E)
  double skin = 0.0;             // m; 0: automatic
  std::uint64_t seed = 1;
  int threads = 1;  // threads for the force pass (deterministic for a fixed count)

  // When to stop stage IV: the first of these that is set (> 0) and reached.
  double duration = 0.0;               // s of gyration
  double gyrations = 0.0;              // number of gyrations n t
  double target_solid_fraction = 0.0;  // phi

  // Stages.
  double settle_energy_ratio = 1e-4;  // settled: KE < ratio x N m g d (speeds ~ 2 mm/s)
  double settle_max_time = 3.0;       // s; settling stops here regardless (reported)
  bool settle_in_fluid = false;       // stages I-III dry (fast), the fluid on from loading
  double tilt_time = 0.02;            // s to tilt the mold to theta
  // s to ramp the plate pressure from 0 to sigma_n; unset: kLoadTimeInertialTimes
  // tau_i (short against tau_i, so the ramp sets no time scale of its own).
  std::optional<double> load_time;
  double plate_mass = 0.0;            // kg; 0: the specimen's mass
  double plate_damping_ratio = 0.1;   // see ServoControl; the bias on the mean is ~ c v / A

  // Sampling.
  double core_margin = 0.0;              // m from the mold and both plates to the core; 0: 2 d
  double sample_interval = 0.0;          // s of stage IV; 0: 1/100 gyration
  // > 0: before the uniform samples, log-spaced ones (this many per decade of
  // t) from 0.1 tau_i on, until their spacing reaches sample_interval; a
  // log-time plot then shows the loading and the slow stage alike.
  int samples_per_decade = 0;
  std::vector<double> histogram_times;   // s of stage IV (the end is always added)
  int histogram_bins = 24;

  // Snapshots (snapshot.h), handed to GyratoryHooks::on_snapshot: at these
  // times of stage IV, every snapshot_interval from t = 0 (0: none), and,
  // with snapshot_stages, at the end of the fill, the settling and the tilt.
  std::vector<double> snapshot_times;  // s of stage IV
  double snapshot_interval = 0.0;      // s
  bool snapshot_stages = false;

  GuardConfig guards;
};

struct CompactionSample {
  double time = 0.0;       // t, s (0 at the start of loading)
  double t_hat = 0.0;      // t sqrt(g / r), r = d / 2
  double t_tilde = 0.0;    // t sqrt(sigma / rho) / d
  double gyrations = 0.0;  // n t
  double height = 0.0;     // H, distance between the plates, m
  double solid_fraction = 0.0;
  double pressure = 0.0;      // mean on the servo plate over the interval, Pa
  double pressure_rms = 0.0;  // its fluctuation (standard deviation) over the interval, Pa
  double coordination = 0.0;
  double kinetic_energy = 0.0;  // J
  double max_overlap_ratio = 0.0;
  // phi of the core region (core_margin from the mold and both plates); NaN
  // when the specimen is too small to have one.
  double core_solid_fraction = 0.0;
};

struct GyrationRow {
  int gyration = 0;
  double time = 0.0;
  double height = 0.0;  // m
  double solid_fraction = 0.0;
  double air_voids_percent = 0.0;  // 100 (1 - phi)
};

struct StageReport {
  std::string name;  // "fill", "settle", "tilt", "load_and_gyrate"
  double end_time = 0.0;  // engine clock at the stage's end, s (stage IV: t)
  double solid_fraction = 0.0;
  double kinetic_energy = 0.0;
  double wall_seconds = 0.0;
  std::string note;  // e.g. why settling stopped
};

struct TimeScales {
  double shear_rate = 0.0;       // gamma' = 2 pi theta n, 1/s
  double shear_time = 0.0;       // tau_s = 1 / gamma'
  double viscous_time = 0.0;     // tau_v = eta / sigma
  double inertial_time = 0.0;    // tau_i = d / sqrt(sigma / rho)
  double viscous_number = 0.0;   // I_v = eta gamma' / sigma
  double inertial_number = 0.0;  // I = gamma' d sqrt(rho / sigma)
};

TimeScales ComputeTimeScales(const GyratorySpec& spec);

struct GyratoryResult {
  std::vector<CompactionSample> samples;  // at the interval, from t = 0
  std::vector<GyrationRow> gyrations;     // one row per completed gyration (and 0)
  std::vector<StageReport> stages;
  std::vector<ForceHistogram> histograms;
  TimeScales time_scales;
  std::string stop_reason;  // "duration", "gyrations", "target_solid_fraction", "cancelled"
  int particle_count = 0;
  // With a gradation: the volume share of the aggregate below the cut,
  // folded into the mastic (not simulated); unset without one.
  std::optional<double> fines_volume_fraction;
  double mold_diameter = 0.0;
  double youngs_modulus = 0.0;  // as simulated (after stiffness_scale)
  RunStatistics statistics;             // time_step: that of stage IV
  TimeStepLimits preparation_time_step;  // stages I-III (the fall binds it)
  std::optional<GuardTrip> failure;  // set: the run stopped early; the rest is partial
};

// Hooks for a caller that streams progress or may cancel (the daemon).
struct GyratoryHooks {
  std::function<void(const CompactionSample&)> on_sample;
  std::function<void(const StageReport&)> on_stage;
  std::function<bool()> cancelled;  // polled every few hundred steps
  // Every few hundred steps of stages II-III (no samples there): stage name
  // ("settle", "tilt") and the engine clock, s.
  std::function<void(const std::string& stage, double time)> on_progress;
  // Checkpoints in stage IV: polled with the guards; when it answers true the
  // run hands its full state and the number of samples taken so far to
  // on_checkpoint. A run resumed from that state emits the later samples
  // again and ends bit-identical to one never interrupted.
  std::function<bool()> checkpoint_due;
  std::function<void(std::string state, std::size_t samples)> on_checkpoint;
  // The snapshots the spec asks for, as they are taken (none without it).
  // A resumed run takes the later ones again, with the same indices.
  std::function<void(const Snapshot&)> on_snapshot;
  // The ranks that run this spec together (communicator.h), each calling
  // RunGyratory with its own communicator: every rank gets the same result
  // and the same hook calls. Null: this process alone.
  Communicator* communicator = nullptr;
  // Tests: the engine's min_pairs_per_thread (simulation.h) instead of its
  // default, so that a small run uses its threads.
  std::optional<std::size_t> min_pairs_per_thread;
};

// Runs a validated spec (see ValidateGyratory); with `resume_from`, continues
// from a checkpoint of the same spec (throws std::runtime_error if it is not one).
GyratoryResult RunGyratory(const GyratorySpec& spec, const GyratoryHooks& hooks = {},
                           const std::string* resume_from = nullptr);

// The stage IV times a spec takes snapshots at (SnapshotSchedule).
std::vector<double> GyratorySnapshotTimes(const GyratorySpec& spec);

// The particle count a spec runs with (from fill_height when set).
int GyratoryParticleCount(const GyratorySpec& spec);
// D, with the 20 d default applied.
double GyratoryMoldDiameter(const GyratorySpec& spec);

// The automatic load ramp, in inertial times tau_i = d sqrt(rho / sigma_n).
// Short against tau_i (docs/physics.md section 4): the knee of phi(t) then lies
// where a step load puts it (within a quarter tau_i), while the ramp still
// spreads the first contact of the plate over ~100 steps.
inline constexpr double kLoadTimeInertialTimes = 0.25;
// The load ramp a spec runs with, s (the automatic one when unset).
double GyratoryLoadTime(const GyratorySpec& spec);
// The core margin a spec runs with, m (2 d when unset).
double GyratoryCoreMargin(const GyratorySpec& spec);

// phi = sum V_i / V with V = pi (D/2)^2 H / cos(theta): the horizontal
// section of the tilted mold is an ellipse (docs/physics.md section 5).
double SpecimenSolidFraction(double solids_volume, double mold_diameter, double height,
                             double tilt);

}  // namespace gyrocomp::core
