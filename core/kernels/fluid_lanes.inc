// The pair lubrication law for kLanes pairs at a time: lubrication_law.inc
// (the law written once) in this width's lanes (lane_arithmetic.inc).
// Included by pair_lanes.inc for its width and by twin_lanes.inc for twice
// it, after lane_vectors.inc, lane_arithmetic.inc and the includer's
// BlockRows (which broadcasts each row's particle to its lanes). No include
// guard: included once per width.

#include "gyrocomp/core/lubrication_law.inc"

// Lubrication for a chunk's blocks in three loops over them, each block's
// pairs h .. h + kLanes - 1: partners j, rows `row` (one per entry), each
// row's block holding lanes[b] real pairs (the other lanes repeat its
// first and are zeroed, so that the row's partial sums can add all of
// them). One block's whole chain of dependent operations (a root, three
// divisions, the log) is long; three loops, each with a part of it, ran
// the wet step 2-3% faster than one loop with all of it (N = 5000,
// bench/RESULTS.md), as the CPU overlaps more blocks of a short loop. Each
// lane does the same operations in the same order as the scalar loop: the
// same bits.
//
// First the geometry: the normals, gaps, R* and lever arms, to `out` at h.
GYROCOMP_LANES void ComputeFluidGeometry(const PairKernelInput& in, const std::uint32_t* row,
                                         const int* lanes, const std::uint32_t* j,
                                         FluidGeometry& out, std::size_t h) {
  BlockRow r;
  BlockRows(in, row, lanes, r);
  V3 xj;
  D rj;
  GatherSites(in.site, j, xj, rj);
  const Geometry g = PairGeometry(r.x, xj, r.radius, rj);
  const LubricationParams& lub = in.lubrication;
  const D gap = Negate(g.overlap);
  const D h_eff = Max(gap, Set(lub.cutoff_min));  // EffectiveGap's test, one instruction
  const D half_gap = Mul(Set(0.5), h_eff);
  Store(out.n, h, g.n);
  Store(out.gap + h, gap);
  Store(out.r_star + h, g.r_star);
  Store(out.ai + h, Add(g.ri, half_gap));
  Store(out.aj + h, Add(g.rj, half_gap));
}

// Then the law's bracket (its log) from the gaps and R*.
GYROCOMP_LANES void ComputeFluidBracket(const PairKernelInput& in, FluidGeometry& g,
                                        std::size_t h) {
  using A = LaneArithmetic;
  Store(g.bracket + h,
        lubrication_law::Bracket<A>(Load(g.gap + h), Load(g.r_star + h), in.lubrication));
}

// Then the forces, to `out` at h: beyond h_max they are zero (and still
// added, as the scalar loop does); so are the idle lanes'.
GYROCOMP_LANES void ComputeFluidForces(const PairKernelInput& in, const std::uint32_t* row,
                                       const int* lanes, const std::uint32_t* j,
                                       const FluidGeometry& geometry, FluidResults& out,
                                       std::size_t h) {
  using A = LaneArithmetic;
  BlockRow r;
  BlockRows(in, row, lanes, r);
  V3 vj, wj;
  GatherDampers(in.damper, j, vj, wj);
  const V3 n = {Load(geometry.n[0] + h), Load(geometry.n[1] + h), Load(geometry.n[2] + h)};
  const D ai = Load(geometry.ai + h);
  const D aj = Load(geometry.aj + h);
  const V3 rel = lubrication_law::SurfaceVelocity<A>(Sub(r.v, vj), r.w, wj, ai, aj, n);
  const auto f = lubrication_law::PairForceWithBracket<A>(
      n, Load(geometry.gap + h), rel, Load(geometry.r_star + h), Load(geometry.bracket + h),
      r.real, in.lubrication);
  const V3 torque = lubrication_law::FusedCross<A>(f.tangential, n);
  Store(out.force, h, f.force);
  Store(out.torque_i, h, Mul(torque, ai));
  Store(out.torque_j, h, Mul(torque, aj));
}
