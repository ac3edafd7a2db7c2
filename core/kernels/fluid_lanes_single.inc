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

// lubrication_single.h's SeriesPolynomial and LogRatioSingle in float lanes.
GYROCOMP_LANES F LaneSeriesPolynomial(F z) {
  using namespace log_single;
  const F z2 = Mul(z, z);
  const F z4 = Mul(z2, z2);
  const F p01 = Fma(Set(kSeries[1]), z, Set(kSeries[0]));
  const F p23 = Fma(Set(kSeries[3]), z, Set(kSeries[2]));
  return Add(p01, Fma(p23, z2, Mul(Set(kSeries[4]), z4)));
}
GYROCOMP_LANES F LaneLogRatio(F a, F b) {
  using namespace log_single;
  F ma, ea, mb, eb;
  SplitExponent(a, ma, ea);
  SplitExponent(b, mb, eb);
  F e = Sub(ea, eb);
  const F sqrt2 = Set(kSqrt2);
  const FM above = CmpGT(ma, Mul(sqrt2, mb));
  const FM below = CmpGT(mb, Mul(sqrt2, ma));  // never with above
  mb = Pick(mb, Mul(mb, Set(2.0f)), above);
  e = Pick(e, Add(e, Set(1.0f)), above);
  ma = Pick(ma, Mul(ma, Set(2.0f)), below);
  e = Pick(e, Sub(e, Set(1.0f)), below);
  const F s = Div(Sub(ma, mb), Add(ma, mb));
  const F p = LaneSeriesPolynomial(Mul(s, s));
  return Fma(e, Set(kLn2High), Fma(Mul(Set(2.0f), s), p, Mul(e, Set(kLn2Low))));
}

// The float lanes' arithmetic for lubrication_law.inc.
struct LaneArithmetic {
  using N = F;
  using Mask = FM;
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
  GYROCOMP_LANES static F LogRatio(F a, F b) { return LaneLogRatio(a, b); }
};

#include "gyrocomp/core/lubrication_law.inc"

// The chunk's pairs h .. h + 2 kHalf - 1 (twin's ComputeFluidBlock's
// arguments and results): lubrication_single.h's LubricationPairForceSingle.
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
