#include "gyrocomp/core/simulation.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <stdexcept>
#include <string>

#include "contact/contact_model.h"
#include "engine/domain.h"
#include "engine/force_pass.h"
#include "integrate/integrator.h"
#include "gyrocomp/core/communicator.h"
#include "gyrocomp/core/observables.h"
#include "gyrocomp/core/restitution.h"

namespace gyrocomp::core {

Simulation::Simulation(std::vector<Material> materials, EngineConfig config)
    : materials_(std::move(materials)),
      config_(config),
      neighbors_(0.0, 0.0),
      pass_(std::make_unique<ForcePass>()) {
  if (materials_.empty()) throw std::invalid_argument("Simulation needs at least one material");
  if (config_.vector_lanes != 0 && config_.vector_lanes != 4 && config_.vector_lanes != 8) {
    throw std::invalid_argument("vector_lanes must be 0 (widest), 4 or 8, got " +
                                std::to_string(config_.vector_lanes));
  }
}

Simulation::~Simulation() = default;
Simulation::Simulation(Simulation&&) noexcept = default;
Simulation& Simulation::operator=(Simulation&&) noexcept = default;

const std::vector<double>& Simulation::pair_work_by_member() const { return pass_->member_work; }

std::vector<TeamWaits> Simulation::team_waits() const {
  return pass_->team ? pass_->team->waits() : std::vector<TeamWaits>{};
}

std::size_t Simulation::AddParticle(std::int64_t id, double radius, int material,
                                    const Vec3& position, const Vec3& velocity,
                                    const Vec3& angular_velocity) {
  const double density = materials_.at(static_cast<std::size_t>(material)).density;
  return particles_.Add(id, radius, density, material, position, velocity, angular_velocity);
}

std::size_t Simulation::AddWall(const Wall& wall) {
  return walls_.Add(wall);
}

bool Simulation::driven() const { return walls_.driven(); }

void Simulation::Initialize() {
  if (config_.communicator && config_.communicator->size() > 1) {
    InitializeSplit();
    return;
  }
  // Contact constants, with one damping calibration per distinct restitution.
  std::map<double, double> damping_for;
  auto damping = [&](double e) {
    auto it = damping_for.find(e);
    if (it == damping_for.end()) it = damping_for.emplace(e, DampingFactorForRestitution(e)).first;
    return it->second;
  };
  const std::size_t nm = materials_.size();
  pair_params_.assign(nm * nm, {});
  bool any_friction = false;
  for (std::size_t a = 0; a < nm; ++a) {
    for (std::size_t b = 0; b < nm; ++b) {
      const Material& ma = materials_[a];
      const Material& mb = materials_[b];
      pair_params_[a * nm + b] = {EffectiveYoungsModulus(ma, mb), EffectiveShearModulus(ma, mb),
                                  damping(PairRestitution(ma, mb)), PairFriction(ma, mb)};
      any_friction |= pair_params_[a * nm + b].friction > 0.0;
    }
  }
  contact_models_ = MakeContactModels(materials_, walls_.walls());
  model_history_size_ = 0;
  for (const auto& model : contact_models_) model_history_size_ += model->history_size();
  walls_.Initialize(materials_, particles_.size(), model_history_size_, damping);
  any_friction |= walls_.any_friction();
  // Without friction, fluid or a contact model nothing produces a torque: skip rotation.
  rotation_ = any_friction || config_.lubrication.enabled() || !contact_models_.empty();
  bool any_damping = config_.lubrication.enabled() || walls_.any_damping();
  for (const auto& q : pair_params_) any_damping |= q.damping_factor > 0.0;
  predict_velocities_ = any_damping;
  vector_kernel_ = config_.vector_kernel && VectorKernelAvailable();
  const int widest = WidestVectorLanes();
  vector_lanes_ = config_.vector_lanes == 0 ? widest : std::min(config_.vector_lanes, widest);

  double max_radius = 0.0;
  for (double r : particles_.radius) max_radius = std::max(max_radius, r);
  if (config_.skin <= 0.0) config_.skin = 0.2 * max_radius;
  const double extra = config_.lubrication.enabled() ? config_.lubrication.cutoff_max : 0.0;
  neighbors_ = NeighborList(config_.skin, extra);
  neighbors_.set_extra_history(model_history_size_);
  if (config_.threads > 1) pass_->team = std::make_unique<ThreadTeam>(config_.threads);
  walls_.UpdateMotion(time_);
  initialized_ = true;
  RebuildNeighbors();
  ComputeForces();

  const Energies e = MeasureEnergies(*this);
  energy_reference_ = e.total();
  double potential_range = 0.0;
  const double g = Norm(config_.gravity);
  if (g > 0.0 && particles_.size() > 0) {
    const Vec3 down = config_.gravity / g;
    double lo = Dot(particles_.position[0], down), hi = lo, mass = 0.0;
    for (std::size_t i = 0; i < particles_.size(); ++i) {
      const double h = Dot(particles_.position[i], down);
      lo = std::min(lo, h);
      hi = std::max(hi, h);
      mass += particles_.Mass(i);
    }
    potential_range = mass * g * (hi - lo + 2.0 * max_radius);
  }
  energy_scale_ = e.kinetic() + e.elastic + potential_range;
}

void Simulation::SetLubrication(const LubricationParams& lubrication) {
  config_.lubrication = lubrication;
  rotation_ = rotation_ || lubrication.enabled();
  predict_velocities_ = predict_velocities_ || lubrication.enabled();
  if (!initialized_) return;
  const double extra = lubrication.enabled() ? lubrication.cutoff_max : 0.0;
  NeighborList rebuilt(neighbors_.skin(), extra);
  if (domain_) {
    // The histories go by the pairs' ids, as at every split rebuild.
    RebuildSplit(&rebuilt);
    ComputeForces();
    ++domain_->version;
    return;
  }
  rebuilt.AdoptHistory(neighbors_);
  neighbors_ = std::move(rebuilt);
  RebuildNeighbors();
  ComputeForces();
}

template <class Rows>
void Simulation::ForMemberRows(BlockClaims& claims, int member, Rows&& rows) {
  const std::size_t n = particles_.size();
  if (!pass_->blocks.empty() && pass_->blocks.back().end == n) {
    claims.ForEach(member, [&](std::size_t b) { rows(pass_->blocks[b].begin, pass_->blocks[b].end); });
    return;
  }
  const auto members = static_cast<std::size_t>(pass_->team->size());
  const auto m = static_cast<std::size_t>(member);
  rows(n * m / members, n * (m + 1) / members);
}

void Simulation::Step() {
  if (!initialized_) throw std::logic_error("Simulation::Step before Initialize");
  if (domain_) {
    StepSplit();
    return;
  }
  const double dt = config_.time_step;
  bool rebuild = false;
  if (team_active_) {
    // The members kick, drift and check the particles block by block.
    pass_->moved.assign(static_cast<std::size_t>(pass_->team->size()), 0);
    pass_->drift_claims.Reset(pass_->blocks.size(), pass_->team->size());
    pass_->team->Run([&](int m) {
      ForMemberRows(pass_->drift_claims, m, [&](std::size_t begin, std::size_t end) {
        if (KickAndDrift(begin, end)) pass_->moved[m] = 1;
      });
    });
    rebuild = neighbors_.CountChanged(particles_) ||
              std::find(pass_->moved.begin(), pass_->moved.end(), 1) != pass_->moved.end();
  } else {
    rebuild = KickAndDrift(0, particles_.size()) || neighbors_.CountChanged(particles_);
  }
  ServoHalfKick();
  time_ += dt;
  MoveWalls();
  if (rebuild) RebuildNeighbors();
  ComputeForces(/*then_kick=*/true);
  ServoHalfKick();
  ++steps_;
}

std::optional<GuardTrip> Simulation::RunUntil(double end_time) {
  const int interval = std::max(1, config_.guards.check_interval);
  while (time_ < end_time - 0.5 * config_.time_step) {
    Step();
    // The overlap is measured by every force pass anyway: checking it each
    // step names the first sign of a blow-up, not the NaN it becomes later.
    if (steps_ % interval == 0 || max_overlap_ratio_ > config_.guards.max_overlap_ratio) {
      if (auto trip = CheckGuards()) return trip;
    }
  }
  return CheckGuards();
}

void Simulation::RebuildNeighbors() {
  const std::vector<std::size_t> order = neighbors_.Build(particles_);
  ++list_epoch_;
  walls_.ApplyOrder(order);
  SplitRows();
  RebuildWallCandidates();
}

double Simulation::WallCandidateRange() const {
  const LubricationParams& lub = config_.lubrication;
  return 2.0 * neighbors_.skin() + (lub.enabled() && lub.walls ? lub.cutoff_max : 0.0);
}

void Simulation::RebuildWallCandidates() {
  pass_->wall_candidates.clear();
  for (const Wall& wall : walls_.walls()) {
    pass_->wall_candidates.push_back(
        FindWallCandidates(wall, particles_, WallCandidateRange(), owned_begin(), owned_end()));
  }
  pass_->wall_candidates_count = particles_.size();
}

void Simulation::RefreshWallCandidates() {
  if (pass_->wall_candidates.size() != walls_.size() || pass_->wall_candidates_count != particles_.size()) {
    RebuildWallCandidates();
    return;
  }
  const double limit = 0.5 * neighbors_.skin();
  for (std::size_t w = 0; w < walls_.size(); ++w) {
    const WallCandidates& c = pass_->wall_candidates[w];
    const Wall& wall = walls_.walls()[w];
    if (WallDisplacementBound(wall, c.reference, c.extent) > limit) {
      pass_->wall_candidates[w] =
          FindWallCandidates(wall, particles_, WallCandidateRange(), owned_begin(), owned_end());
    }
  }
}

namespace {

// Blocks of rows in a threaded pass: enough that a member slowed down is
// helped in small steps, few enough that merging their buffers (each spans
// about one layer of cells beyond its rows) stays cheap. A function of the
// particle count alone, so every team size cuts the same blocks.
constexpr std::size_t kRowsPerBlock = 500;
constexpr std::size_t kMinBlocks = 4;
constexpr std::size_t kMaxBlocks = 16;

// The integrator's passes go through the particles in pieces that stay in
// the first-level cache from one pass to the next: each pass reads what the
// one before wrote, and a whole range would come from further away each time.
constexpr std::size_t kPassPiece = 256;

}  // namespace

std::vector<double> RowBlockTargets(double total_cost, std::size_t n) {
  // Two members meet in the middle (BlockClaims: one works up the blocks,
  // the other down), so the blocks there are the smallest and whoever is
  // slower waits at most a small block: shares 1, 2, ... from the middle
  // out to each end.
  const std::size_t count = std::clamp(n / kRowsPerBlock, kMinBlocks, kMaxBlocks);
  std::vector<double> share(count);
  double total = 0.0;
  for (std::size_t b = 0; b < count; ++b) {
    share[b] = static_cast<double>((count + 1) / 2 - std::min(b, count - 1 - b));
    total += share[b];
  }
  std::vector<double> targets(count - 1);
  double before = 0.0;
  for (std::size_t b = 0; b + 1 < count; ++b) {
    before += share[b];
    targets[b] = total_cost * before / total;
  }
  return targets;
}

void Simulation::RowCosts(std::vector<double>& cost, std::vector<std::size_t>& touched) const {
  // Work is estimated per row: a listed pair costs a range test, a touching
  // one the contact law (about 13 range tests' time, measured), one within
  // lubrication range that law (about 8). Touching is judged at the build's
  // positions, so the blocks are a function of the list alone and a
  // restored run cuts them the same way. Every cost is a whole number, so
  // their sums are exact in any order.
  constexpr double kContactCost = 13.0;
  constexpr double kFluidCost = 8.0;
  const auto& offsets = neighbors_.offsets();
  const auto& partners = neighbors_.partners();
  const auto& x = neighbors_.reference_positions();
  const auto& radius = particles_.radius;
  const double reach = config_.lubrication.enabled() ? config_.lubrication.cutoff_max : -1.0;
  const std::size_t n = particles_.size();
  cost.assign(n + 1, 0.0);   // cost[i]: rows before i
  touched.assign(n + 1, 0);  // touched[i]: past rows < i's partners
  for (std::size_t i = 0; i < n; ++i) {
    double row = static_cast<double>(offsets[i + 1] - offsets[i]);
    std::size_t last = i + 1;
    for (std::uint32_t k = offsets[i]; k < offsets[i + 1]; ++k) {
      const std::size_t j = partners[k];
      last = std::max(last, j + 1);
      const double d2 = SquaredNorm(x[i] - x[j]);
      const double touch = radius[i] + radius[j];
      if (d2 < touch * touch) row += kContactCost;
      if (reach >= 0.0 && d2 < (touch + reach) * (touch + reach)) row += kFluidCost;
    }
    cost[i + 1] = cost[i] + row;
    touched[i + 1] = std::max(touched[i], last);
  }
}

void Simulation::SplitRows() {
  if (domain_) {
    SplitRowsAcrossRanks();
    return;
  }
  team_active_ = pass_->team && pass_->team->size() > 1 &&
                 neighbors_.pair_count() >=
                     config_.min_pairs_per_thread * static_cast<std::size_t>(pass_->team->size());
  pass_->blocks.clear();
  if (!team_active_) return;
  const std::size_t n = particles_.size();
  std::vector<double> cost;
  std::vector<std::size_t> touched;
  RowCosts(cost, touched);
  const std::vector<double> targets = RowBlockTargets(cost[n], n);
  const std::size_t count = targets.size() + 1;
  pass_->blocks.resize(count);
  std::size_t row = 0;
  for (std::size_t b = 0; b < count; ++b) {
    pass_->blocks[b].begin = row;
    if (b + 1 == count) {
      row = n;
    } else {
      while (row < n && cost[row] < targets[b]) ++row;
    }
    pass_->blocks[b].end = row;
    pass_->blocks[b].reach = std::max(row, touched[row]);
    pass_->blocks[b].work =
        cost[n] > 0.0 ? (cost[row] - cost[pass_->blocks[b].begin]) / cost[n] : 0.0;
  }
}

bool Simulation::KickAndDrift(std::size_t begin, std::size_t end) {
  const double dt = config_.time_step;
  bool moved = false;
  for (std::size_t from = begin; from < end; from += kPassPiece) {
    const std::size_t to = std::min(end, from + kPassPiece);
    HalfKick(particles_, dt, rotation_, from, to);
    Drift(particles_, dt, from, to);
    moved = moved || neighbors_.MovedBeyondHalfSkin(particles_, from, to);
  }
  return moved;
}

void Simulation::StartForcePass(std::size_t begin, std::size_t end) {
  for (std::size_t from = begin; from < end; from += kPassPiece) {
    const std::size_t to = std::min(end, from + kPassPiece);
    if (predict_velocities_) {
      // Still holding the previous step's forces here.
      PredictVelocities(particles_, config_.time_step, rotation_, pass_->predicted_velocity.data(),
                        pass_->predicted_angular_velocity.data(), from, to);
    }
    ResetForces(particles_, config_.gravity, from, to);
    if (pass_->lane_records) FillLaneRecords(from, to);
  }
}

void Simulation::FillLaneRecords(std::size_t begin, std::size_t end) {
  const Vec3* x = particles_.position.data();
  const double* radius = particles_.radius.data();
  const Vec3* v = predict_velocities_ ? pass_->predicted_velocity.data() : particles_.velocity.data();
  const Vec3* w = predict_velocities_ ? pass_->predicted_angular_velocity.data()
                                      : particles_.angular_velocity.data();
  LaneSite* __restrict site = pass_->lane_sites.data();
  LaneDamper* __restrict damper = pass_->lane_dampers.data();
  for (std::size_t i = begin; i < end; ++i) {
    site[i].x = x[i];
    site[i].radius = radius[i];
    damper[i].v = v[i];
    damper[i].w = w[i];
  }
}

void Simulation::ComputeForces(bool then_kick) {
  if (domain_) {
    ComputeForcesSplit(then_kick);
    return;
  }
  const std::size_t n = particles_.size();
  PreparePass();
  // The contact models come after every base force: the team then kicks
  // no particle early.
  const bool models = !contact_models_.empty();
  if (team_active_ && n > 0) {
    ComputeForcesThreaded(then_kick && !models);
    if (models) {
      ApplyContactModels();
      if (then_kick) HalfKick(particles_, config_.time_step, rotation_);
    }
    return;
  }
  StartForcePass(0, n);
  pass_->open_histories.resize(1);
  pass_->sinks.assign(1, ForceSink{});
  pass_->wall_sinks.clear();
  pass_->loads.resize(1);
  PrepareBuffers(/*threaded=*/false);
  ComputePairForces(0, n, pass_->sinks[0]);
  if (config_.lubrication.enabled()) AddAndClear(pass_->fluid.data(), 0, n);
  ComputeWallForces(0, n, pass_->sinks[0], pass_->loads[0]);
  FinishForcePass();
  ApplyContactModels();
  if (then_kick) HalfKick(particles_, config_.time_step, rotation_);
}

void Simulation::PreparePass() {
  const std::size_t n = particles_.size();
  RefreshWallCandidates();
  if (predict_velocities_) {
    pass_->predicted_velocity.resize(n);
    pass_->predicted_angular_velocity.resize(n);
  }
  pass_->lane_records = vector_kernel_ && config_.lubrication.enabled();
  if (pass_->lane_records) {
    pass_->lane_sites.Resize(n);
    pass_->lane_dampers.Resize(n);
  }
}

void Simulation::StartThreadedPass(std::size_t open_history_sets) {
  const int members = pass_->team->size();
  const std::size_t blocks = pass_->blocks.size();
  pass_->sinks.assign(blocks, ForceSink{});
  pass_->wall_sinks.assign(blocks, ForceSink{});
  pass_->loads.resize(blocks);
  pass_->open_histories.resize(open_history_sets);
  PrepareBuffers(/*threaded=*/true);
  pass_->start_claims.Reset(blocks, members);
  pass_->pair_claims.Reset(blocks, members);
  pass_->member_work.resize(static_cast<std::size_t>(members), 0.0);
  pass_->finish_claims.Reset(blocks, members);
}

void Simulation::ComputeForcesThreaded(bool then_kick) {
  StartThreadedPass(pass_->blocks.size());
  pass_->team->Run([&](int m) {
    ForMemberRows(pass_->start_claims, m,
                  [&](std::size_t begin, std::size_t end) { StartForcePass(begin, end); });
    // The blocks write their rows' forces directly, and read the predicted
    // velocities of any member's particles.
    pass_->team->Sync(m);
    double work = 0.0;
    pass_->pair_claims.ForEach(m, [&](std::size_t b) {
      ComputePairForces(pass_->blocks[b].begin, pass_->blocks[b].end, pass_->sinks[b]);
      work += pass_->blocks[b].work;
    });
    pass_->member_work[static_cast<std::size_t>(m)] += work;
    pass_->team->Sync(m);  // every pair force is in its place
    pass_->finish_claims.ForEach(m, [&](std::size_t b) { FinishBlock(b, then_kick); });
  });
  FinishForcePass();
}

void Simulation::FinishBlock(std::size_t b, bool then_kick) {
  const std::size_t begin = pass_->blocks[b].begin, end = pass_->blocks[b].end;
  // The earlier blocks' forces on these particles, in block order (no
  // later block's pair reaches back).
  auto add_earlier = [&](auto add) {
    for (std::size_t c = 0; c < b; ++c) {
      const std::size_t to = std::min(end, pass_->blocks[c].reach);
      if (begin < to) add(c, to);
    }
  };
  add_earlier([&](std::size_t c, std::size_t to) {
    AddAndClear(pass_->block_force[c].data(), pass_->block_torque[c].data(), begin, to);
  });
  if (config_.lubrication.enabled()) {
    AddAndClear(pass_->fluid.data(), begin, end);
    add_earlier(
        [&](std::size_t c, std::size_t to) { AddAndClear(pass_->block_fluid[c].data(), begin, to); });
  }
  ForceSink& direct = pass_->wall_sinks[b];
  direct.force = particles_.force.data();
  direct.torque = particles_.torque.data();
  direct.block = static_cast<int>(b);
  ComputeWallForces(begin, end, direct, pass_->loads[b]);
  // These particles have all their forces: kick them now rather than in
  // another team run (split: the own ones; a ghost's forces are not all here).
  const std::size_t kick_begin = std::max(begin, owned_begin());
  const std::size_t kick_end = std::min(end, owned_end());
  if (then_kick && kick_begin < kick_end) {
    HalfKick(particles_, config_.time_step, rotation_, kick_begin, kick_end);
  }
}

namespace {

// to[k] += from[k] for k < count, then from[k] = 0: as flat doubles and
// distinct arrays, so that the compiler runs it in vectors.
void AddAndZero(double* __restrict to, double* __restrict from, std::size_t count) {
  for (std::size_t k = 0; k < count; ++k) to[k] += from[k];
  std::memset(from, 0, count * sizeof(double));
}

}  // namespace

void Simulation::AddAndClear(Vec3* force, Vec3* torque, std::size_t begin, std::size_t end) {
  if (begin >= end) return;
  static_assert(sizeof(Vec3) == 3 * sizeof(double));
  const std::size_t count = 3 * (end - begin);
  AddAndZero(&particles_.force[begin].x, &force[begin].x, count);
  AddAndZero(&particles_.torque[begin].x, &torque[begin].x, count);
}

void Simulation::AddAndClear(FluidLoad* fluid, std::size_t begin, std::size_t end) {
  if (begin >= end) return;
  Vec3* __restrict force = particles_.force.data();
  Vec3* __restrict torque = particles_.torque.data();
  for (std::size_t i = begin; i < end; ++i) {
    force[i] += fluid[i].force;
    torque[i] += fluid[i].torque;
  }
  std::memset(static_cast<void*>(fluid + begin), 0, (end - begin) * sizeof(FluidLoad));
}

void Simulation::PrepareBuffers(bool threaded) {
  const std::size_t n = particles_.size();
  const bool fluid = config_.lubrication.enabled();
  if (fluid) {
    pass_->fluid.Resize(n);  // zero: the last pass cleared what it wrote
  }
  const std::size_t blocks = threaded ? pass_->sinks.size() : 0;
  pass_->block_force.resize(blocks);
  pass_->block_torque.resize(blocks);
  pass_->block_fluid.resize(fluid ? blocks : 0);
  for (std::size_t s = 0; s < pass_->sinks.size(); ++s) {
    ForceSink& sink = pass_->sinks[s];
    sink.force = particles_.force.data();
    sink.torque = particles_.torque.data();
    sink.block = static_cast<int>(s);
    if (fluid) sink.fluid = pass_->fluid.data();
    if (!threaded) continue;
    sink.spill.from = pass_->blocks[s].end;
    pass_->block_force[s].Resize(n);
    pass_->block_torque[s].Resize(n);
    sink.spill.force = pass_->block_force[s].data();
    sink.spill.torque = pass_->block_torque[s].data();
    if (fluid) {
      pass_->block_fluid[s].Resize(n);
      sink.spill.fluid = pass_->block_fluid[s].data();
    }
  }
}

void Simulation::FinishForcePass() {
  max_overlap_ratio_ = 0.0;
  max_overlap_particle_ = -1;
  sliding_contacts_ = 0;
  for (const auto* list : {&pass_->sinks, &pass_->wall_sinks}) {
    for (const ForceSink& s : *list) {
      if (s.max_overlap_ratio > max_overlap_ratio_) {
        max_overlap_ratio_ = s.max_overlap_ratio;
        max_overlap_particle_ = s.max_overlap_particle;
      }
      sliding_contacts_ += s.sliding;
    }
  }
  walls_.SumLoads(pass_->loads);
}

void Simulation::ServoHalfKick() { walls_.ServoHalfKick(time_, 0.5 * config_.time_step); }

void Simulation::MoveWalls() { walls_.Move(time_, config_.time_step); }

std::optional<std::size_t> Simulation::IndexOf(std::int64_t id) const {
  for (std::size_t i = 0; i < particles_.size(); ++i) {
    if (particles_.id[i] == id) return i;
  }
  return std::nullopt;
}

const HertzMindlinParams& Simulation::PairParams(int mi, int mj) const {
  return pair_params_[static_cast<std::size_t>(mi) * materials_.size() +
                      static_cast<std::size_t>(mj)];
}

const HertzMindlinParams& Simulation::WallParams(int material, std::size_t wall) const {
  return walls_.Params(material, wall);
}

}  // namespace gyrocomp::core
