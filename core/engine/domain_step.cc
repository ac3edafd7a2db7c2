// A split scene's step (domain.h): each rank kicks and drifts its own
// particles, its ghosts take their owners' new state, the ranks rebuild
// together when one of them must, and the force pass's sums over the whole
// scene (the walls' loads, the largest overlap, the sliding contacts) are
// added rank after rank, in one rank's order.
#include <algorithm>
#include <cstring>
#include <optional>

#include "engine/domain.h"
#include "engine/force_pass.h"
#include "integrate/integrator.h"
#include "gyrocomp/core/simulation.h"

namespace gyrocomp::core {
namespace {

// A ghost's state as its owner sends it each step: where it is, how it
// moves, and the forces of the last pass (its dampers' predicted
// velocities need them).
constexpr std::size_t kGhostDoubles = 15;

void PackGhosts(const Particles& p, std::size_t begin, std::size_t end, std::string& out) {
  out.resize((end - begin) * kGhostDoubles * sizeof(double));
  char* at = out.data();
  for (std::size_t i = begin; i < end; ++i) {
    for (const Vec3* v : {&p.position[i], &p.velocity[i], &p.angular_velocity[i], &p.force[i],
                          &p.torque[i]}) {
      std::memcpy(at, v, sizeof(Vec3));
      at += sizeof(Vec3);
    }
  }
}

void UnpackGhosts(const std::string& in, Particles& p, std::size_t begin, std::size_t end) {
  if (in.size() != (end - begin) * kGhostDoubles * sizeof(double)) {
    throw std::logic_error("a ghost layer came with another particle count");
  }
  const char* at = in.data();
  for (std::size_t i = begin; i < end; ++i) {
    for (Vec3* v : {&p.position[i], &p.velocity[i], &p.angular_velocity[i], &p.force[i],
                    &p.torque[i]}) {
      std::memcpy(v, at, sizeof(Vec3));
      at += sizeof(Vec3);
    }
  }
}

// The sums a force pass passes from rank to rank: the pairs' largest
// overlap (first in the order), the sliding contacts, and per wall its
// load and its contacts' largest overlap.
struct PassPartial {
  double max_overlap_ratio = 0.0;
  std::int64_t max_overlap_particle = -1;
  std::int64_t sliding = 0;
  std::vector<WallPartial> walls;
};

std::string Encode(const PassPartial& s) {
  ByteWriter out;
  out.Put(s.max_overlap_ratio);
  out.Put(s.max_overlap_particle);
  out.Put(s.sliding);
  out.PutVector(s.walls);
  return out.Take();
}

PassPartial Decode(const std::string& bytes) {
  ByteReader in(bytes);
  PassPartial s;
  s.max_overlap_ratio = in.Get<double>();
  s.max_overlap_particle = in.Get<std::int64_t>();
  s.sliding = in.Get<std::int64_t>();
  s.walls = in.GetVector<WallPartial>();
  return s;
}

}  // namespace

SplitStatistics Simulation::split_statistics() const {
  SplitStatistics s;
  s.own = owned_end() - owned_begin();
  s.ghosts = particles_.size() - s.own;
  if (!domain_) return s;
  const DomainState& d = *domain_;
  s.ranks = d.ranks;
  s.ghost_seconds = d.ghost_seconds;
  s.agree_seconds = d.agree_seconds;
  s.sums_seconds = d.sums_seconds;
  s.rebuild_seconds = d.rebuild_seconds;
  s.force_seconds = d.force_seconds;
  s.steps = d.steps;
  s.crossed_in_contact = d.crossed_in_contact;
  return s;
}

bool Simulation::AnyRank(bool mine) const {
  const Stopwatch watch(domain_->agree_seconds);
  const std::string flag(1, mine ? '1' : '0');
  for (const std::string& f : domain_->comm.AllGather(flag)) {
    if (f == "1") return true;
  }
  return false;
}

void Simulation::SendGhosts() {
  DomainState& d = *domain_;
  const Stopwatch watch(d.ghost_seconds);
  std::vector<std::pair<int, std::string>> to;
  if (d.below >= 0) {
    to.emplace_back(d.below, std::string());
    PackGhosts(particles_, d.owned_begin, d.first_layer_end, to.back().second);
  }
  if (d.above >= 0) {
    to.emplace_back(d.above, std::string());
    PackGhosts(particles_, d.last_layer_begin, d.owned_end, to.back().second);
  }
  d.comm.Exchange(to, {});
}

void Simulation::ReceiveGhosts() {
  DomainState& d = *domain_;
  const Stopwatch watch(d.ghost_seconds);
  std::vector<int> from;
  if (d.below >= 0) from.push_back(d.below);
  if (d.above >= 0) from.push_back(d.above);
  const std::vector<std::string> got = d.comm.Exchange({}, from);
  std::size_t k = 0;
  if (d.below >= 0) UnpackGhosts(got[k++], particles_, 0, d.owned_begin);
  if (d.above >= 0) UnpackGhosts(got[k++], particles_, d.owned_end, particles_.size());
}

void Simulation::StepSplit() {
  DomainState& d = *domain_;
  const double dt = config_.time_step;
  // The border layers first, sent while the inner ones move: the
  // neighbours wait only for the borders (each particle moves alone, so
  // the order changes no bits).
  const std::size_t inner_begin = std::min(d.first_layer_end, d.last_layer_begin);
  const std::size_t inner_end = std::max(inner_begin, d.last_layer_begin);
  bool moved = KickAndDrift(d.owned_begin, inner_begin);
  moved = KickAndDrift(inner_end, d.owned_end) || moved;
  SendGhosts();
  moved = KickAndDriftOnTeam(inner_begin, inner_end) || moved;
  ReceiveGhosts();
  const bool rebuild = AnyRank(moved);
  ServoHalfKick();
  time_ += dt;
  MoveWalls();
  if (rebuild) {
    const Stopwatch watch(d.rebuild_seconds);
    RebuildSplit();
  }
  ComputeForces(/*then_kick=*/true);
  ServoHalfKick();
  ++steps_;
  ++d.steps;
  ++d.version;
}

void Simulation::ComputeForcesSplit(bool then_kick) {
  if (team_active_) {
    ComputeForcesSplitThreaded(then_kick);
    return;
  }
  DomainState& d = *domain_;
  auto force_watch = std::make_optional<Stopwatch>(d.force_seconds);
  const std::size_t n = particles_.size();
  PreparePass();
  // The ghosts carry their owners' forces of the last pass: their predicted
  // velocities are their owners'.
  StartForcePass(0, n);
  // The rows below first (their pairs reach the own particles), then the
  // own rows; the rows above reach only ghosts above. Two sinks, so that
  // the own rows' maxima and counts are this rank's share alone.
  pass_->open_histories.resize(2);
  pass_->sinks.assign(2, ForceSink{});
  pass_->wall_sinks.clear();
  pass_->loads.resize(1);
  PrepareBuffers(/*threaded=*/false);
  ComputePairForces(0, d.owned_begin, pass_->sinks[0]);
  ComputePairForces(d.owned_begin, d.owned_end, pass_->sinks[1]);
  if (config_.lubrication.enabled()) AddAndClear(pass_->fluid.data(), 0, n);
  ForceSink walls;
  walls.force = particles_.force.data();
  walls.torque = particles_.torque.data();
  d.wall_terms.resize(1);
  d.wall_terms[0].resize(walls_.size());
  for (auto& terms : d.wall_terms[0]) terms.clear();
  ComputeWallForces(0, n, walls, pass_->loads[0]);
  force_watch.reset();
  FinishSplitPass(pass_->sinks[1], walls);
  if (then_kick) HalfKick(particles_, config_.time_step, rotation_, d.owned_begin, d.owned_end);
}

void Simulation::FinishSplitPass(const ForceSink& owned_pairs, const ForceSink& walls) {
  DomainState& d = *domain_;
  const Stopwatch watch(d.sums_seconds);
  PassPartial start;
  start.walls.resize(walls_.size());
  const PassPartial s = Decode(d.PassAlong(Encode(start), [&](const std::string& bytes) {
    PassPartial sum = Decode(bytes);
    // Strictly larger, as one rank's running maximum: the first in the order wins.
    if (owned_pairs.max_overlap_ratio > sum.max_overlap_ratio) {
      sum.max_overlap_ratio = owned_pairs.max_overlap_ratio;
      sum.max_overlap_particle = owned_pairs.max_overlap_particle;
    }
    sum.sliding += owned_pairs.sliding + walls.sliding;
    for (std::size_t w = 0; w < walls_.size(); ++w) FoldWallTerms(d.wall_terms[0][w], sum.walls[w]);
    return Encode(sum);
  }));
  // One rank's pass has one sink: the pairs, then each wall's contacts.
  max_overlap_ratio_ = s.max_overlap_ratio;
  max_overlap_particle_ = s.max_overlap_particle;
  for (const WallPartial& part : s.walls) {
    if (part.max_overlap_ratio > max_overlap_ratio_) {
      max_overlap_ratio_ = part.max_overlap_ratio;
      max_overlap_particle_ = part.max_overlap_particle;
    }
  }
  sliding_contacts_ = s.sliding;
  std::vector<std::vector<WallLoad>> parts(1);
  for (const WallPartial& part : s.walls) parts[0].push_back(part.load);
  walls_.SumLoads(parts);
}

}  // namespace gyrocomp::core
