// The lubrication law in single precision (lubrication_single.h,
// LubricationPairForceSingle) for two of the base width's blocks at a time,
// the namespace `single`'s float lanes: the differences formed in twin's
// double lanes, rounded, the law (lubrication_law.inc) in float, the
// results widened and stored as the double blocks store theirs. The includer defines the float lane
// type F, its mask FM and their primitives (Add Sub Mul Div Fma Fms Fnma
// MulKeep FmaKeep Sqrt Max Negate Set Zero CmpGT CmpNGE And Pick
// SplitExponent), Narrow (twin's doubles to floats), Widen (back) and
// RealLanes (the lanes that hold a pair). No include guard: included once
// per instruction set.

using V3 = Triple<F>;
GYROCOMP_LANES V3 Narrow(const twin::V3& v) { return {Narrow(v.x), Narrow(v.y), Narrow(v.z)}; }
GYROCOMP_LANES twin::V3 Widen(const V3& v) { return {Widen(v.x), Widen(v.y), Widen(v.z)}; }

#include "gyrocomp/core/log_ratio_law.inc"

// The float lanes' arithmetic for lubrication_law.inc and log_ratio_law.inc.
struct LaneArithmetic {
  using N = F;
  using Mask = FM;
  using Scalar = float;
  GYROCOMP_LANES static F Constant(double a) { return Set(static_cast<float>(a)); }
  GYROCOMP_LANES static F Plus(F a, F b) { return Add(a, b); }
  GYROCOMP_LANES static F Minus(F a, F b) { return Sub(a, b); }
  GYROCOMP_LANES static F Times(F a, F b) { return Mul(a, b); }
  GYROCOMP_LANES static F Over(F a, F b) { return Div(a, b); }
  GYROCOMP_LANES static F FusedMultiplyAdd(F a, F b, F c) { return Fma(a, b, c); }
  GYROCOMP_LANES static F FusedMultiplySubtract(F a, F b, F c) { return Fms(a, b, c); }
  GYROCOMP_LANES static F FusedNegatedMultiplyAdd(F a, F b, F c) { return Fnma(a, b, c); }
  GYROCOMP_LANES static F Larger(F a, F b) { return Max(a, b); }
  GYROCOMP_LANES static FM NotAtLeast(F a, F b) { return CmpNGE(a, b); }
  GYROCOMP_LANES static FM Both(FM a, FM b) { return And(a, b); }
  GYROCOMP_LANES static F TimesWhere(F a, F b, FM m) { return MulKeep(a, b, m); }
  GYROCOMP_LANES static F FusedMultiplyAddWhere(F a, F b, F c, FM m) { return FmaKeep(a, b, c, m); }
  GYROCOMP_LANES static FM Greater(F a, F b) { return CmpGT(a, b); }
  GYROCOMP_LANES static F Select(F a, F b, FM m) { return Pick(a, b, m); }
  GYROCOMP_LANES static void Decompose(F x, F& m, F& e) { SplitExponent(x, m, e); }
  GYROCOMP_LANES static F LogRatio(F a, F b) { return log_ratio::Of<LaneArithmetic>(a, b); }
};

#include "gyrocomp/core/lubrication_law.inc"

// The chunk's pairs h .. h + 2 kHalf - 1, in one pass (the arguments and
// results of fluid_lanes.inc's loops, at twin's width):
// lubrication_single.h's LubricationPairForceSingle.
GYROCOMP_LANES void ComputeFluidBlock(const PairKernelInput& in, const std::uint32_t* row,
                                      const int* lanes, const std::uint32_t* j, FluidResults& out,
                                      std::size_t h) {
  using A = LaneArithmetic;
  twin::BlockRow r;
  twin::BlockRows(in, row, lanes, r);
  twin::V3 xj, vj, wj;
  twin::D rj_wide;
  twin::GatherSites(in.site, j, xj, rj_wide);
  twin::GatherDampers(in.damper, j, vj, wj);
  const V3 d = Narrow(twin::Sub(r.x, xj));
  const F ri = Narrow(r.radius), rj = Narrow(rj_wide);

  const F rsum = Add(ri, rj);
  const F dist = Sqrt(Add(Add(Mul(d.x, d.x), Mul(d.y, d.y)), Mul(d.z, d.z)));
  const F inv_dist = Div(Set(1.0f), dist);
  const V3 n = {Mul(d.x, inv_dist), Mul(d.y, inv_dist), Mul(d.z, inv_dist)};
  const F gap = Negate(Sub(rsum, dist));
  const F r_star = Div(Mul(ri, rj), rsum);
  const LubricationParams& lub = in.lubrication;
  const F h_eff = A::Larger(gap, A::Constant(lub.cutoff_min));
  const F half_gap = Mul(Set(0.5f), h_eff);
  const F ai = Add(ri, half_gap);
  const F aj = Add(rj, half_gap);
  const V3 rel = lubrication_law::SurfaceVelocity<A>(Narrow(twin::Sub(r.v, vj)), Narrow(r.w),
                                                     Narrow(wj), ai, aj, n);
  const auto f = lubrication_law::PairForce<A>(n, gap, rel, r_star, RealLanes(lanes), lub);
  const V3 t = lubrication_law::FusedCross<A>(f.tangential, n);
  twin::Store(out.force, h, Widen(f.force));
  twin::Store(out.torque_i, h, Widen(V3{Mul(t.x, ai), Mul(t.y, ai), Mul(t.z, ai)}));
  twin::Store(out.torque_j, h, Widen(V3{Mul(t.x, aj), Mul(t.y, aj), Mul(t.z, aj)}));
}
