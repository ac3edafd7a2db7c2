// The engine: particles, walls, a neighbour list and the contact laws,
// advanced by velocity Verlet. The step reads like the algorithm; the
// formulas live in the kernels (hertz_mindlin.h, lubrication.h, walls.h).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <utility>
#include <vector>

#include "gyrocomp/core/byte_stream.h"
#include "gyrocomp/core/guards.h"
#include "gyrocomp/core/hertz_mindlin.h"
#include "gyrocomp/core/lubrication.h"
#include "gyrocomp/core/material.h"
#include "gyrocomp/core/neighbor_list.h"
#include "gyrocomp/core/observables.h"
#include "gyrocomp/core/particles.h"
#include "gyrocomp/core/thread_team.h"
#include "gyrocomp/core/wall_system.h"
#include "gyrocomp/core/walls.h"

namespace gyrocomp::core {

struct KernelParticles;  // the vector kernels' view of the particles (core/kernels)
class ContactModel;      // contact models beyond the base law (core/contact)
// The force pass's working state and its parts (core/engine/force_pass.h).
struct ForcePass;
struct ForceSink;
struct FluidLoad;
class BlockClaims;
class Communicator;
struct ParticleFindings;  // the guards' particle checks (core/engine/guards.cc)
struct DomainState;  // a rank's share of a split scene (core/engine/domain.h)
struct WallTerm;     // one wall contact's terms, for a split scene's sums (the same)

// A split scene's rank (Simulation::split_statistics): its share and the
// time its steps spent exchanging with the other ranks, waits for them
// included (a slower rank shows as the others' wait).
struct SplitStatistics {
  int ranks = 1;
  std::size_t own = 0, ghosts = 0;   // particles now
  double ghost_seconds = 0.0;        // the ghosts' state, each step
  double agree_seconds = 0.0;        // deciding together whether to rebuild
  double sums_seconds = 0.0;         // the pass's sums passed from rank to rank
  double rebuild_seconds = 0.0;      // rebuilds: the moves, the list and the histories
  double force_seconds = 0.0;        // this rank's force passes, the sums' exchange not included
  std::int64_t steps = 0;
  // Own particles that came from another rank with a contact history.
  std::int64_t crossed_in_contact = 0;
};

// Every tunable of the engine, with its default.
struct EngineConfig {
  double time_step = 1e-7;  // s
  Vec3 gravity;             // m/s^2 (zero: off)
  double skin = 0.0;        // neighbour-list skin, m (0: 0.2 x the largest radius)
  // Threads for the force pass. Results are deterministic: every count that
  // runs the team (see below) gives the same bits, since the rows are cut
  // into blocks by the particle count alone and each block sums its own
  // forces; one thread sums them in another order, so its bits differ.
  // Split over ranks, each rank runs this many, with the bits of one rank
  // running as many (docs/parallel.md).
  int threads = 1;
  // Below this many neighbour-list entries per thread a step runs on one
  // thread: moving the particles' data between cores then costs more than
  // the thread saves (two threads at N = 1000, dry, ran 0.7x the speed of
  // one). Decided at each list build from the list alone, so a run and its
  // restart decide alike. 0: always use the threads.
  std::size_t min_pairs_per_thread = 8000;
  // The vector pair loop where the CPU has it. It gives the scalar loop's
  // bits, four (AVX2) or eight (AVX-512) pairs at a time; off only to
  // compare the two.
  bool vector_kernel = true;
  // Its lanes: 0 for the widest the CPU runs (8 with AVX-512, else 4), 4 for
  // AVX2 even where AVX-512 is there, 8 for AVX-512 where the CPU has it
  // (else 4). Every width gives the same bits.
  int vector_lanes = 0;
  LubricationParams lubrication;
  GuardConfig guards;
  // The ranks this engine is one of (domain decomposition, domain.h); null
  // or one rank: the whole scene here. Not owned; it must outlive the engine.
  Communicator* communicator = nullptr;
};

class Simulation {
 public:
  Simulation(std::vector<Material> materials, EngineConfig config);
  ~Simulation();
  Simulation(Simulation&&) noexcept;
  Simulation& operator=(Simulation&&) noexcept;

  // Set-up: add particles and walls, then call Initialize() once.
  std::size_t AddParticle(std::int64_t id, double radius, int material, const Vec3& position,
                          const Vec3& velocity = {}, const Vec3& angular_velocity = {});
  std::size_t AddWall(const Wall& wall);
  void Initialize();

  // One velocity-Verlet step.
  void Step();
  // Runs until `time` is reached or a guard trips; returns the trip if any.
  std::optional<GuardTrip> RunUntil(double time);
  // Runs guards now (also done every check_interval steps by RunUntil).
  std::optional<GuardTrip> CheckGuards();

  double time() const { return time_; }
  std::int64_t step_count() const { return steps_; }
  double time_step() const { return config_.time_step; }
  const EngineConfig& config() const { return config_; }
  // Guards may change between stages of a scene (e.g. a kinetic-energy cap once driven).
  void set_guards(const GuardConfig& guards) { config_.guards = guards; }
  // A scene may change the step between stages (velocity Verlet restarts
  // cleanly at a step boundary).
  void set_time_step(double dt) { config_.time_step = dt; }
  // Switches the fluid on or off between stages (rebuilds the neighbour list
  // for the new interaction range, keeping contact histories).
  void SetLubrication(const LubricationParams& lubrication);
  bool rotation_enabled() const { return rotation_; }
  bool driven() const;
  // Whether this build and CPU have the AVX2 pair loop, and whether it runs.
  static bool VectorKernelAvailable();
  bool vector_kernel() const { return vector_kernel_; }
  // The most lanes the CPU runs the pair loop with (8: AVX-512, 4: AVX2,
  // 0: none), and the lanes it runs with here (0: the scalar loop).
  static int WidestVectorLanes();
  int vector_lanes() const { return vector_kernel_ ? vector_lanes_ : 0; }

  Particles& particles() { return particles_; }
  const Particles& particles() const { return particles_; }
  std::vector<Wall>& walls() { return walls_.walls(); }
  const std::vector<Wall>& walls() const { return walls_.walls(); }
  const WallSystem& wall_system() const { return walls_; }
  const NeighborList& neighbor_list() const { return neighbors_; }
  // Whether steps now run on the thread team (see min_pairs_per_thread).
  bool threads_active() const { return team_active_; }
  // The pair work each team member has done in threaded passes, in whole
  // passes' worth (each block counts its share of the estimated work): the
  // members claim blocks as they go, so one on a slower core does less.
  const std::vector<double>& pair_work_by_member() const;
  // How long each team member has waited so far (thread_team.h); empty
  // without a team.
  std::vector<TeamWaits> team_waits() const;
  const std::vector<Material>& materials() const { return materials_; }

  // Split over ranks (EngineConfig.communicator with more than one rank):
  // this engine holds its rank's particles and ghost copies of its
  // neighbours' (core/engine/domain.h). Every rank adds every particle and
  // the walls before Initialize; Step, RunUntil, CheckGuards, SetLubrication,
  // SaveState, RestoreState and Whole are then collective (every rank calls
  // them at the same point). The results are one rank's, bit for bit.
  bool split() const { return domain_ != nullptr; }
  // This rank's own particles, [owned_begin, owned_end) (all of them unsplit).
  std::size_t owned_begin() const;
  std::size_t owned_end() const;
  // The whole scene as one engine would hold it, to measure: this engine,
  // or, split, every rank's particles, contacts and histories gathered into
  // a copy (collective; gathered again only after the state changed).
  const Simulation& Whole() const;
  // MeasureEnergies(Whole()), bit for bit, without gathering the whole
  // scene on a split one (its sums passed from rank to rank in order).
  Energies WholeEnergies() const;
  SplitStatistics split_statistics() const;

  // Index of the particle with stable id `id` (linear search; for tests and output).
  std::optional<std::size_t> IndexOf(std::int64_t id) const;

  // Contact constants of a particle pair (by material) and of a particle-wall pair.
  const HertzMindlinParams& PairParams(int material_i, int material_j) const;
  const HertzMindlinParams& WallParams(int material, std::size_t wall) const;
  // Tangential history of particle i against wall w.
  const Vec3& WallHistory(std::size_t wall, std::size_t i) const { return walls_.history(wall)[i]; }
  // The contact models that run (contact/contact_model.h; those the
  // materials switch on), their history per contact in Vec3s, and the
  // history h (< model_history_size()) of particle i against wall w.
  std::size_t contact_model_count() const { return contact_models_.size(); }
  std::size_t model_history_size() const { return model_history_size_; }
  const Vec3& WallModelHistory(std::size_t wall, std::size_t h, std::size_t i) const {
    return walls_.model_history(wall, h)[i];
  }

  // The full dynamic state (particles, walls, neighbour list and contact
  // histories, clock, guards): a Simulation built the same way and restored
  // from it continues bit-identically. Materials and the derived contact
  // constants are not saved; they come from the construction.
  void SaveState(ByteWriter& out) const;
  // Throws std::runtime_error if the state does not fit this simulation.
  void RestoreState(ByteReader& in);

  // The force pass alone (used by Step; public for verification tests).
  // then_kick: also the closing half kick of the step, done by each thread
  // on its own particles as soon as their forces are final.
  void ComputeForces(bool then_kick = false);
  // Largest overlap / R(smaller sphere) seen in the last force pass.
  double last_max_overlap_ratio() const { return max_overlap_ratio_; }
  std::int64_t last_max_overlap_particle() const { return max_overlap_particle_; }
  std::int64_t sliding_contacts() const { return sliding_contacts_; }

 private:
  void RebuildNeighbors();
  void RebuildWallCandidates();
  // Rebuilds the candidates of each wall that moved half a skin (or all of
  // them if walls or particles were added since).
  void RefreshWallCandidates();
  double WallCandidateRange() const;
  // Cuts the rows into blocks of about equal work (at each rebuild).
  void SplitRows();
  // Each row's estimated work summed over the rows before it (cost[i], n + 1
  // entries), and one past the furthest partner of the rows before it.
  void RowCosts(std::vector<double>& cost, std::vector<std::size_t>& touched) const;
  // Calls rows(begin, end) for member m's share of the particles in a
  // threaded pass: the blocks it claims (its own group first), or an equal
  // share while the blocks are not current.
  template <class Rows>
  void ForMemberRows(BlockClaims& claims, int member, Rows&& rows);
  // The first half kick and the drift of [begin, end); true if one of them
  // moved beyond half the skin since the list was built.
  bool KickAndDrift(std::size_t begin, std::size_t end);
  // Predicts [begin, end)'s velocities (for the dampers) and resets their
  // forces to gravity.
  void StartForcePass(std::size_t begin, std::size_t end);
  // The packed records of [begin, end) from the particles' arrays.
  void FillLaneRecords(std::size_t begin, std::size_t end);
  void ComputePairForces(std::size_t row_begin, std::size_t row_end, ForceSink& sink);
  void ComputePairForcesVectorized(std::size_t row_begin, std::size_t row_end, ForceSink& sink);
  void ComputeWallForces(std::size_t begin, std::size_t end, ForceSink& sink,
                         std::vector<WallLoad>& loads);
  // Points the vector kernels at the particles' arrays.
  void FillKernelParticles(KernelParticles& out) const;
  // Wall w's dry contacts among the candidates [first, last) with the
  // vector kernel: the scalar loop's results, bit for bit (and, split, each
  // contact's terms appended to `terms`).
  WallLoad VectorWallContacts(std::size_t w, const std::uint32_t* first, const std::uint32_t* last,
                              ForceSink& sink, std::vector<WallTerm>* terms);
  // Refreshes the wall candidates and sizes the pass's per-particle arrays.
  void PreparePass();
  void ComputeForcesThreaded(bool then_kick);
  // After every block's pairs: block b's particles get the blocks' buffered
  // forces (in block order), their wall forces and, if asked, their kick.
  void FinishBlock(std::size_t b, bool then_kick);
  // Sizes the buffers of a pass (zero) and points the sinks (one per block
  // if threaded) at them.
  void PrepareBuffers(bool threaded);
  // Adds a buffer's forces and torques of [begin, end) to the particles' and
  // zeroes them there, ready for the next pass.
  void AddAndClear(Vec3* force, Vec3* torque, std::size_t begin, std::size_t end);
  void AddAndClear(FluidLoad* fluid, std::size_t begin, std::size_t end);
  // The pass's maxima, counts and wall loads from the sinks, in order.
  void FinishForcePass();
  void ServoHalfKick();
  void MoveWalls();
  // The contact models' forces, after the base law's (contact_model_pass.cc):
  // on the touching pairs, then on the wall contacts.
  void ApplyContactModels();
  void ApplyContactModelsToPairs();
  void ApplyContactModelsToWalls();
  // Particle i's pair of list entry k, if touching; true if it is.
  bool ApplyContactModelsToPair(std::size_t i, std::uint32_t k, std::vector<Vec3>& scratch);

  std::vector<Material> materials_;
  EngineConfig config_;
  Particles particles_;
  WallSystem walls_;  // the walls, their contact constants and histories
  NeighborList neighbors_;
  std::vector<HertzMindlinParams> pair_params_;  // [mi * nmat + mj]
  std::vector<std::unique_ptr<ContactModel>> contact_models_;
  // Split over ranks (domain_*.cc): the layout and the whole scene's copy.
  std::unique_ptr<DomainState> domain_;
  mutable std::unique_ptr<Simulation> whole_;
  void InitializeSplit();
  // Takes this rank's share of a whole scene's state.
  void ScatterFrom(const Simulation& whole);
  void LayOutRank(const std::vector<long>& layer);
  void StepSplit();
  // The ghosts' state to the ranks they belong to, and from them (a send
  // does not wait: the rank moves its inner particles in between).
  void SendGhosts();
  void ReceiveGhosts();
  bool AnyRank(bool mine) const;
  // Moves particles to the ranks owning their layers now, sends the ghosts
  // and the contact histories, and builds the list (the rebuild of a split
  // scene); with `fresh` the list starts from it (a new range).
  void RebuildSplit(NeighborList* fresh = nullptr);
  void ComputeForcesSplit(bool then_kick);
  // The threaded pass on a split rank (domain_threads.cc): the blocks are
  // one rank's, cut over the whole scene's rows, each rank computing its
  // pieces of them.
  void SplitRowsAcrossRanks();
  // KickAndDrift, shared among the team's members while it runs (each
  // particle moves alone: the same bits).
  bool KickAndDriftOnTeam(std::size_t begin, std::size_t end);
  void ComputeForcesSplitThreaded(bool then_kick);
  // A threaded pass's sinks, buffers and claims for its blocks (and as many
  // sets of open histories as its sinks).
  void StartThreadedPass(std::size_t open_history_sets);
  // Its sums over the ranks, block by block as one rank's threaded pass adds them.
  void FinishSplitThreadedPass(const std::vector<ForceSink>& owned_pairs);
  // The pass's maxima, counts and wall sums over the ranks, in one rank's order.
  void FinishSplitPass(const ForceSink& owned_pairs, const ForceSink& walls);
  void GatherWhole() const;
  std::optional<GuardTrip> CheckGuardsSplit();
  // The guards after the particles' own checks (the first particle not
  // finite, and outside the domain), in their order; the energies asked
  // for only where a guard needs them.
  std::optional<GuardTrip> GuardTripOf(const ParticleFindings& found,
                                       const std::function<double()>& total_energy,
                                       const std::function<double()>& kinetic_energy);
  std::size_t model_history_size_ = 0;  // Vec3s per contact, all models
  // Velocities predicted to the end of the step (v + dt/2 F_old / m) for the
  // dampers (the pass keeps them): the mid-step velocity would lag them by
  // half a step, which shifts the restitution of strongly damped impacts by
  // a few percent.
  bool predict_velocities_ = false;
  // The force pass's working state (engine/force_pass.h): the predicted
  // velocities and packed records the kernels read, the threaded pass's
  // blocks, buffers and claims, each wall's candidates.
  std::unique_ptr<ForcePass> pass_;
  std::uint64_t list_epoch_ = 1;  // changes whenever list entries are renumbered
  bool rotation_ = true;
  bool team_active_ = false;  // the list is long enough for the team (SplitRows)
  bool vector_kernel_ = false;
  int vector_lanes_ = 0;
  bool initialized_ = false;
  double time_ = 0.0;
  std::int64_t steps_ = 0;
  double max_overlap_ratio_ = 0.0;
  std::int64_t max_overlap_particle_ = -1;
  std::int64_t sliding_contacts_ = 0;
  double energy_reference_ = 0.0;
  double energy_scale_ = 0.0;
};

}  // namespace gyrocomp::core
