// The lubrication law in single precision (lubrication_single.h,
// LubricationPairForceSingle) for two of the base width's blocks at a time,
// the namespace `single`'s float lanes: the differences formed in twin's
// double lanes, rounded, the law in float, the results widened and stored
// as the double blocks store theirs. The includer defines the float lane
// type F, its mask FM and their primitives (Add Sub Mul Div Fma Fms Fnma
// MulKeep FmaKeep Sqrt Max Negate Set Zero CmpGT CmpNGE And Pick
// SplitExponent), Narrow (twin's doubles to floats), Widen (back) and
// RealLanes (the lanes that hold a pair). No include guard: included once
// per instruction set.

struct V3 {
  F x, y, z;
};
GYROCOMP_LANES V3 Narrow(const twin::V3& v) { return {Narrow(v.x), Narrow(v.y), Narrow(v.z)}; }
GYROCOMP_LANES twin::V3 Widen(const V3& v) { return {Widen(v.x), Widen(v.y), Widen(v.z)}; }
GYROCOMP_LANES V3 Mul(const V3& a, F s) { return {Mul(a.x, s), Mul(a.y, s), Mul(a.z, s)}; }
GYROCOMP_LANES V3 Sub(const V3& a, const V3& b) {
  return {Sub(a.x, b.x), Sub(a.y, b.y), Sub(a.z, b.z)};
}
GYROCOMP_LANES V3 FusedMulAdd(const V3& a, F b, const V3& c) {
  return {Fma(a.x, b, c.x), Fma(a.y, b, c.y), Fma(a.z, b, c.z)};
}
GYROCOMP_LANES F FusedDot(const V3& a, const V3& b) {
  return Fma(a.z, b.z, Fma(a.y, b.y, Mul(a.x, b.x)));
}
GYROCOMP_LANES V3 FusedCross(const V3& a, const V3& b) {
  return {Fms(a.y, b.z, Mul(a.z, b.y)), Fms(a.z, b.x, Mul(a.x, b.z)),
          Fms(a.x, b.y, Mul(a.y, b.x))};
}

// lubrication_single.h's SeriesPolynomial and LogRatioSingle in float lanes.
GYROCOMP_LANES F SeriesPolynomial(F z) {
  using namespace log_single;
  const F z2 = Mul(z, z);
  const F z4 = Mul(z2, z2);
  const F p01 = Fma(Set(kSeries[1]), z, Set(kSeries[0]));
  const F p23 = Fma(Set(kSeries[3]), z, Set(kSeries[2]));
  return Add(p01, Fma(p23, z2, Mul(Set(kSeries[4]), z4)));
}
GYROCOMP_LANES F LogRatio(F a, F b) {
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
  const F p = SeriesPolynomial(Mul(s, s));
  return Fma(e, Set(kLn2High), Fma(Mul(Set(2.0f), s), p, Mul(e, Set(kLn2Low))));
}

// The chunk's pairs h .. h + 2 kHalf - 1 (twin's ComputeFluidBlock's
// arguments and results).
GYROCOMP_LANES void ComputeFluidBlock(const PairKernelInput& in, const std::uint32_t* row,
                                      const int* lanes, const std::uint32_t* j, FluidResults& out,
                                      std::size_t h) {
  twin::BlockRow r;
  twin::BlockRows(in, row, lanes, r);
  twin::V3 xj, vj, wj;
  twin::D rj_wide;
  twin::GatherSites(in.site, j, xj, rj_wide);
  twin::GatherDampers(in.damper, j, vj, wj);
  const V3 d = Narrow(twin::Sub(r.x, xj));
  const V3 dv = Narrow(twin::Sub(r.v, vj));
  const V3 w_i = Narrow(r.w), w_j = Narrow(wj);
  const F ri = Narrow(r.radius), rj = Narrow(rj_wide);

  const F rsum = Add(ri, rj);
  const F dist = Sqrt(Add(Add(Mul(d.x, d.x), Mul(d.y, d.y)), Mul(d.z, d.z)));
  const V3 n = Mul(d, Div(Set(1.0f), dist));
  const F gap = Negate(Sub(rsum, dist));
  const F r_star = Div(Mul(ri, rj), rsum);
  const LubricationParams& lub = in.lubrication;
  const FM active = And(CmpNGE(gap, Set(static_cast<float>(lub.cutoff_max))), RealLanes(lanes));
  const F h_eff = Max(gap, Set(static_cast<float>(lub.cutoff_min)));
  const F half_gap = Mul(Set(0.5f), h_eff);
  const F ai = Add(ri, half_gap);
  const F aj = Add(rj, half_gap);
  const V3 rel = Sub(dv, FusedCross(FusedMulAdd(w_i, ai, Mul(w_j, aj)), n));

  const float six_pi_eta = static_cast<float>(6.0 * std::numbers::pi * lub.viscosity);
  const F minus_six_pi_eta_r = Mul(Set(-six_pi_eta), r_star);
  const F dh_dt = FusedDot(rel, n);
  const F squeeze = Div(Mul(Mul(minus_six_pi_eta_r, r_star), dh_dt), h_eff);
  F bracket = Fma(Set(8.0f / 15.0f), LogRatio(r_star, h_eff), Set(0.9588f));
  bracket = Max(Zero(), bracket);  // zero where bracket < 0, as the scalar test
  const F coefficient = Mul(minus_six_pi_eta_r, bracket);
  const V3 tangential = {MulKeep(Fnma(n.x, dh_dt, rel.x), coefficient, active),
                         MulKeep(Fnma(n.y, dh_dt, rel.y), coefficient, active),
                         MulKeep(Fnma(n.z, dh_dt, rel.z), coefficient, active)};
  const V3 force = {FmaKeep(n.x, squeeze, tangential.x, active),
                    FmaKeep(n.y, squeeze, tangential.y, active),
                    FmaKeep(n.z, squeeze, tangential.z, active)};
  const V3 torque = FusedCross(tangential, n);
  twin::Store(out.force, h, Widen(force));
  twin::Store(out.torque_i, h, Widen(Mul(torque, ai)));
  twin::Store(out.torque_j, h, Widen(Mul(torque, aj)));
}
