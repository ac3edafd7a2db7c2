// Threads within the ranks of a split scene (docs/parallel.md): each rank's
// threaded pass computes its pieces of one rank's blocks, so that R ranks
// with T threads give the bits of one rank with T threads.
//
// One rank's threaded pass sums particle j's force as: the pairs of the rows
// of j's block before j, in row order, then j's own row, then the buffers of
// the earlier blocks, in block order (simulation.cc, FinishBlock). On a
// split rank the rows that reach an own particle are its own rows or the
// ghost rows below, which it computes: so if its blocks are the whole
// scene's blocks cut where its rows start and end, each own particle gets
// the same terms in the same order. A block's buffer holds the same terms
// as one rank's for every own particle; where one rank adds the buffer of a
// block whose rows do not reach j it adds +0, which changes no force that
// started from +0 (each component starts from gravity's, +0 where it has
// none, and a sum from +0 never comes to -0).
#include <algorithm>
#include <cstdint>
#include <limits>
#include <optional>

#include "engine/domain.h"
#include "engine/force_pass.h"
#include "gyrocomp/core/simulation.h"

namespace gyrocomp::core {
namespace {

// The sums of a threaded pass passed from rank to rank, per block of the
// whole scene: its pairs' largest overlap and each wall's sums.
struct PairMaximum {
  double ratio = 0.0;
  std::int64_t particle = -1;
};
struct ThreadedPartial {
  std::int64_t sliding = 0;
  std::vector<PairMaximum> pairs;  // per block
  std::vector<WallPartial> walls;  // per block, per wall
};

std::string Encode(const ThreadedPartial& s) {
  ByteWriter out;
  out.Put(s.sliding);
  out.PutVector(s.pairs);
  out.PutVector(s.walls);
  return out.Take();
}

ThreadedPartial Decode(const std::string& bytes) {
  ByteReader in(bytes);
  ThreadedPartial s;
  s.sliding = in.Get<std::int64_t>();
  s.pairs = in.GetVector<PairMaximum>();
  s.walls = in.GetVector<WallPartial>();
  return s;
}

}  // namespace

void Simulation::SplitRowsAcrossRanks() {
  DomainState& d = *domain_;
  pass_->blocks.clear();
  d.piece_of.clear();
  d.whole_blocks = 0;
  team_active_ = false;
  // Every rank runs the same spec, so all or none of them stop here.
  if (!pass_->team || pass_->team->size() < 2) return;
  const std::size_t n = particles_.size();
  std::vector<double> cost;
  std::vector<std::size_t> touched;
  RowCosts(cost, touched);
  // The own rows are whole rows of the whole list (the ghost rows below are
  // not: their pairs among ghosts are dropped), and each row is own on one
  // rank: their sums give the whole list's count and work. Whole numbers:
  // exact in any order.
  const std::size_t b = d.owned_begin, e = d.owned_end;
  const auto& offsets = neighbors_.offsets();
  ByteWriter out;
  out.Put(cost[e] - cost[b]);
  out.Put(static_cast<std::uint64_t>(offsets[e] - offsets[b]));
  double before = 0.0, total = 0.0;
  std::uint64_t pairs = 0;
  int r = 0;
  for (const std::string& part : d.comm.AllGather(out.bytes())) {
    ByteReader in(part);
    const double work = in.Get<double>();
    if (r++ < d.rank) before += work;
    total += work;
    pairs += in.Get<std::uint64_t>();
  }
  team_active_ =
      pairs >= config_.min_pairs_per_thread * static_cast<std::uint64_t>(pass_->team->size());
  if (!team_active_) return;
  // Each cut is the first row of the whole list whose work before it
  // reaches its target (SplitRows): each rank looks among its own rows
  // (their whole indices [first, first + e - b], the work before the row
  // `before` + its own rows' before it), and the first rank that finds it
  // has it.
  const std::vector<double> targets = RowBlockTargets(total, d.global_count);
  const std::int64_t first = d.layer_start[static_cast<std::size_t>(d.cut[d.rank])];
  constexpr std::int64_t kNone = std::numeric_limits<std::int64_t>::max();
  std::vector<std::int64_t> found(targets.size(), kNone);
  std::size_t i = b;
  for (std::size_t t = 0; t < targets.size(); ++t) {
    while (i < e && before + (cost[i] - cost[b]) < targets[t]) ++i;
    if (before + (cost[i] - cost[b]) >= targets[t]) {
      found[t] = first + static_cast<std::int64_t>(i - b);
    }
  }
  ByteWriter cuts_out;
  cuts_out.PutVector(found);
  const auto whole_n = static_cast<std::int64_t>(d.global_count);
  std::vector<std::int64_t> cuts(targets.size() + 2, whole_n);
  cuts[0] = 0;
  for (const std::string& part : d.comm.AllGather(cuts_out.bytes())) {
    ByteReader in(part);
    const std::vector<std::int64_t> theirs = in.GetVector<std::int64_t>();
    for (std::size_t t = 0; t < theirs.size(); ++t) cuts[t + 1] = std::min(cuts[t + 1], theirs[t]);
  }
  // This rank's pieces of the blocks: its rows are the whole list's
  // [lo, lo + n), the ghosts below, its own and the ghosts above (whose
  // rows are empty: they are taken in so that their buffers are cleared).
  const std::int64_t lo = first - static_cast<std::int64_t>(b);
  d.whole_blocks = targets.size() + 1;
  for (std::size_t k = 0; k < d.whole_blocks; ++k) {
    const std::int64_t from = std::max(cuts[k], lo);
    const std::int64_t to = std::min(cuts[k + 1], lo + static_cast<std::int64_t>(n));
    if (from >= to) continue;
    RowBlock piece;
    piece.begin = static_cast<std::size_t>(from - lo);
    piece.end = static_cast<std::size_t>(to - lo);
    piece.reach = std::max(piece.end, touched[piece.end]);
    const std::size_t own_begin = std::clamp(b, piece.begin, piece.end);
    const std::size_t own_end = std::clamp(e, piece.begin, piece.end);
    piece.work = total > 0.0 ? (cost[own_end] - cost[own_begin]) / total : 0.0;
    pass_->blocks.push_back(piece);
    d.piece_of.push_back(k);
  }
}

bool Simulation::KickAndDriftOnTeam(std::size_t begin, std::size_t end) {
  if (!team_active_ || end <= begin) return KickAndDrift(begin, end);
  const auto members = static_cast<std::size_t>(pass_->team->size());
  pass_->moved.assign(members, 0);
  pass_->team->Run([&](int m) {
    const auto k = static_cast<std::size_t>(m);
    const std::size_t count = end - begin;
    if (KickAndDrift(begin + count * k / members, begin + count * (k + 1) / members)) {
      pass_->moved[k] = 1;
    }
  });
  return std::find(pass_->moved.begin(), pass_->moved.end(), 1) != pass_->moved.end();
}

void Simulation::ComputeForcesSplitThreaded(bool then_kick) {
  DomainState& d = *domain_;
  auto force_watch = std::make_optional<Stopwatch>(d.force_seconds);
  PreparePass();
  const std::size_t blocks = pass_->blocks.size();
  // The ghost rows' sinks (below) keep open histories of their own.
  StartThreadedPass(2 * blocks);
  // A piece's ghost rows write where its own rows do (their pairs reach own
  // particles), but their maxima and counts are the rank below's: a sink
  // of their own.
  std::vector<ForceSink> ghost_rows = pass_->sinks;
  for (std::size_t b = 0; b < blocks; ++b) ghost_rows[b].block = static_cast<int>(blocks + b);
  d.wall_terms.resize(blocks);
  for (auto& piece : d.wall_terms) {
    piece.resize(walls_.size());
    for (auto& terms : piece) terms.clear();
  }
  pass_->team->Run([&](int m) {
    // The pieces cover the ghosts too: their dampers' predicted velocities.
    pass_->start_claims.ForEach(
        m, [&](std::size_t b) { StartForcePass(pass_->blocks[b].begin, pass_->blocks[b].end); });
    pass_->team->Sync(m);
    double work = 0.0;
    pass_->pair_claims.ForEach(m, [&](std::size_t b) {
      const RowBlock& piece = pass_->blocks[b];
      const std::size_t own = std::clamp(d.owned_begin, piece.begin, piece.end);
      if (piece.begin < own) ComputePairForces(piece.begin, own, ghost_rows[b]);
      if (own < piece.end) ComputePairForces(own, piece.end, pass_->sinks[b]);
      work += piece.work;
    });
    pass_->member_work[static_cast<std::size_t>(m)] += work;
    pass_->team->Sync(m);
    pass_->finish_claims.ForEach(m, [&](std::size_t b) { FinishBlock(b, then_kick); });
  });
  force_watch.reset();
  FinishSplitThreadedPass(pass_->sinks);
}

void Simulation::FinishSplitThreadedPass(const std::vector<ForceSink>& owned_pairs) {
  DomainState& d = *domain_;
  const Stopwatch watch(d.sums_seconds);
  const std::size_t walls = walls_.size();
  ThreadedPartial start;
  start.pairs.resize(d.whole_blocks);
  start.walls.resize(d.whole_blocks * walls);
  // A block on two ranks: the lower rank's piece comes first in its rows.
  const ThreadedPartial s = Decode(d.PassAlong(Encode(start), [&](const std::string& bytes) {
    ThreadedPartial sum = Decode(bytes);
    for (std::size_t b = 0; b < owned_pairs.size(); ++b) {
      const std::size_t k = d.piece_of[b];
      PairMaximum& pair = sum.pairs[k];
      // Strictly larger, as a block's running maximum: the first in the order wins.
      if (owned_pairs[b].max_overlap_ratio > pair.ratio) {
        pair.ratio = owned_pairs[b].max_overlap_ratio;
        pair.particle = owned_pairs[b].max_overlap_particle;
      }
      sum.sliding += owned_pairs[b].sliding + pass_->wall_sinks[b].sliding;
      for (std::size_t w = 0; w < walls; ++w) {
        FoldWallTerms(d.wall_terms[b][w], sum.walls[k * walls + w]);
      }
    }
    return Encode(sum);
  }));
  // One rank's threaded pass: the blocks' pair sinks in order, then their
  // wall sinks (each one's walls in order), then the loads block by block.
  max_overlap_ratio_ = 0.0;
  max_overlap_particle_ = -1;
  for (const PairMaximum& pair : s.pairs) {
    if (pair.ratio > max_overlap_ratio_) {
      max_overlap_ratio_ = pair.ratio;
      max_overlap_particle_ = pair.particle;
    }
  }
  std::vector<std::vector<WallLoad>> parts(d.whole_blocks);
  for (std::size_t k = 0; k < d.whole_blocks; ++k) {
    PairMaximum block_walls;
    for (std::size_t w = 0; w < walls; ++w) {
      const WallPartial& part = s.walls[k * walls + w];
      if (part.max_overlap_ratio > block_walls.ratio) {
        block_walls.ratio = part.max_overlap_ratio;
        block_walls.particle = part.max_overlap_particle;
      }
      parts[k].push_back(part.load);
    }
    if (block_walls.ratio > max_overlap_ratio_) {
      max_overlap_ratio_ = block_walls.ratio;
      max_overlap_particle_ = block_walls.particle;
    }
  }
  sliding_contacts_ = s.sliding;
  walls_.SumLoads(parts);
}

}  // namespace gyrocomp::core
