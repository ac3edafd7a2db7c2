// The lanes' arithmetic: LaneArithmetic, the operations that the laws and
// the log written once over their number type ask for (lubrication_law.inc,
// hertz_mindlin_law.inc and log_ratio_law.inc list them), in this width's
// primitives. Included by pair_lanes.inc and twin_lanes.inc after
// lane_vectors.inc. No include guard: included once per width.

#include "gyrocomp/core/log_ratio_law.inc"

struct LaneArithmetic {
  using N = D;
  using Mask = M;
  using Scalar = double;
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
  GYROCOMP_LANES static void Decompose(D x, D& m, D& e) { SplitExponent(x, m, e); }
  // For lanes in the log's fast range (R* and h_eff always are).
  GYROCOMP_LANES static D LogRatio(D a, D b) { return log_ratio::Of<LaneArithmetic>(a, b); }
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
