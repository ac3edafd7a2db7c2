// The particle-particle force loop, and the wall contacts' law, with AVX2
// (four pairs at a time) or AVX-512 (eight), for CPUs that have them
// (internal to the engine; Simulation::ComputePairForces and the wall loop
// pick them). They do exactly the scalar loops' arithmetic in each lane and
// add the forces in the scalar loops' order, so their results are the same
// bits: a test runs both and compares them.
//
// The order both loops keep: contact forces go to `force`/`torque` in list
// order (a row's own sum added at its end); lubrication forces go to
// `fluid` (fluid_load.h), also in list order for the partners, while a
// row's own sum is kept in four partial sums (the row's n-th pair in range
// goes to sum n mod 4) added as (s0 + s1) + (s2 + s3) at the row's end. The
// caller adds the fluid arrays to the forces after the pass. So the vector
// loop runs the contact law only on touching pairs and the lubrication law
// in blocks of one row, without interleaving the two.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "parallel/fluid_load.h"
#include "gyrocomp/core/hertz_mindlin.h"
#include "kernels/lane_records.h"
#include "gyrocomp/core/lubrication.h"
#include "parallel/spill_targets.h"
#include "gyrocomp/core/vec3.h"

namespace gyrocomp::core {

// The particles' arrays the kernels read (pointers into the engine's).
struct KernelParticles {
  const Vec3* position = nullptr;
  const Vec3* velocity = nullptr;
  const Vec3* angular_velocity = nullptr;
  const Vec3* damper_velocity = nullptr;  // predicted, or velocity itself
  const Vec3* damper_angular_velocity = nullptr;
  const double* radius = nullptr;
  const double* inv_mass = nullptr;
  const int* material = nullptr;
  const std::int64_t* id = nullptr;
  // The packed copies of position, radius and damper velocities (the wet
  // pass needs them; null elsewhere).
  const LaneSite* site = nullptr;
  const LaneDamper* damper = nullptr;
};

// What one pass reads and where it writes (pointers into the engine's arrays).
struct PairKernelInput : KernelParticles {
  const std::uint32_t* offsets = nullptr;  // half neighbour list, CSR rows
  const std::uint32_t* partners = nullptr;
  // Per row, where its sure pairs begin (NeighborList::sure_begin: in
  // lubrication range and apart, no test needed); null: none.
  const std::uint32_t* sure_begin = nullptr;
  Vec3* history = nullptr;                     // per list entry
  const HertzMindlinParams* params = nullptr;  // [mi * material_count + mj]
  std::size_t material_count = 0;
  Vec3* force = nullptr;
  Vec3* torque = nullptr;
  FluidLoad* fluid = nullptr;  // with lubrication: its forces, added later
  // A partner from spill.from on gets its forces there instead (a threaded
  // pass's block writes its own rows directly, the later rows to buffers).
  SpillTargets spill;
  double time_step = 0.0;
  LubricationParams lubrication;
  bool rotation = true;
  bool predict = false;
  int lanes = 4;  // 4: AVX2; 8: AVX-512 (where WidestPairKernelLanes() says so)
  // The entries whose history may be non-zero, ascending, where known
  // (else the pass reads every entry's history); the pass writes its own
  // contacts, ascending, to next_open_histories.
  const std::vector<std::uint32_t>* open_histories = nullptr;
  bool open_histories_known = false;
  std::vector<std::uint32_t>* next_open_histories = nullptr;
};

// The pass's running maxima and counts (as in Simulation::ForceSink).
struct PairKernelTotals {
  double max_overlap_ratio = 0.0;
  std::int64_t max_overlap_particle = -1;
  std::int64_t sliding = 0;
};

// True where this build has the kernel and the CPU runs AVX2.
bool VectorPairKernelAvailable();
// The most lanes this CPU runs the kernel with: 8 with AVX-512 (F and DQ),
// 4 with AVX2, 0 without.
int WidestPairKernelLanes();

// Rows [row_begin, row_end) of the list; call only when available.
void ComputePairForcesVector(const PairKernelInput& in, std::size_t row_begin,
                             std::size_t row_end, PairKernelTotals& totals);

// Dry wall contacts with the same lanes: the wall loop finds the particles
// touching one wall (the geometry stays scalar), a batch at a time, and
// the kernel runs Hertz-Mindlin on them and adds the results in the batch's
// order, as the scalar wall loop does.
struct WallContactBatch {
  static constexpr std::size_t kCapacity = 64;
  static constexpr std::size_t kRoom = kCapacity + 8;  // idle lanes of a last block
  alignas(64) std::uint32_t particle[kRoom];
  // The contact's unit normal (wall to sphere), overlap and wall velocity.
  alignas(64) double nx[kRoom], ny[kRoom], nz[kRoom], overlap[kRoom];
  alignas(64) double vx[kRoom], vy[kRoom], vz[kRoom];
  std::size_t count = 0;
  // Each contact's results, where WallKernelInput::keep_results asks (a
  // split scene keeps every contact's terms for the ranks' sums in order).
  double fx[kCapacity], fy[kCapacity], fz[kCapacity], normal_force[kCapacity],
      stiffness[kCapacity];
};

struct WallKernelInput : KernelParticles {
  const HertzMindlinParams* params = nullptr;  // this wall's, by particle material
  std::size_t material_count = 0;
  Vec3* history = nullptr;  // this wall's, per particle
  Vec3* force = nullptr;
  Vec3* torque = nullptr;
  double time_step = 0.0;
  bool rotation = true;
  int lanes = 4;
  bool keep_results = false;  // each contact's force, normal force and stiffness to the batch
};

// A wall's sums over its contacts and the pass's running maxima, in the
// scalar wall loop's order.
struct WallKernelTotals {
  Vec3 load;
  double normal_load = 0.0;
  double stiffness = 0.0;
  int contacts = 0;
  std::int64_t sliding = 0;
  double max_overlap_ratio = 0.0;
  std::int64_t max_overlap_particle = -1;
};

// The batch's contacts, then batch.count = 0; call only when available.
void ComputeWallContactsVector(const WallKernelInput& in, WallContactBatch& batch,
                               WallKernelTotals& totals);

}  // namespace gyrocomp::core
