// A split scene's rebuild (domain.h): the ranks agree on the grid over the
// whole scene and on the cut into slabs, send each particle to the rank
// owning its layer now (and as a ghost to the ranks beside that layer), and
// each pair's contact histories to the ranks that will list the pair. Each
// rank then sorts its particles by their place in the last whole order and
// builds its list on the common grid, as one rank's build would order them.
#include <algorithm>
#include <cstring>
#include <stdexcept>
#include <unordered_map>
#include <unordered_set>

#include "engine/domain.h"
#include "engine/force_pass.h"
#include "gyrocomp/core/simulation.h"

namespace gyrocomp::core {
namespace {

constexpr Vec3 kZero{};

// A particle on its way: its state and its place in the last whole order.
struct Moving {
  std::int64_t id = 0;
  std::int64_t place = 0;
  std::int64_t material = 0;
  std::int64_t own = 0;  // 1: the receiver owns it, 0: a ghost there
  double radius = 0.0, inv_mass = 0.0, inv_inertia = 0.0;
  Vec3 position, velocity, angular_velocity, force, torque;
};

// A pair's histories, seen from `first`, keyed by the stable ids.
struct PairKey {
  std::int64_t first = 0, second = 0;
  bool operator==(const PairKey&) const = default;
};
struct PairKeyHash {
  std::size_t operator()(const PairKey& k) const {
    return std::hash<std::int64_t>()(k.first) * 1000003u ^ std::hash<std::int64_t>()(k.second);
  }
};

// What one rank sends another at a rebuild.
struct Outbox {
  std::vector<Moving> particles;
  std::vector<Vec3> wall_histories;  // per particle, every wall's channels
  std::vector<PairKey> pairs;
  std::vector<Vec3> pair_histories;  // per pair, every channel
};

std::string Encode(const Outbox& box) {
  ByteWriter out;
  out.PutVector(box.particles);
  out.PutVector(box.wall_histories);
  out.PutVector(box.pairs);
  out.PutVector(box.pair_histories);
  return out.Take();
}

Outbox Decode(const std::string& bytes) {
  ByteReader in(bytes);
  Outbox box;
  box.particles = in.GetVector<Moving>();
  box.wall_histories = in.GetVector<Vec3>();
  box.pairs = in.GetVector<PairKey>();
  box.pair_histories = in.GetVector<Vec3>();
  return box;
}

}  // namespace

void Simulation::RebuildSplit(NeighborList* fresh) {
  DomainState& d = *domain_;
  Particles& p = particles_;
  const std::size_t b = d.owned_begin, e = d.owned_end;
  // The grid over the whole scene as it is now.
  Box mine = BoundsOf(std::vector<Vec3>(p.position.begin() + b, p.position.begin() + e));
  ByteWriter box_out;
  box_out.Put(mine);
  Box box = mine;
  for (const std::string& part : d.comm.AllGather(box_out.bytes())) {
    ByteReader in(part);
    const Box other = in.Get<Box>();
    box.lo = {std::min(box.lo.x, other.lo.x), std::min(box.lo.y, other.lo.y),
              std::min(box.lo.z, other.lo.z)};
    box.hi = {std::max(box.hi.x, other.hi.x), std::max(box.hi.y, other.hi.y),
              std::max(box.hi.z, other.hi.z)};
  }
  const NeighborList& range_list = fresh ? *fresh : neighbors_;
  d.grid = MakeCellGrid(box, d.global_count, range_list.MinCell(d.max_radius));
  const long layers = d.layers();
  // The particles per layer over all ranks, and the cut.
  const std::size_t n = p.size();
  std::vector<long> layer(n);
  for (std::size_t i = 0; i < n; ++i) layer[i] = d.grid.LayerOf(p.position[i]);
  std::vector<std::int64_t> per_layer(static_cast<std::size_t>(layers), 0);
  std::vector<double> work(per_layer.size(), 0.0);
  const WorkInputs inputs{neighbors_, p, walls_.walls(), FluidReach(config_.lubrication)};
  for (std::size_t i = b; i < e; ++i) {
    ++per_layer[static_cast<std::size_t>(layer[i])];
    AddWork(inputs, i, layer, work);
  }
  {
    ByteWriter out;
    out.PutVector(per_layer);
    out.PutVector(work);
    out.Put(d.force_seconds - d.force_seconds_at_cut);
    std::fill(per_layer.begin(), per_layer.end(), 0);
    std::fill(work.begin(), work.end(), 0.0);
    // Every rank adds the parts in rank order: the same cuts everywhere.
    std::vector<double> seconds;
    for (const std::string& part : d.comm.AllGather(out.bytes())) {
      ByteReader in(part);
      const std::vector<std::int64_t> counts = in.GetVector<std::int64_t>();
      const std::vector<double> theirs = in.GetVector<double>();
      for (std::size_t l = 0; l < per_layer.size(); ++l) {
        per_layer[l] += counts[l];
        work[l] += theirs[l];
      }
      seconds.push_back(in.Get<double>());
    }
    // A rank that took longer for its share gets less of it (by at most a
    // fifth at a time, so that one noisy interval cannot swing the cut).
    if (std::all_of(seconds.begin(), seconds.end(), [](double t) { return t > 0.0; })) {
      double mean = 0.0;
      for (const double t : seconds) mean += t / static_cast<double>(seconds.size());
      double sum = 0.0;
      for (std::size_t r = 0; r < seconds.size(); ++r) {
        d.shares[r] *= std::clamp(mean / seconds[r], 0.8, 1.25);
        sum += d.shares[r];
      }
      for (double& share : d.shares) share /= sum;
    }
  }
  d.cut = CutLayers(work, d.shares);
  d.force_seconds_at_cut = d.force_seconds;
  d.layer_start.assign(per_layer.size() + 1, 0);
  for (std::size_t l = 0; l < per_layer.size(); ++l) {
    d.layer_start[l + 1] = d.layer_start[l] + per_layer[l];
  }

  // Each own particle to its layer's owner, and as a ghost to the owners
  // of the layers beside it.
  const std::size_t wall_channels = walls_.size() * walls_.history_channels();
  std::vector<Outbox> boxes(static_cast<std::size_t>(d.ranks));
  for (std::size_t i = b; i < e; ++i) {
    const long l = layer[i];
    const int owner = d.OwnerOf(l);
    const int beside[2] = {l > 0 ? d.OwnerOf(l - 1) : -1, l + 1 < layers ? d.OwnerOf(l + 1) : -1};
    Moving m;
    m.id = p.id[i];
    m.place = d.whole_index[i];
    m.material = p.material[i];
    m.radius = p.radius[i];
    m.inv_mass = p.inv_mass[i];
    m.inv_inertia = p.inv_inertia[i];
    m.position = p.position[i];
    m.velocity = p.velocity[i];
    m.angular_velocity = p.angular_velocity[i];
    m.force = p.force[i];
    m.torque = p.torque[i];
    auto send = [&](int to, bool own) {
      Outbox& box_to = boxes[static_cast<std::size_t>(to)];
      m.own = own ? 1 : 0;
      box_to.particles.push_back(m);
      for (std::size_t w = 0; w < walls_.size(); ++w) {
        for (std::size_t c = 0; c < walls_.history_channels(); ++c) {
          box_to.wall_histories.push_back(own ? walls_.channel(w, c)[i] : Vec3{});
        }
      }
    };
    send(owner, true);
    if (beside[0] >= 0 && beside[0] != owner) send(beside[0], false);
    if (beside[1] >= 0 && beside[1] != owner && beside[1] != beside[0]) send(beside[1], false);
  }
  // The pairs of an own particle with a history, to the ranks that own
  // either particle next: the rows above this rank's own hold only ghosts.
  const NeighborList& list = neighbors_;
  const ContactHistories& histories = list.histories();
  const std::size_t channels = histories.channels();
  auto own = [&](std::size_t i) { return i >= b && i < e; };
  for (std::size_t i = 0; i < e; ++i) {
    for (std::uint32_t k = list.offsets()[i]; k < list.offsets()[i + 1]; ++k) {
      const std::size_t j = list.partners()[k];
      if (!own(i) && !own(j)) continue;
      // A history of +0 is what the new list starts with (a -0 is sent: one
      // rank's list carries it).
      bool any = false;
      for (std::size_t c = 0; c < channels && !any; ++c) {
        any = std::memcmp(&histories.channel(c)[k], &kZero, sizeof(Vec3)) != 0;
      }
      if (!any) continue;
      const int to[2] = {d.OwnerOf(layer[i]), d.OwnerOf(layer[j])};
      for (int t = 0; t < 2; ++t) {
        if (t == 1 && to[1] == to[0]) break;
        Outbox& box_to = boxes[static_cast<std::size_t>(to[t])];
        box_to.pairs.push_back({p.id[i], p.id[j]});
        for (std::size_t c = 0; c < channels; ++c) {
          box_to.pair_histories.push_back(histories.channel(c)[k]);
        }
      }
    }
  }
  // What stays on this rank is not sent (most of it).
  std::vector<std::string> out(boxes.size());
  for (std::size_t r = 0; r < boxes.size(); ++r) {
    if (static_cast<int>(r) != d.rank) out[r] = Encode(boxes[r]);
  }
  const std::vector<std::string> in = d.comm.AllToAll(out);
  out.clear();

  // This rank's particles in their last whole order, and the histories.
  std::vector<Moving> arrived;
  std::vector<Vec3> arrived_walls;
  std::unordered_map<PairKey, std::size_t, PairKeyHash> pair_at;
  std::vector<Vec3> pair_histories;
  std::unordered_set<std::int64_t> came_over;  // own now, another rank's before
  for (std::size_t from = 0; from < in.size(); ++from) {
    Outbox part;
    if (static_cast<int>(from) == d.rank) {
      part = std::move(boxes[from]);
    } else {
      part = Decode(in[from]);
    }
    const std::vector<Moving>& moving = part.particles;
    for (const Moving& mv : moving) {
      if (mv.own != 0 && static_cast<int>(from) != d.rank) came_over.insert(mv.id);
    }
    const std::vector<Vec3>& walls = part.wall_histories;
    const std::vector<PairKey>& pairs = part.pairs;
    const std::vector<Vec3>& values = part.pair_histories;
    arrived.insert(arrived.end(), moving.begin(), moving.end());
    arrived_walls.insert(arrived_walls.end(), walls.begin(), walls.end());
    for (std::size_t q = 0; q < pairs.size(); ++q) {
      if (pair_at.emplace(pairs[q], pair_histories.size() / channels).second) {
        pair_histories.insert(pair_histories.end(), values.begin() + q * channels,
                              values.begin() + (q + 1) * channels);
      }
    }
  }
  std::vector<std::size_t> by_place(arrived.size());
  for (std::size_t k = 0; k < by_place.size(); ++k) by_place[k] = k;
  std::sort(by_place.begin(), by_place.end(),
            [&](std::size_t x, std::size_t y) { return arrived[x].place < arrived[y].place; });
  const std::size_t m = arrived.size();
  p.Resize(m);
  for (std::size_t w = 0; w < walls_.size(); ++w) {
    for (std::size_t c = 0; c < walls_.history_channels(); ++c) {
      walls_.channel(w, c).assign(m, Vec3{});
    }
  }
  for (std::size_t i = 0; i < m; ++i) {
    const std::size_t k = by_place[i];
    const Moving& a = arrived[k];
    p.id[i] = a.id;
    p.material[i] = static_cast<int>(a.material);
    p.radius[i] = a.radius;
    p.inv_mass[i] = a.inv_mass;
    p.inv_inertia[i] = a.inv_inertia;
    p.position[i] = a.position;
    p.velocity[i] = a.velocity;
    p.angular_velocity[i] = a.angular_velocity;
    p.force[i] = a.force;
    p.torque[i] = a.torque;
    if (a.own == 0) continue;
    std::size_t at = k * wall_channels;
    for (std::size_t w = 0; w < walls_.size(); ++w) {
      for (std::size_t c = 0; c < walls_.history_channels(); ++c) {
        walls_.channel(w, c)[i] = arrived_walls[at++];
      }
    }
  }

  // The list on the common grid, its histories found by the pairs' ids
  // (negated where the pair is now seen from its other particle).
  if (fresh) neighbors_ = std::move(*fresh);
  const std::vector<std::size_t> order = neighbors_.Build(p, d.grid, /*carry=*/false);
  walls_.ApplyOrder(order);
  // Each history to its entry: the pair's particles by id, then the pair in
  // the row of the one that comes first.
  const auto& offsets = neighbors_.offsets();
  const auto& partners = neighbors_.partners();
  std::unordered_map<std::int64_t, std::uint32_t> index_of;
  index_of.reserve(pair_at.empty() ? 0 : m);
  for (std::size_t i = 0; i < m && !pair_at.empty(); ++i) {
    index_of.emplace(p.id[i], static_cast<std::uint32_t>(i));
  }
  auto entry = [&](std::size_t i, std::size_t j) {
    for (std::uint32_t k = offsets[i]; k < offsets[i + 1]; ++k) {
      if (partners[k] == j) return k;
    }
    return ~std::uint32_t{0};
  };
  for (const auto& [key, at] : pair_at) {
    const auto a = index_of.find(key.first), c = index_of.find(key.second);
    if (a == index_of.end() || c == index_of.end()) continue;
    const std::size_t i = std::min(a->second, c->second), j = std::max(a->second, c->second);
    const std::uint32_t k = entry(i, j);
    if (k == ~std::uint32_t{0}) continue;  // not listed now (a pair among ghosts)
    const bool flipped = p.id[i] != key.first;
    for (std::size_t ch = 0; ch < channels; ++ch) {
      const Vec3& h = pair_histories[at * channels + ch];
      std::vector<Vec3>& to = ch == 0 ? neighbors_.history() : neighbors_.extra_history(ch - 1);
      to[k] = flipped ? Flipped(h) : h;
    }
    for (const std::int64_t id : {key.first, key.second}) {
      if (came_over.erase(id) > 0) ++d.crossed_in_contact;
    }
  }
  std::vector<long> sorted_layer(m);
  for (std::size_t i = 0; i < m; ++i) sorted_layer[i] = d.grid.LayerOf(p.position[i]);
  LayOutRank(sorted_layer);
  neighbors_.KeepPairsReaching(d.owned_begin, d.owned_end);
  ++list_epoch_;
  SplitRows();
  RebuildWallCandidates();
  ++d.version;
}

}  // namespace gyrocomp::core
