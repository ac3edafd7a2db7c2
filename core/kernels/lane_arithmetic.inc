// The lanes' arithmetic: log_positive.h's log written out in lanes, and
// LaneArithmetic, the operations the laws written once over their number
// type ask for, in this width's primitives. Included by pair_lanes.inc and
// twin_lanes.inc after lane_vectors.inc. No include guard: included once
// per width.

// log_positive.h's SeriesPolynomial in kLanes lanes, its operations in its order.
GYROCOMP_LANES D LaneSeriesPolynomial(D z) {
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
GYROCOMP_LANES D LaneLogRatio(D a, D b) {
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
  const D p = LaneSeriesPolynomial(Mul(s, s));
  return Fma(e, Set(kLn2High), Fma(Mul(Set(2.0), s), p, Mul(e, Set(kLn2Low))));
}


// The lanes' arithmetic for the laws written once (lubrication_law.inc,
// hertz_mindlin_law.inc, which list the operations).
struct LaneArithmetic {
  using N = D;
  using Mask = M;
  GYROCOMP_LANES static D Constant(double a) { return Set(a); }
  GYROCOMP_LANES static D Plus(D a, D b) { return Add(a, b); }
  GYROCOMP_LANES static D Minus(D a, D b) { return Sub(a, b); }
  GYROCOMP_LANES static D Times(D a, D b) { return Mul(a, b); }
  GYROCOMP_LANES static D Over(D a, D b) { return Div(a, b); }
  GYROCOMP_LANES static D FusedMultiplyAdd(D a, D b, D c) { return Fma(a, b, c); }
  GYROCOMP_LANES static D FusedMultiplySubtract(D a, D b, D c) { return Fms(a, b, c); }
  GYROCOMP_LANES static D FusedNegatedMultiplyAdd(D a, D b, D c) { return Fnma(a, b, c); }
  GYROCOMP_LANES static D Larger(D a, D b) { return Max(a, b); }
  GYROCOMP_LANES static M NotAtLeast(D a, D b) { return CmpNGE(a, b); }
  GYROCOMP_LANES static M Both(M a, M b) { return And(a, b); }
  GYROCOMP_LANES static D TimesWhere(D a, D b, M m) { return MulKeep(a, b, m); }
  GYROCOMP_LANES static D FusedMultiplyAddWhere(D a, D b, D c, M m) { return FmaKeep(a, b, c, m); }
  GYROCOMP_LANES static D LogRatio(D a, D b) { return LaneLogRatio(a, b); }
  GYROCOMP_LANES static D SquareRoot(D a) { return Sqrt(a); }
  GYROCOMP_LANES static D Negated(D a) { return Negate(a); }
  GYROCOMP_LANES static D Select(D a, D b, M m) { return Pick(a, b, m); }
  GYROCOMP_LANES static M Less(D a, D b) { return CmpLT(a, b); }
  GYROCOMP_LANES static M Greater(D a, D b) { return CmpGT(a, b); }
  GYROCOMP_LANES static M LessEqual(D a, D b) { return CmpLE(a, b); }
  GYROCOMP_LANES static M Unless(M a, M b) { return AndNot(a, b); }
  GYROCOMP_LANES static bool Any(M m) { return Bits(m) != 0; }
  GYROCOMP_LANES static bool All(M m) { return Bits(m) == (1 << kLanes) - 1; }
};

