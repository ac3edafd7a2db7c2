// What the compactor records: samples on its schedule, the core's solid
// fraction, per-gyration rows, histograms and snapshots.
#include "scenes/compactor.h"

namespace gyrocomp::core::compactor {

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
  const ContactSummary contacts = SummarizeContacts(sim_->Whole());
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
  const Particles& p = sim_->Whole().particles();
  return SolidsVolumeInRegion(p.position, p.radius, core) / core.Volume();
}

void Compactor::TakeSnapshot(const char* stage, double time, double scheduled, int index) {
  if (!hooks_.on_snapshot) return;
  static const std::vector<std::string> kWallNames = {"bottom_plate", "top_plate", "mold"};
  Snapshot snapshot = CaptureSnapshot(sim_->Whole(), kWallNames);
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
      MakeForceHistogram(ContactNormalForces(sim_->Whole()), spec_.histogram_bins, t));
}

}  // namespace gyrocomp::core::compactor
