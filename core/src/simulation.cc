#include "gyrocomp/core/simulation.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>
#include <string>

#include "gyrocomp/core/integrator.h"
#include "gyrocomp/core/observables.h"
#include "gyrocomp/core/restitution.h"

namespace gyrocomp::core {

Simulation::Simulation(std::vector<Material> materials, EngineConfig config)
    : materials_(std::move(materials)), config_(config), neighbors_(0.0, 0.0) {
  if (materials_.empty()) throw std::invalid_argument("Simulation needs at least one material");
  if (config_.vector_lanes != 0 && config_.vector_lanes != 4 && config_.vector_lanes != 8) {
    throw std::invalid_argument("vector_lanes must be 0 (widest), 4 or 8, got " +
                                std::to_string(config_.vector_lanes));
  }
}

std::size_t Simulation::AddParticle(std::int64_t id, double radius, int material,
                                    const Vec3& position, const Vec3& velocity,
                                    const Vec3& angular_velocity) {
  const double density = materials_.at(static_cast<std::size_t>(material)).density;
  return particles_.Add(id, radius, density, material, position, velocity, angular_velocity);
}

std::size_t Simulation::AddWall(const Wall& wall) {
  walls_.push_back(wall);
  return walls_.size() - 1;
}

bool Simulation::driven() const {
  for (const Wall& w : walls_) {
    if (w.servo || w.rotation || w.gyration || SquaredNorm(w.velocity) > 0.0) return true;
  }
  return false;
}

void Simulation::Initialize() {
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
  wall_params_.assign(walls_.size(), {});
  for (std::size_t w = 0; w < walls_.size(); ++w) {
    const Material& mw = materials_.at(static_cast<std::size_t>(walls_[w].material));
    for (std::size_t a = 0; a < nm; ++a) {
      const Material& ma = materials_[a];
      wall_params_[w].push_back({EffectiveYoungsModulus(ma, mw), EffectiveShearModulus(ma, mw),
                                 damping(PairRestitution(ma, mw)), walls_[w].friction});
    }
    any_friction |= walls_[w].friction > 0.0;
  }
  // Without friction or fluid nothing produces a torque: skip rotation.
  rotation_ = any_friction || config_.lubrication.enabled();
  bool any_damping = config_.lubrication.enabled();
  for (const auto& q : pair_params_) any_damping |= q.damping_factor > 0.0;
  for (const auto& wall : wall_params_) {
    for (const auto& q : wall) any_damping |= q.damping_factor > 0.0;
  }
  predict_velocities_ = any_damping;
  vector_kernel_ = config_.vector_kernel && VectorKernelAvailable();
  const int widest = WidestVectorLanes();
  vector_lanes_ = config_.vector_lanes == 0 ? widest : std::min(config_.vector_lanes, widest);

  double max_radius = 0.0;
  for (double r : particles_.radius) max_radius = std::max(max_radius, r);
  if (config_.skin <= 0.0) config_.skin = 0.2 * max_radius;
  const double extra = config_.lubrication.enabled() ? config_.lubrication.cutoff_max : 0.0;
  neighbors_ = NeighborList(config_.skin, extra);
  if (config_.threads > 1) team_ = std::make_unique<ThreadTeam>(config_.threads);
  wall_history_.assign(walls_.size(), std::vector<Vec3>(particles_.size()));

  for (Wall& w : walls_) UpdateCylinderMotion(w, time_);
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
  rebuilt.AdoptHistory(neighbors_);
  neighbors_ = std::move(rebuilt);
  RebuildNeighbors();
  ComputeForces();
}

void Simulation::Step() {
  if (!initialized_) throw std::logic_error("Simulation::Step before Initialize");
  const double dt = config_.time_step;
  bool rebuild = false;
  if (team_active_) {
    // Each member kicks, drifts and checks its own share of the particles.
    moved_.assign(static_cast<std::size_t>(team_->size()), 0);
    team_->Run([&](int m) {
      const auto [begin, end] = MemberShare(m);
      HalfKick(particles_, dt, rotation_, begin, end);
      Drift(particles_, dt, begin, end);
      moved_[m] = neighbors_.MovedBeyondHalfSkin(particles_, begin, end) ? 1 : 0;
    });
    rebuild = neighbors_.CountChanged(particles_) ||
              std::find(moved_.begin(), moved_.end(), 1) != moved_.end();
  } else {
    HalfKick(particles_, dt, rotation_);
    Drift(particles_, dt);
    rebuild = neighbors_.NeedsRebuild(particles_);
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
  for (auto& history : wall_history_) ApplyOrder(history, order);
  SplitRows();
  RebuildWallCandidates();
}

double Simulation::WallCandidateRange() const {
  const LubricationParams& lub = config_.lubrication;
  return 2.0 * neighbors_.skin() + (lub.enabled() && lub.walls ? lub.cutoff_max : 0.0);
}

void Simulation::RebuildWallCandidates() {
  wall_candidates_.clear();
  for (const Wall& wall : walls_) {
    wall_candidates_.push_back(FindWallCandidates(wall, particles_, WallCandidateRange()));
  }
  wall_candidates_count_ = particles_.size();
}

void Simulation::RefreshWallCandidates() {
  if (wall_candidates_.size() != walls_.size() || wall_candidates_count_ != particles_.size()) {
    RebuildWallCandidates();
    return;
  }
  const double limit = 0.5 * neighbors_.skin();
  for (std::size_t w = 0; w < walls_.size(); ++w) {
    const WallCandidates& c = wall_candidates_[w];
    if (WallDisplacementBound(walls_[w], c.reference, c.extent) > limit) {
      wall_candidates_[w] = FindWallCandidates(walls_[w], particles_, WallCandidateRange());
    }
  }
}

std::pair<std::size_t, std::size_t> Simulation::MemberShare(int member) const {
  const std::size_t n = particles_.size();
  const auto members = static_cast<std::size_t>(team_->size());
  const auto m = static_cast<std::size_t>(member);
  // The member's own rows of the pair loop where the split is current: the
  // particles whose data its pair loop has just touched.
  if (row_split_.size() == members + 1 && row_split_.back() == n) {
    return {row_split_[m], row_split_[m + 1]};
  }
  return {n * m / members, n * (m + 1) / members};
}

void Simulation::SplitRows() {
  team_active_ = team_ && team_->size() > 1 &&
                 neighbors_.pair_count() >=
                     config_.min_pairs_per_thread * static_cast<std::size_t>(team_->size());
  if (team_active_) {
    // Rows split so that each member gets about the same work: a listed
    // pair costs a range test, a touching one the contact law (about 13
    // range tests' time, measured), one within lubrication range that law
    // (about 8). Touching is judged at the build's positions, so the split
    // is a function of the list alone and a restored run splits the same way.
    constexpr double kContactCost = 13.0;
    constexpr double kFluidCost = 8.0;
    const int members = team_->size();
    const auto& offsets = neighbors_.offsets();
    const auto& partners = neighbors_.partners();
    const auto& x = neighbors_.reference_positions();
    const auto& radius = particles_.radius;
    const double reach = config_.lubrication.enabled() ? config_.lubrication.cutoff_max : -1.0;
    const std::size_t n = particles_.size();
    std::vector<double> cost(n + 1, 0.0);  // cost[i]: rows before i
    for (std::size_t i = 0; i < n; ++i) {
      double row = static_cast<double>(offsets[i + 1] - offsets[i]);
      for (std::uint32_t k = offsets[i]; k < offsets[i + 1]; ++k) {
        const std::size_t j = partners[k];
        const double d2 = SquaredNorm(x[i] - x[j]);
        const double touch = radius[i] + radius[j];
        if (d2 < touch * touch) row += kContactCost;
        if (reach >= 0.0 && d2 < (touch + reach) * (touch + reach)) row += kFluidCost;
      }
      cost[i + 1] = cost[i] + row;
    }
    row_split_.assign(static_cast<std::size_t>(members) + 1, n);
    row_split_[0] = 0;
    std::size_t row = 0;
    for (int m = 1; m < members; ++m) {
      const double target = cost[n] * m / members;
      while (row < n && cost[row] < target) ++row;
      row_split_[m] = row;
    }
  }
}

void Simulation::StartForcePass(std::size_t begin, std::size_t end) {
  if (predict_velocities_) {
    // Still holding the previous step's forces here.
    PredictVelocities(particles_, config_.time_step, rotation_, predicted_velocity_.data(),
                      predicted_angular_velocity_.data(), begin, end);
  }
  ResetForces(particles_, config_.gravity, begin, end);
}

void Simulation::ComputeForces(bool then_kick) {
  const std::size_t n = particles_.size();
  RefreshWallCandidates();
  if (predict_velocities_) {
    predicted_velocity_.resize(n);
    predicted_angular_velocity_.resize(n);
  }
  if (team_active_ && n > 0) {
    ComputeForcesThreaded(then_kick);
    return;
  }
  StartForcePass(0, n);
  open_histories_.resize(1);
  sinks_.assign(1, ForceSink{});
  sinks_[0].force = &particles_.force;
  sinks_[0].torque = &particles_.torque;
  PrepareFluidBuffers(1);
  loads_.resize(1);
  ComputePairForces(0, n, sinks_[0]);
  if (config_.lubrication.enabled()) {
    AddAndClear(fluid_force_[0], fluid_torque_[0], 0, n);
  }
  ComputeWallForces(0, n, sinks_[0], loads_[0]);
  FinishForcePass(sinks_, loads_);
  if (then_kick) HalfKick(particles_, config_.time_step, rotation_);
}

void Simulation::ComputeForcesThreaded(bool then_kick) {
  const std::size_t n = particles_.size();
  const int members = team_->size();
  thread_force_.resize(members);
  thread_torque_.resize(members);
  for (int m = 0; m < members; ++m) {
    thread_force_[m].resize(n);
    thread_torque_[m].resize(n);
  }
  sinks_.assign(static_cast<std::size_t>(members), ForceSink{});
  PrepareFluidBuffers(members);
  loads_.resize(static_cast<std::size_t>(members));
  open_histories_.resize(static_cast<std::size_t>(members));
  std::vector<ForceSink>& sinks = sinks_;
  std::vector<std::vector<WallLoad>>& loads = loads_;
  team_->Run([&](int m) {
    const auto [begin, end] = MemberShare(m);
    StartForcePass(begin, end);
    // The pair loop reads the predicted velocities of every member's
    // particles; without them it reads nothing this pass writes.
    if (predict_velocities_) team_->Sync();
    sinks[m].force = &thread_force_[m];
    sinks[m].torque = &thread_torque_[m];
    sinks[m].member = m;
    ComputePairForces(row_split_[m], row_split_[m + 1], sinks[m]);
    team_->Sync();  // every pair force is in some buffer
    // Merge this member's particles in member order, then clear the buffers.
    for (int b = 0; b < members; ++b) AddAndClear(thread_force_[b], thread_torque_[b], begin, end);
    if (sinks[m].fluid_force) {
      for (int b = 0; b < members; ++b) AddAndClear(fluid_force_[b], fluid_torque_[b], begin, end);
    }
    ForceSink direct;
    direct.force = &particles_.force;
    direct.torque = &particles_.torque;
    ComputeWallForces(begin, end, direct, loads[m]);
    if (direct.max_overlap_ratio > sinks[m].max_overlap_ratio) {
      sinks[m].max_overlap_ratio = direct.max_overlap_ratio;
      sinks[m].max_overlap_particle = direct.max_overlap_particle;
    }
    sinks[m].sliding += direct.sliding;
    // This member's particles have all their forces: kick them now rather
    // than in another team run.
    if (then_kick) HalfKick(particles_, config_.time_step, rotation_, begin, end);
  });
  FinishForcePass(sinks_, loads_);
}

void Simulation::AddAndClear(std::vector<Vec3>& force, std::vector<Vec3>& torque,
                             std::size_t begin, std::size_t end) {
  for (std::size_t i = begin; i < end; ++i) {
    particles_.force[i] += force[i];
    particles_.torque[i] += torque[i];
    force[i] = Vec3{};
    torque[i] = Vec3{};
  }
}

void Simulation::PrepareFluidBuffers(int members) {
  if (!config_.lubrication.enabled()) return;
  const std::size_t n = particles_.size();
  fluid_force_.resize(static_cast<std::size_t>(members));
  fluid_torque_.resize(static_cast<std::size_t>(members));
  for (std::size_t m = 0; m < fluid_force_.size(); ++m) {
    fluid_force_[m].resize(n);  // new entries are zero; old ones were cleared
    fluid_torque_[m].resize(n);
    sinks_[m].fluid_force = &fluid_force_[m];
    sinks_[m].fluid_torque = &fluid_torque_[m];
  }
}

void Simulation::FinishForcePass(const std::vector<ForceSink>& sinks,
                                 const std::vector<std::vector<WallLoad>>& loads) {
  max_overlap_ratio_ = 0.0;
  max_overlap_particle_ = -1;
  sliding_contacts_ = 0;
  for (const ForceSink& s : sinks) {
    if (s.max_overlap_ratio > max_overlap_ratio_) {
      max_overlap_ratio_ = s.max_overlap_ratio;
      max_overlap_particle_ = s.max_overlap_particle;
    }
    sliding_contacts_ += s.sliding;
  }
  for (std::size_t w = 0; w < walls_.size(); ++w) {
    Wall& wall = walls_[w];
    wall.load = Vec3{};
    wall.normal_load = 0.0;
    wall.contact_stiffness = 0.0;
    wall.contacts = 0;
    for (const auto& member : loads) {
      wall.load += member[w].load;
      wall.normal_load += member[w].normal_load;
      wall.contact_stiffness += member[w].contact_stiffness;
      wall.contacts += member[w].contacts;
    }
  }
}

void Simulation::ServoHalfKick() {
  const double half = 0.5 * config_.time_step;
  for (Wall& w : walls_) {
    if (!w.servo) continue;
    const ServoControl& s = *w.servo;
    const double speed = Dot(w.velocity, w.normal);
    const double damping = 2.0 * s.damping_ratio * std::sqrt(s.mass * w.contact_stiffness);
    const double target = ServoTarget(s, time_) * s.area;
    const double error = target - w.normal_load;
    const double force = error - damping * speed + w.servo_integral;
    w.velocity = w.normal * (speed + half * force / s.mass);
    // Without a damper there is no bias to take back; during the ramp the
    // target moves anyway. Clamped to the target so that nothing winds it
    // up, and at most a tenth of the error a half step where a very large
    // damping ratio would make tau_i shorter than the step.
    if (damping > 0.0 && time_ >= s.ramp_start + s.ramp_time) {
      const double gain = std::min(0.1, half * damping / (kServoIntegralTime * s.mass));
      w.servo_integral =
          std::clamp(w.servo_integral + gain * error, -std::abs(target), std::abs(target));
    }
  }
}

void Simulation::MoveWalls() {
  const double dt = config_.time_step;
  for (Wall& w : walls_) {
    if (w.kind == WallKind::kPlane) {
      w.point += w.velocity * dt;
    } else {
      UpdateCylinderMotion(w, time_);
    }
  }
}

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
  return wall_params_[wall][static_cast<std::size_t>(material)];
}

}  // namespace gyrocomp::core
