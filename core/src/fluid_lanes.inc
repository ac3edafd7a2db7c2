// The lubrication law (lubrication.h, LubricationPairForce) for kLanes
// pairs at a time, with the log of log_positive.h. Included by
// pair_lanes.inc for its width and by twin_lanes.inc for twice it, after
// lane_vectors.inc and the includer's BlockRows (which broadcasts each
// row's particle to its lanes). No include guard: included once per width.

// log_positive.h's SeriesPolynomial in kLanes lanes, its operations in its order.
GYROCOMP_LANES D SeriesPolynomial(D z) {
  using namespace log_positive;
  const D z2 = Mul(z, z);
  const D z4 = Mul(z2, z2);
  const D z8 = Mul(z4, z4);
  const D p01 = Fma(Set(kSeries[1]), z, Set(kSeries[0]));
  const D p23 = Fma(Set(kSeries[3]), z, Set(kSeries[2]));
  const D p45 = Fma(Set(kSeries[5]), z, Set(kSeries[4]));
  const D p67 = Fma(Set(kSeries[7]), z, Set(kSeries[6]));
  const D p89 = Fma(Set(kSeries[9]), z, Set(kSeries[8]));
  const D high = Fma(Fma(p67, z2, p45), z4, Mul(p89, z8));
  return Add(p01, Fma(p23, z2, high));
}

// LogRatio (log_positive.h) in kLanes lanes, for lanes in its fast range
// (a and b positive normal numbers, as R* and h_eff always are).
GYROCOMP_LANES D LogRatio(D a, D b) {
  using namespace log_positive;
  D ma, ea, mb, eb;
  SplitExponent(a, ma, ea);
  SplitExponent(b, mb, eb);
  D e = Sub(ea, eb);
  const D sqrt2 = Set(kSqrt2);
  const M above = CmpGT(ma, Mul(sqrt2, mb));
  const M below = CmpGT(mb, Mul(sqrt2, ma));  // never with above
  mb = Pick(mb, Mul(mb, Set(2.0)), above);
  e = Pick(e, Add(e, Set(1.0)), above);
  ma = Pick(ma, Mul(ma, Set(2.0)), below);
  e = Pick(e, Sub(e, Set(1.0)), below);
  const D s = Div(Sub(ma, mb), Add(ma, mb));
  const D p = SeriesPolynomial(Mul(s, s));
  return Fma(e, Set(kLn2High), Fma(Mul(Set(2.0), s), p, Mul(e, Set(kLn2Low))));
}


// Lubrication for the chunk's pairs h .. h + kLanes - 1: partners j, rows
// `row` (one per entry), each row's block holding lanes[b] real pairs (the
// other lanes repeat its first and are zeroed, so that the row's partial
// sums can add all of them). The results go to `out` at h.
GYROCOMP_LANES void ComputeFluidBlock(const PairKernelInput& in, const std::uint32_t* row,
                                      const int* lanes, const std::uint32_t* j, FluidResults& out,
                                      std::size_t h) {
  BlockRow r;
  BlockRows(in, row, lanes, r);
  V3 xj;
  D rj;
  GatherSites(in.site, j, xj, rj);
  const Geometry g = PairGeometry(r.x, xj, r.radius, rj);
  const LubricationParams& lub = in.lubrication;
  const D gap = Negate(g.overlap);
  const D h_min = Set(lub.cutoff_min);
  const D h_eff = Max(gap, h_min);  // EffectiveGap's test, one instruction
  const D half_gap = Mul(Set(0.5), h_eff);
  const D ai = Add(g.ri, half_gap);
  const D aj = Add(g.rj, half_gap);
  V3 vj, wj;
  GatherDampers(in.damper, j, vj, wj);
  // lubrication.h's LubricationSurfaceVelocity.
  const V3 rel = Sub(Sub(r.v, vj), FusedCross(FusedMulAdd(r.w, ai, Mul(wj, aj)), g.n));
  // Beyond h_max the force is zero (and still added, as the scalar loop
  // does); so are the idle lanes.
  const M active = And(CmpNGE(gap, Set(lub.cutoff_max)), r.real);

  const double six_pi_eta = 6.0 * std::numbers::pi * lub.viscosity;
  const D minus_six_pi_eta_r = Mul(Set(-six_pi_eta), g.r_star);
  const D dh_dt = FusedDot(rel, g.n);
  const D squeeze = Div(Mul(Mul(minus_six_pi_eta_r, g.r_star), dh_dt), h_eff);

  const D zero = Zero();
  D bracket = Fma(Set(kEightFifteenths), LogRatio(g.r_star, h_eff), Set(0.9588));
  bracket = Max(zero, bracket);  // zero where bracket < 0, as the scalar test
  const V3 vt = {Fnma(g.n.x, dh_dt, rel.x), Fnma(g.n.y, dh_dt, rel.y), Fnma(g.n.z, dh_dt, rel.z)};
  const D coefficient = Mul(minus_six_pi_eta_r, bracket);
  const V3 tangential = {MulKeep(vt.x, coefficient, active), MulKeep(vt.y, coefficient, active),
                         MulKeep(vt.z, coefficient, active)};
  const V3 force = {FmaKeep(g.n.x, squeeze, tangential.x, active),
                    FmaKeep(g.n.y, squeeze, tangential.y, active),
                    FmaKeep(g.n.z, squeeze, tangential.z, active)};
  const V3 torque = FusedCross(tangential, g.n);
  Store(out.force, h, force);
  Store(out.torque_i, h, Mul(torque, ai));
  Store(out.torque_j, h, Mul(torque, aj));
}
