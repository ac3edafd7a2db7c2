// The force pass's working state, internal to the engine: where a pass
// writes (ForceSink), the threaded pass's blocks of rows, their buffers and
// claims, the velocities predicted for the dampers and the packed records
// the vector kernels read, and each wall's candidates. Simulation holds
// one; simulation.h only names it, so that none of this is the engine's
// interface.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "gyrocomp/core/thread_team.h"
#include "gyrocomp/core/vec3.h"
#include "gyrocomp/core/wall_system.h"
#include "kernels/lane_records.h"
#include "parallel/block_claims.h"
#include "parallel/fluid_load.h"
#include "parallel/spill_targets.h"
#include "parallel/zeroed_buffer.h"
#include "walls/wall_candidates.h"

namespace gyrocomp::core {

// Where a force pass writes: the particles' own arrays and, threaded, one
// block of rows' buffers for the forces on later blocks' particles (added
// in block order after the pass, so the sum is deterministic).
struct ForceSink {
  Vec3* force = nullptr;
  Vec3* torque = nullptr;
  // With lubrication, its forces apart (pair_kernel.h), zero at the start.
  FluidLoad* fluid = nullptr;
  SpillTargets spill;  // threaded: the block's buffers (zero at the start)
  double max_overlap_ratio = 0.0;
  std::int64_t max_overlap_particle = -1;
  std::int64_t sliding = 0;
  int block = 0;  // which block of rows (and open histories)
};
// One block of rows of a threaded pass: its rows [begin, end), and one
// past the last particle its pairs touch (the half list's partners come
// later in the cell order, so its buffers are written in [begin, reach)).
struct RowBlock {
  std::size_t begin = 0, end = 0, reach = 0;
  double work = 0.0;  // its share of the pass's estimated work
};
// The work before each cut between the blocks of a pass over the whole
// scene's n rows whose work is total_cost (SplitRows): a function of n and
// the total alone, so that a split scene's ranks cut one rank's blocks.
std::vector<double> RowBlockTargets(double total_cost, std::size_t n);
// The list entries of one block's rows whose tangential history may be
// non-zero (those in contact at the last pass), so that the vector loop
// clears the histories of opened pairs without reading every entry's.
// Valid while `epoch` is the list's: a rebuild or a restore renumbers the
// entries (and is the only time the blocks change). A cache line each:
// the members append to different blocks' at the same time.
struct alignas(64) OpenHistories {
  std::uint64_t epoch = 0;
  std::vector<std::uint32_t> entries, next;
};

struct ForcePass {
  // Velocities predicted to the end of the step (v + dt/2 F_old / m).
  std::vector<Vec3> predicted_velocity;
  std::vector<Vec3> predicted_angular_velocity;
  // The wet vector pass's packed copies of position and radius and of the
  // damper velocities (lane_records.h), written at each pass's start.
  bool lane_records = false;
  ZeroedArray<LaneSite> lane_sites;
  ZeroedArray<LaneDamper> lane_dampers;
  // Threaded force pass: the team, the blocks of rows (cut by estimated
  // work at each rebuild, a number that depends on the particle count only,
  // so that any team size gives the same bits) and each block's buffers.
  // The members claim blocks as they go (BlockClaims).
  std::unique_ptr<ThreadTeam> team;
  std::vector<RowBlock> blocks;
  // Per block, its forces on later blocks' particles (contact, lubrication).
  std::vector<ZeroedBuffer> block_force, block_torque;
  std::vector<ZeroedArray<FluidLoad>> block_fluid;
  // Claims of each team run over the blocks: the integrator's first half
  // (kick, drift), the start of the force pass, its pairs, its finish.
  BlockClaims drift_claims, start_claims, pair_claims, finish_claims;
  // Lubrication forces of a pass, added to the forces after it.
  ZeroedArray<FluidLoad> fluid;
  std::vector<char> moved;          // per member: a particle moved beyond half the skin
  std::vector<double> member_work;  // pair work done, per member
  // The pass's results per sink (one, or one per block) and, threaded, the
  // blocks' wall passes, kept to avoid allocating each step.
  std::vector<ForceSink> sinks, wall_sinks;
  std::vector<std::vector<WallLoad>> loads;
  std::vector<OpenHistories> open_histories;  // per sink
  // The list entries the contact models saw touching at the last pass
  // (ascending), valid while the epoch is the list's: theirs are the
  // histories to clear when they open.
  std::vector<std::uint32_t> model_contacts;
  std::uint64_t model_contacts_epoch = 0;
  // Per wall, the particles near it (wall_candidates.h): rebuilt with the
  // neighbour list and whenever the wall has moved half a skin since.
  std::vector<WallCandidates> wall_candidates;
  std::size_t wall_candidates_count = 0;  // particles when they were built
};

}  // namespace gyrocomp::core
