// The compactor's checkpoint: the engine's state and stage IV's bookkeeping.
#include "scenes/compactor.h"

namespace gyrocomp::core::compactor {

namespace {
constexpr std::uint64_t kCheckpointTag =
    0x3230305259474747ULL;  // "GGGYR002": samples with phi_core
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
  return {static_cast<double>(GyratoryParticleCount(s)),
          static_cast<double>(s.seed),
          s.mean_diameter,
          s.size_spread,
          s.material.youngs_modulus * s.stiffness_scale,
          GyratoryMoldDiameter(s),
          s.tilt,
          s.gyration_speed,
          s.pressure,
          s.lubrication.viscosity,
          s.rayleigh_fraction,
          s.time_step,
          static_cast<double>(s.threads)};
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

}  // namespace gyrocomp::core::compactor
