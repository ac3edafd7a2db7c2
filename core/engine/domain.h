// A scene split over ranks (docs/parallel.md): the layout of one rank's
// particles and what its steps exchange. Internal to the engine.
//
// The split follows the neighbour list's cells: the grid over the whole
// scene (the same on every rank) has layers of cells along z, and each rank
// owns a run of whole layers. The layers are at least one interaction range
// and a skin thick, so an owned particle's partners lie in its own layer or
// the next one either way: a rank holds its layers and, as ghosts, the one
// layer on either side. The whole scene's particles are sorted by cell with
// z slowest, so a rank's particles are a contiguous run of the whole
// order, in that order: each particle sees the same partners in the same
// order, and each sum runs in the same order, as on one rank. That is why
// the results are those of one rank, bit for bit.
//
// Why z, the mold's axis: the mold gyrates about it by a degree or so, and
// the plate moves along it, so the layers keep their particles; the
// specimen is as tall as it is wide, so the slabs' faces (the ghosts) are
// its cross-section.
#pragma once

#include <cstddef>
#include <chrono>
#include <cstdint>
#include <vector>

#include "gyrocomp/core/cell_grid.h"
#include "gyrocomp/core/communicator.h"
#include "gyrocomp/core/lubrication.h"
#include "gyrocomp/core/neighbor_list.h"
#include "gyrocomp/core/particles.h"
#include "gyrocomp/core/wall_system.h"
#include "gyrocomp/core/walls.h"
#include "gyrocomp/core/vec3.h"

namespace gyrocomp::core {

// One wall contact's share of its wall's sums, kept in order so that the
// ranks can add them in the order one rank does (the sums' order is the
// whole scene's particle order, rank by rank).
struct WallTerm {
  Vec3 force;          // on the particle
  double normal = 0.0;  // force . normal
  double stiffness = 0.0;
  double overlap_ratio = 0.0;
  std::int64_t particle = -1;
  bool contact = false;  // touching (not only within the fluid's reach)
};

// One wall's sums over the ranks, as they are passed along: its load and
// its contacts' largest overlap (the first in the order).
struct WallPartial {
  WallLoad load;
  double max_overlap_ratio = 0.0;
  std::int64_t max_overlap_particle = -1;
};
// Adds the terms to the wall's sums, in their order.
inline void FoldWallTerms(const std::vector<WallTerm>& terms, WallPartial& part) {
  for (const WallTerm& t : terms) {
    if (t.contact) {
      part.load.contact_stiffness += t.stiffness;
      ++part.load.contacts;
      if (t.overlap_ratio > part.max_overlap_ratio) {
        part.max_overlap_ratio = t.overlap_ratio;
        part.max_overlap_particle = t.particle;
      }
    }
    part.load.load -= t.force;
    part.load.normal_load += t.normal;
  }
}

struct DomainState {
  explicit DomainState(Communicator& c) : comm(c), rank(c.rank()), ranks(c.size()) {}

  Communicator& comm;
  int rank = 0, ranks = 1;
  std::size_t global_count = 0;  // particles in the whole scene
  double max_radius = 0.0;       // of every particle (fixed)
  CellGrid grid;                 // at the last build
  // Rank r owns the layers [cut[r], cut[r + 1]); layer_start[l] is the
  // whole-scene index of layer l's first particle (layers + 1 entries).
  std::vector<long> cut;
  std::vector<std::int64_t> layer_start;
  // This rank's particles: the ghosts of the layer below in [0, owned_begin),
  // its own in [owned_begin, owned_end), the ghosts above in [owned_end, n).
  std::size_t owned_begin = 0, owned_end = 0;
  // The ranks the ghost layers belong to (-1: none), and the ends of this
  // rank's first and last layer, the ghosts it sends them.
  int below = -1, above = -1;
  std::size_t first_layer_end = 0, last_layer_begin = 0;
  // Each particle's index in the whole scene (its place in one rank's order).
  std::vector<std::int64_t> whole_index;
  // Per block of rows (one without threads), per wall, this pass's contact
  // terms in order.
  std::vector<std::vector<std::vector<WallTerm>>> wall_terms;
  // Threaded: the whole scene's blocks (SplitRows' count), and the one each
  // of this rank's blocks of rows is a piece of.
  std::size_t whole_blocks = 0;
  std::vector<std::size_t> piece_of;
  // The time spent in each kind of exchange (split_statistics).
  double ghost_seconds = 0.0, agree_seconds = 0.0, sums_seconds = 0.0, rebuild_seconds = 0.0,
         force_seconds = 0.0;
  std::int64_t steps = 0;
  // Each rank's share of the work at the cuts, and this rank's force-pass
  // time when they were made: a rank on a slower core gets less at the next
  // rebuild (the results do not depend on the cuts).
  std::vector<double> shares;
  double force_seconds_at_cut = 0.0;
  // Particles that came to this rank with a contact history to carry.
  std::int64_t crossed_in_contact = 0;
  // Counts the state's changes; `whole_version`: the one gathered last.
  std::uint64_t version = 1, whole_version = 0;

  long layers() const { return grid.dims[2]; }
  // A sum over the whole scene in one rank's order: rank 0 starts from
  // `start`, each rank folds its share into what the rank before passed
  // (fold: bytes in, bytes out) and passes it on; every rank returns the
  // last rank's result.
  template <class Fold>
  std::string PassAlong(const std::string& start, Fold&& fold) {
    std::string partial = rank == 0 ? start : comm.Exchange({}, {rank - 1})[0];
    partial = fold(partial);
    const int last = ranks - 1;
    if (rank < last) {
      comm.Exchange({{rank + 1, partial}}, {});
      return comm.Exchange({}, {last})[0];
    }
    std::vector<std::pair<int, std::string>> to;
    for (int r = 0; r < last; ++r) to.emplace_back(r, partial);
    comm.Exchange(to, {});
    return partial;
  }
  // The rank owning layer l.
  int OwnerOf(long layer) const;
  bool owns_layers() const { return cut[rank] < cut[rank + 1]; }
};

// Adds the seconds from its start to its end to `total`.
class Stopwatch {
 public:
  explicit Stopwatch(double& total) : total_(total), start_(std::chrono::steady_clock::now()) {}
  ~Stopwatch() {
    total_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }
  Stopwatch(const Stopwatch&) = delete;
  Stopwatch& operator=(const Stopwatch&) = delete;

 private:
  double& total_;
  std::chrono::steady_clock::time_point start_;
};

// The cuts that give each rank its share of the work (shares summing to 1),
// in whole layers, from the work per layer (AddWork).
std::vector<long> CutLayers(const std::vector<double>& work, const std::vector<double>& shares);
// Adds particle i's share of a step's work to its layer's, in list
// entries' range tests: each entry of its row, a touching pair and a wall
// contact as kContactWork more, a pair within the fluid's reach as
// kFluidWork more (the threaded pass's measured costs, simulation.cc), and
// its kick, drift and start of the pass as kParticleWork; its pairs with
// the layer above count there once more (a rank whose slab starts there
// computes them as ghost rows). The cuts do not change the results, only
// how long the ranks wait for each other.
constexpr double kParticleWork = 4.0;
constexpr double kContactWork = 13.0;
constexpr double kFluidWork = 8.0;
struct WorkInputs {
  const NeighborList& list;
  const Particles& particles;
  const std::vector<Wall>& walls;
  double fluid_reach = 0.0;  // h_max, 0 dry
};
inline double FluidReach(const LubricationParams& lub) { return lub.enabled() ? lub.cutoff_max : 0.0; }
void AddWork(const WorkInputs& in, std::size_t i, const std::vector<long>& layer,
             std::vector<double>& work);

}  // namespace gyrocomp::core
