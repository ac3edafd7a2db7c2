// The scalar loops' arithmetic for the laws written once over their number
// type (lubrication_law.inc, hertz_mindlin_law.inc): T is double, or float
// for the single-precision lubrication knob, with its LogRatio. Each
// operation rounds once (std::fma for the fused ones); masks are bools and
// selections are plain conditionals.
#pragma once

#include <cmath>

#include "gyrocomp/core/log_positive.h"
#include "gyrocomp/core/triple.h"
#include "gyrocomp/core/vec3.h"

namespace gyrocomp::core {

template <class T, T (*kLogRatio)(T, T)>
struct ScalarArithmetic : ScalarLogArithmetic<T> {  // the log's operations, and these
  static T SquareRoot(T a) { return std::sqrt(a); }
  static T Negated(T a) { return -a; }
  static T FusedMultiplySubtract(T a, T b, T c) { return std::fma(a, b, -c); }
  static T FusedNegatedMultiplyAdd(T a, T b, T c) { return std::fma(-a, b, c); }
  static T Larger(T a, T b) { return a > b ? a : b; }
  static bool Less(T a, T b) { return a < b; }
  static bool LessEqual(T a, T b) { return a <= b; }
  static bool NotAtLeast(T a, T b) { return !(a >= b); }
  static bool Both(bool a, bool b) { return a && b; }
  static bool Unless(bool a, bool b) { return !a && b; }
  static bool Any(bool m) { return m; }
  static bool All(bool m) { return m; }
  static T TimesWhere(T a, T b, bool m) { return m ? a * b : T(0); }
  static T FusedMultiplyAddWhere(T a, T b, T c, bool m) { return m ? std::fma(a, b, c) : T(0); }
  static T LogRatio(T a, T b) { return kLogRatio(a, b); }
};
using DoubleArithmetic = ScalarArithmetic<double, &LogRatio>;

inline Triple<double> ToTriple(const Vec3& v) { return {v.x, v.y, v.z}; }
inline Vec3 ToVec3(const Triple<double>& v) { return {v.x, v.y, v.z}; }

}  // namespace gyrocomp::core
