// The pair lubrication law for kLanes pairs at a time: lubrication_law.inc
// (the law written once) in this width's lanes (lane_arithmetic.inc).
// Included by pair_lanes.inc for its width and by twin_lanes.inc for twice
// it, after lane_vectors.inc, lane_arithmetic.inc and the includer's
// BlockRows (which broadcasts each row's particle to its lanes). No include
// guard: included once per width.

#include "gyrocomp/core/lubrication_law.inc"

// Lubrication for the chunk's pairs h .. h + kLanes - 1: partners j, rows
// `row` (one per entry), each row's block holding lanes[b] real pairs (the
// other lanes repeat its first and are zeroed, so that the row's partial
// sums can add all of them). The results go to `out` at h.
GYROCOMP_LANES void ComputeFluidBlock(const PairKernelInput& in, const std::uint32_t* row,
                                      const int* lanes, const std::uint32_t* j, FluidResults& out,
                                      std::size_t h) {
  using A = LaneArithmetic;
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
  const D ai = Add(g.ri, half_gap);
  const D aj = Add(g.rj, half_gap);
  V3 vj, wj;
  GatherDampers(in.damper, j, vj, wj);
  const V3 rel = lubrication_law::SurfaceVelocity<A>(Sub(r.v, vj), r.w, wj, ai, aj, g.n);
  // Beyond h_max the force is zero (and still added, as the scalar loop
  // does); so are the idle lanes.
  const auto f = lubrication_law::PairForce<A>(g.n, gap, rel, g.r_star, r.real, lub);
  const V3 torque = lubrication_law::FusedCross<A>(f.tangential, g.n);
  Store(out.force, h, f.force);
  Store(out.torque_i, h, Mul(torque, ai));
  Store(out.torque_j, h, Mul(torque, aj));
}
