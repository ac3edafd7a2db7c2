// The compactor's stages: fill, settle, tilt, load and gyrate (Run drives them).
#include "scenes/compactor.h"

namespace gyrocomp::core::compactor {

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
  const Particles& p = sim_->Whole().particles();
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
  fill_height_ =
      n * MeanVolume(s) / (kFillSolidFraction * std::numbers::pi * radius_ * radius_) + 2.0 * r_max;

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
  if (hooks_.min_pairs_per_thread) config.min_pairs_per_thread = *hooks_.min_pairs_per_thread;
  config.communicator = hooks_.communicator;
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
  const double mean_mass = specimen_mass_ / static_cast<double>(sim_->Whole().particles().size());
  const double threshold = spec_.settle_energy_ratio *
                           static_cast<double>(sim_->Whole().particles().size()) * mean_mass * kGravity *
                           spec_.mean_diameter;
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
  plate.servo = ServoControl{s.pressure,
                             area,
                             s.plate_mass > 0.0 ? s.plate_mass : specimen_mass_,
                             s.plate_damping_ratio,
                             loop_.t0,
                             GyratoryLoadTime(s)};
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
  st.particles = static_cast<std::int64_t>(sim_->Whole().particles().size());
  st.simulated_time = sim_->time();
  st.wall_seconds = loop_.wall_seconds_before + Since(started);
  st.neighbor_builds = sim_->neighbor_list().build_count();
  if (st.steps > 0 && st.particles > 0) {
    st.ns_per_particle_step =
        1e9 * st.wall_seconds / (static_cast<double>(st.steps) * static_cast<double>(st.particles));
  }
}

}  // namespace gyrocomp::core::compactor
