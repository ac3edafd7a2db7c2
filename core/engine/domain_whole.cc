// The whole scene gathered from its ranks (Simulation::Whole): every rank's
// own particles, their wall histories and their rows of the list, put
// together in the whole order. Rank r's own particles are the whole
// scene's [layer_start[cut[r]], layer_start[cut[r + 1]]), and each pair is
// in the row of one own particle of one rank, so the pieces in rank order
// are one rank's arrays and list, entry for entry.
#include <stdexcept>

#include "engine/domain.h"
#include "engine/force_pass.h"
#include "gyrocomp/core/simulation.h"

namespace gyrocomp::core {
namespace {

template <typename T>
void PutRange(ByteWriter& out, const std::vector<T>& v, std::size_t begin, std::size_t end) {
  out.PutVector(std::vector<T>(v.begin() + begin, v.begin() + end));
}

template <typename T>
void Append(std::vector<T>& to, ByteReader& in) {
  const std::vector<T> part = in.GetVector<T>();
  to.insert(to.end(), part.begin(), part.end());
}

}  // namespace

const Simulation& Simulation::Whole() const {
  if (!domain_) return *this;
  if (domain_->whole_version != domain_->version) GatherWhole();
  // What may change between steps without a step: the walls, the clock and
  // the settings.
  Simulation& w = *whole_;
  for (std::size_t k = 0; k < walls_.size(); ++k) w.walls_.walls()[k] = walls_.walls()[k];
  w.time_ = time_;
  w.steps_ = steps_;
  w.config_.time_step = config_.time_step;
  w.config_.guards = config_.guards;
  w.config_.lubrication = config_.lubrication;
  w.rotation_ = rotation_;
  w.predict_velocities_ = predict_velocities_;
  w.max_overlap_ratio_ = max_overlap_ratio_;
  w.max_overlap_particle_ = max_overlap_particle_;
  w.sliding_contacts_ = sliding_contacts_;
  w.energy_reference_ = energy_reference_;
  w.energy_scale_ = energy_scale_;
  return w;
}

void Simulation::GatherWhole() const {
  const DomainState& d = *domain_;
  const std::size_t b = d.owned_begin, e = d.owned_end;
  const Particles& p = particles_;
  ByteWriter out;
  PutRange(out, p.id, b, e);
  PutRange(out, p.material, b, e);
  PutRange(out, p.radius, b, e);
  PutRange(out, p.inv_mass, b, e);
  PutRange(out, p.inv_inertia, b, e);
  PutRange(out, p.position, b, e);
  PutRange(out, p.velocity, b, e);
  PutRange(out, p.angular_velocity, b, e);
  PutRange(out, p.force, b, e);
  PutRange(out, p.torque, b, e);
  for (std::size_t w = 0; w < walls_.size(); ++w) {
    for (std::size_t c = 0; c < walls_.history_channels(); ++c) {
      PutRange(out, walls_.channel(w, c), b, e);
    }
  }
  // The own rows, their partners by whole index.
  const NeighborList& list = neighbors_;
  const std::uint32_t k0 = list.offsets()[b], k1 = list.offsets()[e];
  std::vector<std::uint32_t> lengths(e - b);
  for (std::size_t i = b; i < e; ++i) lengths[i - b] = list.offsets()[i + 1] - list.offsets()[i];
  std::vector<std::uint32_t> partners(k1 - k0);
  for (std::uint32_t k = k0; k < k1; ++k) {
    partners[k - k0] = static_cast<std::uint32_t>(d.whole_index[list.partners()[k]]);
  }
  out.PutVector(lengths);
  out.PutVector(partners);
  const ContactHistories& histories = list.histories();
  for (std::size_t c = 0; c < histories.channels(); ++c) {
    PutRange(out, histories.channel(c), k0, k1);
  }
  PutRange(out, list.reference_positions(), b, e);

  const std::vector<std::string> parts = d.comm.AllGather(out.bytes());
  Simulation& whole = *whole_;
  Particles& wp = whole.particles_;
  wp.Resize(0);
  const std::size_t channels = walls_.history_channels();
  std::vector<std::vector<Vec3>> wall_channels(walls_.size() * channels);
  std::vector<std::uint32_t> offsets{0}, all_partners;
  std::vector<std::vector<Vec3>> list_channels(histories.channels());
  std::vector<Vec3> reference;
  for (const std::string& part : parts) {
    ByteReader in(part);
    Append(wp.id, in);
    Append(wp.material, in);
    Append(wp.radius, in);
    Append(wp.inv_mass, in);
    Append(wp.inv_inertia, in);
    Append(wp.position, in);
    Append(wp.velocity, in);
    Append(wp.angular_velocity, in);
    Append(wp.force, in);
    Append(wp.torque, in);
    for (auto& channel : wall_channels) Append(channel, in);
    for (const std::uint32_t length : in.GetVector<std::uint32_t>()) {
      offsets.push_back(offsets.back() + length);
    }
    Append(all_partners, in);
    for (auto& channel : list_channels) Append(channel, in);
    Append(reference, in);
  }
  wp.Resize(wp.id.size());  // the count follows the arrays
  if (wp.size() != d.global_count || offsets.size() != wp.size() + 1) {
    throw std::logic_error("the ranks' particles do not make up the whole scene");
  }
  whole.walls_ = walls_;
  for (std::size_t w = 0; w < walls_.size(); ++w) {
    for (std::size_t c = 0; c < channels; ++c) {
      whole.walls_.channel(w, c) = std::move(wall_channels[w * channels + c]);
    }
  }
  whole.neighbors_ = NeighborList(list.skin(), list.extra_range());
  whole.neighbors_.Assign(std::move(offsets), std::move(all_partners), std::move(list_channels),
                          std::move(reference), list.build_count(), wp.radius);
  ++whole.list_epoch_;
  whole.SplitRows();
  whole.RebuildWallCandidates();
  domain_->whole_version = d.version;
}

}  // namespace gyrocomp::core
