// Checkpointing of the engine: every piece of dynamic state, in a fixed order.
#include <algorithm>
#include <stdexcept>

#include "gyrocomp/core/simulation.h"

#include "engine/domain.h"

namespace gyrocomp::core {
namespace {

constexpr std::uint64_t kEngineStateTag = 0x32454e49474e4547ULL;  // "GENGINE2"
// The first layout, without the servo's integral term: still read (the
// integral then starts from zero).
constexpr std::uint64_t kEngineStateTagV1 = 0x31454e49474e4547ULL;  // "GENGINE1"

}  // namespace

void NeighborList::SaveState(ByteWriter& out) const {
  out.Put(skin_);
  out.Put(extra_range_);
  out.Put(builds_);
  out.PutVector(offsets_);
  out.PutVector(partners_);
  out.PutVector(histories_.channel(0));
  out.PutVector(reference_positions_);
  // Only where a contact model keeps history: a state without is as before.
  for (std::size_t c = 1; c < histories_.channels(); ++c) out.PutVector(histories_.channel(c));
}

void NeighborList::RestoreState(ByteReader& in, const std::vector<double>& radius) {
  skin_ = in.Get<double>();
  extra_range_ = in.Get<double>();
  builds_ = in.Get<std::uint64_t>();
  offsets_ = in.GetVector<std::uint32_t>();
  partners_ = in.GetVector<std::uint32_t>();
  histories_.channel(0) = in.GetVector<Vec3>();
  reference_positions_ = in.GetVector<Vec3>();
  for (std::size_t c = 1; c < histories_.channels(); ++c) {
    histories_.channel(c) = in.GetVector<Vec3>();
  }
  // A list never built is empty (the next step builds it).
  const bool never_built = offsets_.empty() && partners_.empty() && histories_.Fits(0) &&
                           reference_positions_.empty();
  const bool consistent =
      never_built ||
      (offsets_.size() == radius.size() + 1 && reference_positions_.size() == radius.size() &&
       histories_.Fits(partners_.size()) && offsets_.back() == partners_.size() &&
       std::all_of(partners_.begin(), partners_.end(),
                   [&](std::uint32_t j) { return j < radius.size(); }));
  if (!consistent) throw std::runtime_error("engine state has an inconsistent neighbour list");
  // A state saved by this build has its rows in this order already (the
  // partition keeps it); an older one gets them sorted now.
  PartitionRows(reference_positions_, radius);
}

void Simulation::SaveState(ByteWriter& out) const {
  if (domain_) {
    // One rank's state: a split run's checkpoint resumes on any rank count.
    Whole().SaveState(out);
    return;
  }
  out.Put(kEngineStateTag);
  out.Put(time_);
  out.Put(steps_);
  out.Put(config_.time_step);
  out.Put(config_.guards);
  out.Put(config_.lubrication);
  out.Put<std::uint8_t>(rotation_ ? 1 : 0);
  out.Put<std::uint8_t>(predict_velocities_ ? 1 : 0);
  const Particles& p = particles_;
  out.PutVector(p.id);
  out.PutVector(p.material);
  out.PutVector(p.radius);
  out.PutVector(p.inv_mass);
  out.PutVector(p.inv_inertia);
  out.PutVector(p.position);
  out.PutVector(p.velocity);
  out.PutVector(p.angular_velocity);
  out.PutVector(p.force);
  out.PutVector(p.torque);
  walls_.SaveState(out);
  neighbors_.SaveState(out);
  out.Put(max_overlap_ratio_);
  out.Put(max_overlap_particle_);
  out.Put(sliding_contacts_);
  out.Put(energy_reference_);
  out.Put(energy_scale_);
}

void Simulation::RestoreState(ByteReader& in) {
  if (!initialized_) throw std::logic_error("Simulation::RestoreState before Initialize");
  if (domain_) {
    whole_->RestoreState(in);
    ScatterFrom(*whole_);
    return;
  }
  const auto tag = in.Get<std::uint64_t>();
  if (tag != kEngineStateTag && tag != kEngineStateTagV1) {
    throw std::runtime_error("not an engine state (bad tag)");
  }
  const bool with_integral = tag == kEngineStateTag;
  ++list_epoch_;  // the restored list's entries are not the ones tracked
  time_ = in.Get<double>();
  steps_ = in.Get<std::int64_t>();
  config_.time_step = in.Get<double>();
  config_.guards = in.Get<GuardConfig>();
  config_.lubrication = in.Get<LubricationParams>();
  rotation_ = in.Get<std::uint8_t>() != 0;
  predict_velocities_ = in.Get<std::uint8_t>() != 0;
  Particles& p = particles_;
  const std::size_t n = p.size();
  p.id = in.GetVector<std::int64_t>();
  p.material = in.GetVector<int>();
  p.radius = in.GetVector<double>();
  p.inv_mass = in.GetVector<double>();
  p.inv_inertia = in.GetVector<double>();
  p.position = in.GetVector<Vec3>();
  p.velocity = in.GetVector<Vec3>();
  p.angular_velocity = in.GetVector<Vec3>();
  p.force = in.GetVector<Vec3>();
  p.torque = in.GetVector<Vec3>();
  if (p.size() != n || p.position.size() != n || p.torque.size() != n) {
    throw std::runtime_error("engine state has another particle count");
  }
  walls_.RestoreState(in, n, with_integral);
  neighbors_.RestoreState(in, particles_.radius);
  SplitRows();
  RebuildWallCandidates();
  max_overlap_ratio_ = in.Get<double>();
  max_overlap_particle_ = in.Get<std::int64_t>();
  sliding_contacts_ = in.Get<std::int64_t>();
  energy_reference_ = in.Get<double>();
  energy_scale_ = in.Get<double>();
}

}  // namespace gyrocomp::core
