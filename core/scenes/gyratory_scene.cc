#include "gyrocomp/core/gyratory_scene.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>

#include "gyrocomp/core/byte_stream.h"
#include "gyrocomp/core/core_region.h"
#include "gyrocomp/core/gradation.h"
#include "gyrocomp/core/insertion.h"
#include "gyrocomp/core/observables.h"
#include "gyrocomp/core/random.h"
#include "gyrocomp/core/simulation.h"
#include "gyrocomp/core/timestep.h"

namespace gyrocomp::core {
namespace {

constexpr double kGravity = 9.81;
// Loose enough that random sequential addition always succeeds.
constexpr double kFillSolidFraction = 0.3;  // random sequential addition jams near 0.38
// Solid fraction assumed when a target height sets the particle count.
constexpr double kExpectedSolidFraction = 0.6;

// Mean sphere volume for diameters uniform in [a, b]: (pi / 6) E[d^3].
double MeanVolume(const GyratorySpec& s) {
  if (s.gradation) return SimulatedSizes(*s.gradation).mean_volume;
  const double a = (1.0 - s.size_spread) * s.mean_diameter;
  const double b = (1.0 + s.size_spread) * s.mean_diameter;
  const double mean_cube = b > a ? (b * b * b * b - a * a * a * a) / (4.0 * (b - a)) : a * a * a;
  return std::numbers::pi / 6.0 * mean_cube;
}

// A graded fill's radii, drawn from the seed's stream, largest first.
std::vector<double> GradedRadii(int n, const SizeDistribution& sizes, Random& rng) {
  std::vector<double> radii(static_cast<std::size_t>(n));
  for (double& r : radii) r = 0.5 * DrawDiameter(sizes, rng);
  std::sort(radii.begin(), radii.end(), std::greater<>());
  return radii;
}

std::string Format(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3g", v);
  return text;
}

using Clock = std::chrono::steady_clock;
double Since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// The running experiment: the engine plus the handles of its walls.
class Compactor {
 public:
  Compactor(const GyratorySpec& spec, const GyratoryHooks& hooks, GyratoryResult& result)
      : spec_(spec), hooks_(hooks), result_(result) {}

  void Run(const std::string* resume_from);

 private:
  bool Fill();
  bool Settle();
  bool Tilt();
  // False (with the failure set) if a hand-set time step cannot resolve the loaded contacts.
  bool StartLoading();
  // A guard trip if spec_.time_step exceeds kMaxTimeStepOverAutomatic x the automatic step.
  std::optional<GuardTrip> UnresolvedTimeStep(const TimeStepLimits& automatic,
                                              const char* what) const;
  TimeStepInputs LoadingTimeStepInputs() const;
  void Gyrate();
  double SampleInterval() const;
  double FirstSampleTime() const;
  double NextSampleTime(double scheduled) const;
  TimeStepLimits LoadingTimeStep() const;
  CompactionSample Sample(double t);
  double CoreSolidFraction() const;
  void AddGyrationRow(int k, double t);
  void Histogram(double t);
  // Hands a snapshot to the hook, if there is one.
  void TakeSnapshot(const char* stage, double time, double scheduled, int index);
  // The stage IV snapshots due at t (within half a step).
  void TakeDueSnapshots(double t);
  std::string SaveCheckpoint() const;
  void RestoreCheckpoint(const std::string& bytes);

  double Height() const {
    return sim_->walls()[top_].point.z - sim_->walls()[bottom_].point.z;
  }
  double SolidFraction(double height, double tilt) const {
    return SpecimenSolidFraction(solids_volume_, 2.0 * radius_, height, tilt);
  }
  double PackingTop() const {
    const Particles& p = sim_->particles();
    double top = 0.0;
    for (std::size_t i = 0; i < p.size(); ++i) top = std::max(top, p.position[i].z + p.radius[i]);
    return top;
  }
  double KineticEnergy() const { return MeasureEnergies(*sim_).kinetic(); }
  bool Cancelled() const { return hooks_.cancelled && hooks_.cancelled(); }
  bool Fail(const GuardTrip& trip) {
    result_.failure = trip;
    return false;
  }
  void Report(const char* name, double end_time, double phi, const std::string& note,
              Clock::time_point started) {
    if (muted_) return;
    if (spec_.snapshot_stages && std::string(name) != "load_and_gyrate") {
      TakeSnapshot(name, sim_->time(), sim_->time(), next_stage_snapshot_++);
    }
    StageReport r{name, end_time, phi, KineticEnergy(), Since(started), note};
    result_.stages.push_back(r);
    if (hooks_.on_stage) hooks_.on_stage(r);
  }
  // Runs to `end` in chunks, polling cancellation; false on a guard trip or cancel.
  bool RunChunked(double end);
  std::optional<GuardTrip> ContainmentCheck() const;

  const GyratorySpec& spec_;
  const GyratoryHooks& hooks_;
  GyratoryResult& result_;
  std::unique_ptr<Simulation> sim_;
  std::size_t bottom_ = 0, top_ = 0, mold_ = 0;
  double radius_ = 0.0;          // mold radius
  double solids_volume_ = 0.0;   // sum of sphere volumes
  double specimen_mass_ = 0.0;
  double fill_height_ = 0.0;
  LubricationParams fluid_;
  bool cancelled_ = false;
  bool muted_ = false;  // while re-creating the scene to resume: no stage reports
  Clock::time_point run_started_;
  const char* stage_ = "fill";  // for progress reports in stages I-III
  // Snapshots: the stage IV schedule, the next one due, and how many stage
  // snapshots come before them (their indices follow).
  std::vector<double> snapshot_times_;
  std::size_t next_snapshot_ = 0;
  int next_stage_snapshot_ = 0;
  TimeStepInputs step_inputs_;  // of the preparation, with the fluid

  // Stage IV bookkeeping, all of it in the checkpoint.
  struct LoopState {
    double t0 = 0.0;           // engine time at the start of loading
    double next_sample = 0.0;  // stage IV time of the next sample
    double pressure_sum = 0.0, pressure_sq = 0.0, pressure_n = 0.0;
    int last_gyration = 0;
    std::size_t next_histogram = 0;
    double wall_seconds_before = 0.0;  // wall time of the runs before a resume
  } loop_;
};

bool Compactor::RunChunked(double end) {
  const double chunk = 200.0 * sim_->time_step();
  while (sim_->time() < end - 0.5 * sim_->time_step()) {
    if (auto trip = sim_->RunUntil(std::min(end, sim_->time() + chunk))) return Fail(*trip);
    if (auto trip = ContainmentCheck()) return Fail(*trip);
    if (Cancelled()) {
      cancelled_ = true;
      return false;
    }
    if (hooks_.on_progress && !muted_) hooks_.on_progress(stage_, sim_->time());
  }
  return true;
}

std::optional<GuardTrip> Compactor::ContainmentCheck() const {
  const Particles& p = sim_->particles();
  const Wall& mold = sim_->walls()[mold_];
  const double floor = sim_->walls()[bottom_].point.z;
  const double ceiling = sim_->walls()[top_].point.z;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Vec3 rel = p.position[i] - mold.center;
    const double rho = Norm(rel - mold.axis * Dot(rel, mold.axis));
    const double z = p.position[i].z;
    if (rho > radius_ || z < floor || z > ceiling) {
      GuardTrip t;
      t.guard = "particle_lost";
      t.step = sim_->step_count();
      t.time = sim_->time();
      t.value = rho > radius_ ? rho : z;
      t.limit = rho > radius_ ? radius_ : (z < floor ? floor : ceiling);
      t.particle = p.id[i];
      t.message = "guard 'particle_lost' tripped at step " + std::to_string(t.step) +
                  ": particle " + std::to_string(t.particle) +
                  " left the mold (its centre crossed a wall); the time step may be too large";
      return t;
    }
  }
  return std::nullopt;
}

bool Compactor::Fill() {
  const auto started = Clock::now();
  const GyratorySpec& s = spec_;
  const int n = GyratoryParticleCount(s);
  radius_ = 0.5 * GyratoryMoldDiameter(s);
  // The centres cannot come within a radius of the plates: add a diameter.
  double r_min = 0.5 * (1.0 - s.size_spread) * s.mean_diameter;
  double r_max = 0.5 * (1.0 + s.size_spread) * s.mean_diameter;
  std::optional<SizeDistribution> graded;
  if (s.gradation) {
    graded = SimulatedSizes(*s.gradation);
    r_min = 0.5 * graded->min_diameter;
    r_max = 0.5 * graded->max_diameter;
  }
  fill_height_ = n * MeanVolume(s) / (kFillSolidFraction * std::numbers::pi * radius_ * radius_) +
                 2.0 * r_max;

  // Thin or narrow fills jam earlier than the estimate: retry a little taller.
  InsertionResult fill;
  for (int attempt = 0; attempt < 6; ++attempt) {
    Random rng(s.seed);
    InsertionRegion region;
    region.kind = InsertionRegion::Kind::kCylinder;
    region.base_center = {0, 0, 0};
    region.radius = radius_;
    region.height = fill_height_;
    fill = graded ? InsertRandomSpheres(GradedRadii(n, *graded, rng), region, rng, {}, 2000)
                  : InsertRandomSpheres(n, r_min, r_max, region, rng, {}, 2000);
    if (fill.complete) break;
    fill_height_ *= 1.3;
  }
  if (!fill.complete) {
    GuardTrip t;
    t.guard = "insertion";
    t.message = "gyratory fill: " + fill.message;
    return Fail(t);
  }

  Material m = s.material;
  m.youngs_modulus *= s.stiffness_scale;
  result_.youngs_modulus = m.youngs_modulus;
  LubricationParams lub = s.lubrication;
  if (lub.cutoff_max <= 0.0) lub.cutoff_max = kDefaultLubricationCutoffMaxD * s.mean_diameter;
  if (lub.cutoff_min <= 0.0) lub.cutoff_min = kDefaultLubricationCutoffMinD * s.mean_diameter;

  // Stages I-III: spheres fall through the fill height; no load, no fluid
  // (unless settle_in_fluid). Stage IV chooses its own step (StartLoading).
  TimeStepInputs in;
  in.min_radius = r_min;
  in.materials = {m};
  in.rayleigh_fraction = s.rayleigh_fraction;
  in.impact_speed = std::sqrt(2.0 * kGravity * fill_height_);
  if (s.settle_in_fluid) in.lubrication = lub;
  TimeStepLimits limits = ChooseTimeStep(in);
  if (s.time_step > 0.0) {
    limits.time_step = s.time_step;
    limits.binding = "spec";
  }
  result_.preparation_time_step = limits;
  result_.statistics.time_step = limits;
  step_inputs_ = in;
  step_inputs_.lubrication = lub;

  EngineConfig config;
  config.time_step = limits.time_step;
  config.gravity = {0, 0, -kGravity};
  config.skin = s.skin;
  config.threads = s.threads;
  fluid_ = lub;
  // Stages I-III run dry unless asked: the fluid only slows the settling.
  config.lubrication = s.settle_in_fluid ? lub : LubricationParams{};
  config.guards = s.guards;
  sim_ = std::make_unique<Simulation>(std::vector<Material>{m}, config);
  for (std::size_t k = 0; k < fill.spheres.size(); ++k) {
    sim_->AddParticle(static_cast<std::int64_t>(k), fill.spheres[k].radius, 0,
                      fill.spheres[k].position);
    solids_volume_ += sim_->particles().Volume(k);
    specimen_mass_ += sim_->particles().Mass(k);
  }
  const double wall_friction = s.wall_friction >= 0.0 ? s.wall_friction : m.friction;
  bottom_ = sim_->AddWall(MakePlane({0, 0, 0}, {0, 0, 1}, 0, wall_friction));
  // The top plate waits above the fill until stage III.
  top_ = sim_->AddWall(
      MakePlane({0, 0, fill_height_ + 4.0 * s.mean_diameter}, {0, 0, -1}, 0, wall_friction));
  mold_ = sim_->AddWall(MakeCylinder({0, 0, 0}, {0, 0, 1}, radius_, 0, wall_friction));
  sim_->Initialize();
  result_.particle_count = n;
  result_.mold_diameter = 2.0 * radius_;
  Report("fill", sim_->time(), SolidFraction(fill_height_, 0.0), "", started);
  return true;
}

bool Compactor::Settle() {
  const auto started = Clock::now();
  const double fall_time = std::sqrt(2.0 * fill_height_ / kGravity);
  const double mean_mass = specimen_mass_ / static_cast<double>(sim_->particles().size());
  const double threshold = spec_.settle_energy_ratio * static_cast<double>(sim_->particles().size()) *
                           mean_mass * kGravity * spec_.mean_diameter;
  stage_ = "settle";
  const double check = 2e-3;  // s between kinetic-energy checks
  std::string note = "kinetic energy below " + Format(spec_.settle_energy_ratio) + " N m g d";
  for (;;) {
    if (!RunChunked(sim_->time() + check)) return false;
    if (sim_->time() > fall_time && KineticEnergy() < threshold) break;
    if (sim_->time() >= spec_.settle_max_time) {
      note = "stopped at settle_max_time with kinetic energy " + Format(KineticEnergy()) +
             " J (threshold " + Format(threshold) + " J)";
      break;
    }
  }
  Report("settle", sim_->time(), SolidFraction(PackingTop(), 0.0), note, started);
  return true;
}

bool Compactor::Tilt() {
  const auto started = Clock::now();
  const double top = PackingTop();
  Wall& lid = sim_->walls()[top_];
  lid.point.z = top;
  // The pivot is the specimen's centre at mid-height.
  Wall& mold = sim_->walls()[mold_];
  mold.center = {0, 0, 0.5 * top};
  Gyration g;
  g.tilt = spec_.tilt;
  g.speed = 0.0;
  g.tilt_start_time = sim_->time();
  g.tilt_rate = spec_.tilt_time > 0.0 ? spec_.tilt / spec_.tilt_time : 0.0;
  mold.gyration = g;
  UpdateCylinderMotion(mold, sim_->time());
  stage_ = "tilt";
  if (!RunChunked(sim_->time() + spec_.tilt_time)) return false;
  Report("tilt", sim_->time(), SolidFraction(Height(), spec_.tilt), "", started);
  return true;
}

bool Compactor::StartLoading() {
  const GyratorySpec& s = spec_;
  TimeStepInputs automatic = LoadingTimeStepInputs();
  if (auto trip = UnresolvedTimeStep(ChooseTimeStep(automatic), "loading (stage IV)")) {
    return Fail(*trip);
  }
  result_.statistics.time_step = LoadingTimeStep();
  sim_->set_time_step(result_.statistics.time_step.time_step);
  loop_.t0 = sim_->time();
  const double area = std::numbers::pi * radius_ * radius_ / std::cos(s.tilt);

  Wall& plate = sim_->walls()[bottom_];
  plate.servo = ServoControl{s.pressure, area, s.plate_mass > 0.0 ? s.plate_mass : specimen_mass_,
                             s.plate_damping_ratio, loop_.t0, GyratoryLoadTime(s)};
  if (!s.settle_in_fluid) sim_->SetLubrication(fluid_);
  Wall& mold = sim_->walls()[mold_];
  Gyration g;
  g.tilt = s.tilt;
  g.speed = s.gyration_speed;
  g.start_time = loop_.t0;
  mold.gyration = g;
  UpdateCylinderMotion(mold, loop_.t0);
  // Driven from now on: cap the kinetic energy at the pressure's work scale.
  GuardConfig guards = s.guards;
  if (guards.kinetic_energy_limit <= 0.0) {
    guards.kinetic_energy_limit = s.pressure * area * Height();
  }
  sim_->set_guards(guards);

  AddGyrationRow(0, 0.0);
  Sample(0.0);
  TakeDueSnapshots(0.0);
  loop_.next_sample = FirstSampleTime();
  return true;
}

std::optional<GuardTrip> Compactor::UnresolvedTimeStep(const TimeStepLimits& automatic,
                                                       const char* what) const {
  // A step set by hand may exceed the automatic one a little (it resolves
  // contacts in 40 steps), not so far that contacts pass in a few steps: at
  // 5x the run stays finite but heats up and gives a wrong curve with no
  // other guard noticing (bench/RESULTS-history.md, stability). Checked for stage
  // IV only: the fall's automatic bound assumes the free-fall impact speed,
  // well above the real one, and a too-large step there trips the overlap
  // guard.
  const double limit = kMaxTimeStepOverAutomatic * automatic.time_step;
  if (!(spec_.time_step > limit)) return std::nullopt;
  GuardTrip t;
  t.guard = "time_step";
  t.step = sim_ ? sim_->step_count() : 0;
  t.time = sim_ ? sim_->time() : 0.0;
  t.value = spec_.time_step;
  t.limit = limit;
  std::ostringstream m;
  m.precision(4);
  m << "guard 'time_step' stopped the run before " << what << ": time_step " << spec_.time_step
    << " s is " << spec_.time_step / automatic.time_step << " times the automatic step "
    << automatic.time_step << " s (bound by " << automatic.binding << "), so a contact would last "
    << "fewer than " << kStepsPerContact / kMaxTimeStepOverAutomatic
    << " steps; set time_step <= " << limit << " s, or 0 for the automatic step";
  t.message = m.str();
  return t;
}

TimeStepInputs Compactor::LoadingTimeStepInputs() const {
  // Under load the binding limits are the loaded contacts and the fluid; the
  // slow gyration makes no fast impacts like the fall of stage II.
  TimeStepInputs in = step_inputs_;
  in.impact_speed = 0.0;
  in.contact_force =
      0.25 * spec_.pressure * std::numbers::pi * spec_.mean_diameter * spec_.mean_diameter;
  return in;
}

TimeStepLimits Compactor::LoadingTimeStep() const {
  TimeStepLimits limits = ChooseTimeStep(LoadingTimeStepInputs());
  if (spec_.time_step > 0.0) {
    limits.time_step = spec_.time_step;
    limits.binding = "spec";
  }
  return limits;
}

double Compactor::SampleInterval() const {
  return spec_.sample_interval > 0.0 ? spec_.sample_interval : 0.01 / spec_.gyration_speed;
}

// Log-spaced samples (samples_per_decade) while their spacing is below the
// interval, from t_switch = interval / (10^(1/m) - 1) on the uniform grid.
// Stateless in the scheduled time, so a resumed run keeps the same schedule.
double Compactor::FirstSampleTime() const {
  const double interval = SampleInterval();
  if (spec_.samples_per_decade <= 0) return interval;
  return std::min(interval, 0.1 * result_.time_scales.inertial_time);
}

double Compactor::NextSampleTime(double scheduled) const {
  const double interval = SampleInterval();
  const int m = spec_.samples_per_decade;
  if (m <= 0) return scheduled + interval;
  const double growth = std::pow(10.0, 1.0 / m);
  const double t_switch = interval / (growth - 1.0);
  if (scheduled >= t_switch) return scheduled + interval;
  const double next = scheduled * growth;
  return next < t_switch ? next : std::ceil(t_switch / interval) * interval;
}

CompactionSample Compactor::Sample(double t) {
  const GyratorySpec& s = spec_;
  CompactionSample c;
  c.time = t;
  c.t_hat = t * std::sqrt(kGravity / (0.5 * s.mean_diameter));
  c.t_tilde = t * std::sqrt(s.pressure / s.material.density) / s.mean_diameter;
  c.gyrations = s.gyration_speed * t;
  c.height = Height();
  c.solid_fraction = SolidFraction(c.height, s.tilt);
  c.core_solid_fraction = CoreSolidFraction();
  if (loop_.pressure_n > 0.0) {
    c.pressure = loop_.pressure_sum / loop_.pressure_n;
    const double mean_sq = loop_.pressure_sq / loop_.pressure_n;
    c.pressure_rms = std::sqrt(std::max(0.0, mean_sq - c.pressure * c.pressure));
  } else {
    c.pressure = ServoPressure(sim_->walls()[bottom_]);
  }
  const ContactSummary contacts = SummarizeContacts(*sim_);
  c.coordination = contacts.coordination;
  c.max_overlap_ratio = contacts.max_overlap_ratio;
  c.kinetic_energy = KineticEnergy();
  loop_.pressure_sum = loop_.pressure_sq = loop_.pressure_n = 0.0;
  result_.samples.push_back(c);
  if (hooks_.on_sample) hooks_.on_sample(c);
  return c;
}

double Compactor::CoreSolidFraction() const {
  const Wall& mold = sim_->walls()[mold_];
  const double margin = GyratoryCoreMargin(spec_);
  CoreRegion core;
  core.axis_point = mold.center;
  core.axis = mold.axis;
  core.radius = radius_ - margin;
  core.z_low = sim_->walls()[bottom_].point.z + margin;
  core.z_high = sim_->walls()[top_].point.z - margin;
  if (core.empty()) return std::numeric_limits<double>::quiet_NaN();
  const Particles& p = sim_->particles();
  return SolidsVolumeInRegion(p.position, p.radius, core) / core.Volume();
}

void Compactor::TakeSnapshot(const char* stage, double time, double scheduled, int index) {
  if (!hooks_.on_snapshot) return;
  static const std::vector<std::string> kWallNames = {"bottom_plate", "top_plate", "mold"};
  Snapshot snapshot = CaptureSnapshot(*sim_, kWallNames);
  snapshot.index = index;
  snapshot.stage = stage;
  snapshot.time = time;
  snapshot.scheduled_time = scheduled;
  hooks_.on_snapshot(snapshot);
}

void Compactor::TakeDueSnapshots(double t) {
  const int first = spec_.snapshot_stages ? 3 : 0;  // fill, settle, tilt
  while (next_snapshot_ < snapshot_times_.size() &&
         t >= snapshot_times_[next_snapshot_] - 0.5 * sim_->time_step()) {
    TakeSnapshot("load_and_gyrate", t, snapshot_times_[next_snapshot_],
                 first + static_cast<int>(next_snapshot_));
    ++next_snapshot_;
  }
}

void Compactor::AddGyrationRow(int k, double t) {
  const double phi = SolidFraction(Height(), spec_.tilt);
  result_.gyrations.push_back({k, t, Height(), phi, 100.0 * (1.0 - phi)});
}

void Compactor::Histogram(double t) {
  result_.histograms.push_back(
      MakeForceHistogram(ContactNormalForces(*sim_), spec_.histogram_bins, t));
}

void Compactor::Gyrate() {
  const auto started = Clock::now();
  const GyratorySpec& s = spec_;
  const double dt = sim_->time_step();
  std::vector<double> histogram_times = s.histogram_times;
  std::sort(histogram_times.begin(), histogram_times.end());
  const int check = std::max(1, s.guards.check_interval);
  for (;;) {
    sim_->Step();
    const double t = sim_->time() - loop_.t0;
    const double p = ServoPressure(sim_->walls()[bottom_]);
    loop_.pressure_sum += p;
    loop_.pressure_sq += p * p;
    loop_.pressure_n += 1.0;
    // Before a checkpoint of this step, so that a resumed run (which takes
    // those due after it) neither repeats nor skips one.
    TakeDueSnapshots(t);

    if (sim_->step_count() % check == 0 ||
        sim_->last_max_overlap_ratio() > sim_->config().guards.max_overlap_ratio) {
      if (auto trip = sim_->CheckGuards()) {
        result_.failure = trip;
        return;
      }
      if (auto trip = ContainmentCheck()) {
        result_.failure = trip;
        return;
      }
      if (Cancelled()) {
        cancelled_ = true;
        break;
      }
      if (hooks_.checkpoint_due && hooks_.on_checkpoint && hooks_.checkpoint_due()) {
        hooks_.on_checkpoint(SaveCheckpoint(), result_.samples.size());
      }
    }
    const int gyration = static_cast<int>(std::floor(s.gyration_speed * t + 1e-9));
    if (gyration > loop_.last_gyration) {
      loop_.last_gyration = gyration;
      AddGyrationRow(gyration, t);
    }
    while (loop_.next_histogram < histogram_times.size() &&
           t >= histogram_times[loop_.next_histogram] - 0.5 * dt) {
      Histogram(t);
      ++loop_.next_histogram;
    }
    const bool duration_done = s.duration > 0.0 && t >= s.duration - 0.5 * dt;
    const bool gyrations_done = s.gyrations > 0.0 && s.gyration_speed * t >= s.gyrations - 1e-9;
    if (t >= loop_.next_sample - 0.5 * dt || duration_done || gyrations_done) {
      const CompactionSample c = Sample(t);
      loop_.next_sample = NextSampleTime(loop_.next_sample);
      if (s.target_solid_fraction > 0.0 && c.solid_fraction >= s.target_solid_fraction) {
        result_.stop_reason = "target_solid_fraction";
        break;
      }
    }
    if (duration_done) {
      result_.stop_reason = "duration";
      break;
    }
    if (gyrations_done) {
      result_.stop_reason = "gyrations";
      break;
    }
  }
  if (cancelled_) result_.stop_reason = "cancelled";
  Histogram(sim_->time() - loop_.t0);
  const double phi = result_.samples.empty() ? 0.0 : result_.samples.back().solid_fraction;
  Report("load_and_gyrate", sim_->time() - loop_.t0, phi, result_.stop_reason, started);
}

namespace {
constexpr std::uint64_t kCheckpointTag = 0x3230305259474747ULL;  // "GGGYR002": samples with phi_core
constexpr std::uint64_t kCheckpointTagV1 = 0x3130305259474747ULL;  // "GGGYR001"

// A sample as GGGYR001 checkpoints stored it: CompactionSample without
// its last field, the core solid fraction.
struct CompactionSampleV1 {
  double time, t_hat, t_tilde, gyrations, height, solid_fraction, pressure, pressure_rms,
      coordination, kinetic_energy, max_overlap_ratio;
};

std::vector<CompactionSample> FromV1(const std::vector<CompactionSampleV1>& old) {
  std::vector<CompactionSample> out;
  for (const CompactionSampleV1& o : old) {
    out.push_back({o.time, o.t_hat, o.t_tilde, o.gyrations, o.height, o.solid_fraction, o.pressure,
                   o.pressure_rms, o.coordination, o.kinetic_energy, o.max_overlap_ratio,
                   std::numeric_limits<double>::quiet_NaN()});
  }
  return out;
}

// What must match between the spec that wrote a checkpoint and the one resuming.
std::vector<double> Fingerprint(const GyratorySpec& s) {
  return {static_cast<double>(GyratoryParticleCount(s)), static_cast<double>(s.seed),
          s.mean_diameter, s.size_spread, s.material.youngs_modulus * s.stiffness_scale,
          GyratoryMoldDiameter(s), s.tilt, s.gyration_speed, s.pressure, s.lubrication.viscosity,
          s.rayleigh_fraction, s.time_step, static_cast<double>(s.threads)};
}
}  // namespace

std::string Compactor::SaveCheckpoint() const {
  ByteWriter out;
  out.Put(kCheckpointTag);
  out.PutVector(Fingerprint(spec_));
  sim_->SaveState(out);
  out.Put(loop_.t0);
  out.Put(loop_.next_sample);
  out.Put(loop_.pressure_sum);
  out.Put(loop_.pressure_sq);
  out.Put(loop_.pressure_n);
  out.Put(loop_.last_gyration);
  out.Put<std::uint64_t>(loop_.next_histogram);
  out.Put(loop_.wall_seconds_before + Since(run_started_));
  out.PutVector(result_.samples);
  out.PutVector(result_.gyrations);
  out.Put<std::uint64_t>(result_.stages.size());
  for (const StageReport& r : result_.stages) {
    out.PutString(r.name);
    out.Put(r.end_time);
    out.Put(r.solid_fraction);
    out.Put(r.kinetic_energy);
    out.Put(r.wall_seconds);
    out.PutString(r.note);
  }
  out.Put<std::uint64_t>(result_.histograms.size());
  for (const ForceHistogram& h : result_.histograms) {
    out.Put(h.time);
    out.Put(h.mean_force);
    out.Put(h.contacts);
    out.PutVector(h.edges);
    out.PutVector(h.density);
    out.PutVector(h.counts);
  }
  return out.Take();
}

void Compactor::RestoreCheckpoint(const std::string& bytes) {
  ByteReader in(bytes);
  const auto tag = in.Get<std::uint64_t>();
  if (tag != kCheckpointTag && tag != kCheckpointTagV1) {
    throw std::runtime_error("not a gyratory checkpoint (bad tag)");
  }
  if (in.GetVector<double>() != Fingerprint(spec_)) {
    throw std::runtime_error("the checkpoint was written for another spec");
  }
  sim_->RestoreState(in);
  loop_.t0 = in.Get<double>();
  loop_.next_sample = in.Get<double>();
  loop_.pressure_sum = in.Get<double>();
  loop_.pressure_sq = in.Get<double>();
  loop_.pressure_n = in.Get<double>();
  loop_.last_gyration = in.Get<int>();
  loop_.next_histogram = in.Get<std::uint64_t>();
  loop_.wall_seconds_before = in.Get<double>();
  result_.samples = tag == kCheckpointTag ? in.GetVector<CompactionSample>()
                                          : FromV1(in.GetVector<CompactionSampleV1>());
  result_.gyrations = in.GetVector<GyrationRow>();
  result_.stages.resize(in.Get<std::uint64_t>());
  for (StageReport& r : result_.stages) {
    r.name = in.GetString();
    r.end_time = in.Get<double>();
    r.solid_fraction = in.Get<double>();
    r.kinetic_energy = in.Get<double>();
    r.wall_seconds = in.Get<double>();
    r.note = in.GetString();
  }
  result_.histograms.resize(in.Get<std::uint64_t>());
  for (ForceHistogram& h : result_.histograms) {
    h.time = in.Get<double>();
    h.mean_force = in.Get<double>();
    h.contacts = in.Get<int>();
    h.edges = in.GetVector<double>();
    h.density = in.GetVector<double>();
    h.counts = in.GetVector<int>();
  }
  if (!in.done()) throw std::runtime_error("checkpoint has trailing bytes");
}

void Compactor::Run(const std::string* resume_from) {
  const auto started = run_started_ = Clock::now();
  result_.time_scales = ComputeTimeScales(spec_);
  snapshot_times_ = GyratorySnapshotTimes(spec_);
  if (resume_from) {
    // Re-create the scene (the fill is deterministic), then overwrite its
    // state with the checkpoint and carry on with stage IV.
    muted_ = true;
    const bool ok = Fill();
    muted_ = false;
    if (!ok) return;
    RestoreCheckpoint(*resume_from);
    result_.statistics.time_step = LoadingTimeStep();
    // The snapshots due by the checkpoint's step were taken before it.
    const double t = sim_->time() - loop_.t0;
    while (next_snapshot_ < snapshot_times_.size() &&
           t >= snapshot_times_[next_snapshot_] - 0.5 * sim_->time_step()) {
      ++next_snapshot_;
    }
    Gyrate();
  } else if (Fill() && Settle() && Tilt() && StartLoading()) {
    Gyrate();
  }
  if (cancelled_ && result_.stop_reason.empty()) result_.stop_reason = "cancelled";
  if (!sim_) return;
  RunStatistics& st = result_.statistics;
  st.steps = sim_->step_count();
  st.particles = static_cast<std::int64_t>(sim_->particles().size());
  st.simulated_time = sim_->time();
  st.wall_seconds = loop_.wall_seconds_before + Since(started);
  st.neighbor_builds = sim_->neighbor_list().build_count();
  if (st.steps > 0 && st.particles > 0) {
    st.ns_per_particle_step = 1e9 * st.wall_seconds /
                              (static_cast<double>(st.steps) * static_cast<double>(st.particles));
  }
}

}  // namespace

std::vector<double> GyratorySnapshotTimes(const GyratorySpec& s) {
  const double horizon =
      s.duration > 0.0 ? s.duration
                       : (s.gyrations > 0.0 && s.gyration_speed > 0.0 ? s.gyrations / s.gyration_speed
                                                                       : 0.0);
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
