// A split scene's layout (domain.h): the cut into slabs of whole layers,
// the start on every rank from the whole scene's state, and each rank's
// own range, ghosts and place of its particles in the whole order.
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "contact/contact_model.h"
#include "engine/domain.h"
#include "engine/force_pass.h"
#include "gyrocomp/core/simulation.h"
#include "gyrocomp/core/walls.h"

namespace gyrocomp::core {

int DomainState::OwnerOf(long layer) const {
  // The last rank whose cut is at or below the layer owns it (a rank with
  // no layers has cut[r] == cut[r + 1] and owns none).
  const auto it = std::upper_bound(cut.begin(), cut.end() - 1, layer);
  return static_cast<int>(it - cut.begin()) - 1;
}

std::vector<long> CutLayers(const std::vector<double>& work, const std::vector<double>& shares) {
  const int ranks = static_cast<int>(shares.size());
  const long layers = static_cast<long>(work.size());
  std::vector<double> before(work.size() + 1, 0.0);
  for (std::size_t l = 0; l < work.size(); ++l) before[l + 1] = before[l] + work[l];
  const double total = before.back();
  std::vector<long> cut(static_cast<std::size_t>(ranks) + 1, 0);
  cut.back() = layers;
  double share_below = 0.0;
  for (int r = 1; r < ranks; ++r) {
    // The cut whose work below comes nearest the shares of the ranks below.
    share_below += shares[static_cast<std::size_t>(r) - 1];
    const double target = total * share_below;
    long best = cut[static_cast<std::size_t>(r) - 1];
    for (long l = best; l <= layers; ++l) {
      const auto miss = [&](long at) { return std::abs(before[static_cast<std::size_t>(at)] - target); };
      if (miss(l) < miss(best)) best = l;
      if (before[static_cast<std::size_t>(l)] > target) break;
    }
    cut[static_cast<std::size_t>(r)] = best;
  }
  return cut;
}

void AddWork(const WorkInputs& in, std::size_t i, const std::vector<long>& layer,
             std::vector<double>& work) {
  const NeighborList& list = in.list;
  const Particles& p = in.particles;
  const long l = layer[i];
  double own = kParticleWork;
  for (std::uint32_t k = list.offsets()[i]; k < list.offsets()[i + 1]; ++k) {
    const std::size_t j = list.partners()[k];
    const double d2 = SquaredNorm(p.position[i] - p.position[j]);
    const double touch = p.radius[i] + p.radius[j];
    double cost = 1.0;
    if (d2 < touch * touch) cost += kContactWork;
    if (in.fluid_reach > 0.0 && d2 < (touch + in.fluid_reach) * (touch + in.fluid_reach)) {
      cost += kFluidWork;
    }
    own += cost;
    // A pair with the next layer up is computed there too where a cut falls
    // between them (a ghost row): counted with that layer.
    if (layer[j] == l + 1) work[static_cast<std::size_t>(l) + 1] += cost;
  }
  for (const Wall& wall : in.walls) {
    if (SphereWallContact(wall, p.position[i], p.radius[i]).overlap > 0.0) own += kContactWork;
  }
  work[static_cast<std::size_t>(l)] += own;
}

std::size_t Simulation::owned_begin() const { return domain_ ? domain_->owned_begin : 0; }
std::size_t Simulation::owned_end() const {
  return domain_ ? domain_->owned_end : particles_.size();
}

void Simulation::InitializeSplit() {
  // The whole scene starts as one rank starts it, on every rank; each then
  // keeps its share. The copy stays: it is what Whole() gathers into.
  // Its first force pass runs on as many threads as this engine's, which
  // sums the forces as one rank with those threads does; its team then goes:
  // the copy only measures.
  EngineConfig whole_config = config_;
  whole_config.communicator = nullptr;
  whole_ = std::make_unique<Simulation>(materials_, whole_config);
  whole_->particles_ = particles_;
  whole_->walls_ = walls_;
  whole_->Initialize();
  whole_->pass_->team.reset();
  whole_->SplitRows();
  if (!whole_->contact_models_.empty()) {
    throw std::invalid_argument(
        "contact models (a material's rolling_friction > 0) run on one rank only; got " +
        std::to_string(config_.communicator->size()) + " ranks");
  }
  pair_params_ = whole_->pair_params_;
  model_history_size_ = 0;
  rotation_ = whole_->rotation_;
  predict_velocities_ = whole_->predict_velocities_;
  vector_kernel_ = whole_->vector_kernel_;
  vector_lanes_ = whole_->vector_lanes_;
  config_.skin = whole_->config_.skin;
  energy_reference_ = whole_->energy_reference_;
  energy_scale_ = whole_->energy_scale_;
  if (config_.threads > 1) pass_->team = std::make_unique<ThreadTeam>(config_.threads);
  domain_ = std::make_unique<DomainState>(*config_.communicator);
  domain_->max_radius = 0.0;
  for (double r : particles_.radius) domain_->max_radius = std::max(domain_->max_radius, r);
  initialized_ = true;
  ScatterFrom(*whole_);
}

void Simulation::ScatterFrom(const Simulation& whole) {
  DomainState& d = *domain_;
  const Particles& wp = whole.particles_;
  const std::size_t n_all = wp.size();
  d.global_count = n_all;
  const NeighborList& list = whole.neighbors_;
  const std::vector<Vec3>& ref = list.reference_positions();
  if (ref.size() != n_all) throw std::logic_error("a split scene starts from a built list");
  // The grid and layers of the whole list's last build.
  d.grid = MakeCellGrid(BoundsOf(ref), n_all, list.MinCell(d.max_radius));
  std::vector<long> layer(n_all);
  std::vector<std::int64_t> per_layer(static_cast<std::size_t>(d.layers()), 0);
  std::vector<double> work(per_layer.size(), 0.0);
  for (std::size_t i = 0; i < n_all; ++i) {
    layer[i] = d.grid.LayerOf(ref[i]);
    ++per_layer[static_cast<std::size_t>(layer[i])];
    AddWork({list, wp, whole.walls_.walls(), FluidReach(whole.config_.lubrication)}, i, layer,
            work);
  }
  d.shares.assign(static_cast<std::size_t>(d.ranks), 1.0 / d.ranks);
  d.cut = CutLayers(work, d.shares);
  d.force_seconds_at_cut = d.force_seconds;
  d.layer_start.assign(per_layer.size() + 1, 0);
  for (std::size_t l = 0; l < per_layer.size(); ++l) {
    d.layer_start[l + 1] = d.layer_start[l] + per_layer[l];
  }
  // This rank's layers and the ghost layer either side: a run of the
  // whole order (sorted by cell, z slowest).
  const long first = d.cut[d.rank], last = d.cut[d.rank + 1];
  const long lo = d.owns_layers() ? std::max(first - 1, 0L) : first;
  const long hi = d.owns_layers() ? std::min(last + 1, d.layers()) : first;
  const auto a = static_cast<std::size_t>(d.layer_start[static_cast<std::size_t>(lo)]);
  const auto b = static_cast<std::size_t>(d.layer_start[static_cast<std::size_t>(hi)]);
  const std::size_t n = b - a;

  auto slice = [&](const auto& v) { return std::vector(v.begin() + a, v.begin() + b); };
  particles_.Resize(n);
  particles_.id = slice(wp.id);
  particles_.material = slice(wp.material);
  particles_.radius = slice(wp.radius);
  particles_.inv_mass = slice(wp.inv_mass);
  particles_.inv_inertia = slice(wp.inv_inertia);
  particles_.position = slice(wp.position);
  particles_.velocity = slice(wp.velocity);
  particles_.angular_velocity = slice(wp.angular_velocity);
  particles_.force = slice(wp.force);
  particles_.torque = slice(wp.torque);
  walls_ = whole.walls_;
  for (std::size_t w = 0; w < walls_.size(); ++w) {
    for (std::size_t c = 0; c < walls_.history_channels(); ++c) {
      walls_.channel(w, c) = slice(whole.walls_.channel(w, c));
    }
  }
  // The rows of these particles, with their partners among them (a half
  // list's partners come later in the order, so those before b).
  const ContactHistories& histories = list.histories();
  std::vector<std::uint32_t> offsets(n + 1, 0), partners;
  std::vector<std::vector<Vec3>> channels(histories.channels());
  for (std::size_t i = a; i < b; ++i) {
    for (std::uint32_t k = list.offsets()[i]; k < list.offsets()[i + 1]; ++k) {
      const std::size_t j = list.partners()[k];
      if (j >= b) continue;
      partners.push_back(static_cast<std::uint32_t>(j - a));
      for (std::size_t c = 0; c < channels.size(); ++c) {
        channels[c].push_back(histories.channel(c).empty() ? Vec3{} : histories.channel(c)[k]);
      }
    }
    offsets[i - a + 1] = static_cast<std::uint32_t>(partners.size());
  }
  neighbors_ = NeighborList(list.skin(), list.extra_range());
  neighbors_.Assign(std::move(offsets), std::move(partners), std::move(channels), slice(ref),
                    list.build_count(), particles_.radius);
  LayOutRank(slice(layer));
  neighbors_.KeepPairsReaching(d.owned_begin, d.owned_end);

  time_ = whole.time_;
  steps_ = whole.steps_;
  config_.time_step = whole.config_.time_step;
  config_.guards = whole.config_.guards;
  config_.lubrication = whole.config_.lubrication;
  rotation_ = whole.rotation_;
  predict_velocities_ = whole.predict_velocities_;
  max_overlap_ratio_ = whole.max_overlap_ratio_;
  max_overlap_particle_ = whole.max_overlap_particle_;
  sliding_contacts_ = whole.sliding_contacts_;
  energy_reference_ = whole.energy_reference_;
  energy_scale_ = whole.energy_scale_;
  ++list_epoch_;
  SplitRows();
  RebuildWallCandidates();
  ++d.version;
}

void Simulation::LayOutRank(const std::vector<long>& layer) {
  DomainState& d = *domain_;
  const std::size_t n = layer.size();
  const long first = d.cut[d.rank], last = d.cut[d.rank + 1];
  auto first_at = [&](long l) {
    return static_cast<std::size_t>(std::lower_bound(layer.begin(), layer.end(), l) - layer.begin());
  };
  d.owned_begin = first_at(first);
  d.owned_end = first_at(last);
  d.first_layer_end = first_at(first + 1);
  d.last_layer_begin = std::max(d.owned_begin, first_at(last - 1));
  d.below = d.owns_layers() && first > 0 ? d.OwnerOf(first - 1) : -1;
  d.above = d.owns_layers() && last < d.layers() ? d.OwnerOf(last) : -1;
  d.whole_index.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t layer_first = (i > 0 && layer[i - 1] == layer[i]) ? SIZE_MAX : i;
    if (layer_first != SIZE_MAX) {
      d.whole_index[i] = d.layer_start[static_cast<std::size_t>(layer[i])];
    } else {
      d.whole_index[i] = d.whole_index[i - 1] + 1;
    }
  }
  d.wall_terms.assign(1, std::vector<std::vector<WallTerm>>(walls_.size()));
}

}  // namespace gyrocomp::core
