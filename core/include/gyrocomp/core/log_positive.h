// A natural logarithm made of plain arithmetic, so that the vector pair
// loops can compute it four, eight or sixteen lanes at a time with the same
// operations and get the same bits as the scalar loops (a call to libm's
// log from vector code costs more than the rest of a lubrication pair).
// The algorithm is written once, log_ratio_law.inc; here are its constants
// for double and for float (the single-precision lubrication knob) and its
// scalar forms.
#pragma once

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>

namespace gyrocomp::core {

namespace log_positive {
inline constexpr std::uint64_t kMantissaBits = 0x000fffffffffffffULL;
inline constexpr std::uint64_t kExponentOfOne = 0x3ff0000000000000ULL;
inline constexpr std::uint64_t kTwoPow52Bits = 0x4330000000000000ULL;  // 2^52
inline constexpr double kTwoPow52PlusBias = 4503599627370496.0 + 1023.0;

inline bool IsPositiveNormal(double x) {
  return x >= std::numeric_limits<double>::min() && x <= std::numeric_limits<double>::max();
}
// x = 2^e m, m in [1, 2), for positive normal x.
inline void SplitExponent(double x, double& m, double& e) {
  const std::uint64_t bits = std::bit_cast<std::uint64_t>(x);
  m = std::bit_cast<double>((bits & kMantissaBits) | kExponentOfOne);
  e = std::bit_cast<double>((bits >> 52) | kTwoPow52Bits) - kTwoPow52PlusBias;
}
}  // namespace log_positive

namespace log_single {
inline constexpr std::uint32_t kMantissaBits = 0x007fffffu;
inline constexpr std::uint32_t kExponentOfOne = 0x3f800000u;
inline constexpr std::uint32_t kTwoPow23Bits = 0x4b000000u;  // 2^23
inline constexpr float kTwoPow23PlusBias = 8388608.0f + 127.0f;

// x = 2^e m, m in [1, 2), for positive normal x.
inline void SplitExponent(float x, float& m, float& e) {
  const std::uint32_t bits = std::bit_cast<std::uint32_t>(x);
  m = std::bit_cast<float>((bits & kMantissaBits) | kExponentOfOne);
  e = std::bit_cast<float>((bits >> 23) | kTwoPow23Bits) - kTwoPow23PlusBias;
}
}  // namespace log_single

// The log's constants by precision (log_ratio_law.inc).
template <class T>
struct LogConstants;

template <>
struct LogConstants<double> {
  static constexpr double kSqrt2 = 1.4142135623730951;
  // ln 2 split so that e * kLn2High is exact for every exponent e.
  static constexpr double kLn2High = 6.93147180369123816490e-01;
  static constexpr double kLn2Low = 1.90821492927058770002e-10;
  // ln m = 2 s (1 + s^2/3 + s^4/5 + ...), s = (m - 1) / (m + 1), |s| < 0.172.
  static constexpr int kTerms = 10;
  static constexpr double kSeries[kTerms] = {1.0,        1.0 / 3.0,  1.0 / 5.0,  1.0 / 7.0,
                                             1.0 / 9.0,  1.0 / 11.0, 1.0 / 13.0, 1.0 / 15.0,
                                             1.0 / 17.0, 1.0 / 19.0};
};

template <>
struct LogConstants<float> {
  static constexpr float kSqrt2 = 1.41421356f;
  // ln 2 split so that e * kLn2High is exact for |e| < 2^8 (its low 12 bits zero).
  static constexpr float kLn2High = 6.9313812256e-01f;
  static constexpr float kLn2Low = 9.0580006145e-06f;
  // z = s^2 < 0.0295: the next term, z^5/11, is below 2e-9 of the sum,
  // under float's rounding.
  static constexpr int kTerms = 5;
  static constexpr float kSeries[kTerms] = {1.0f, 1.0f / 3.0f, 1.0f / 5.0f, 1.0f / 7.0f,
                                            1.0f / 9.0f};
};

// The scalar operations the log needs (scalar_arithmetic.h has the laws' too).
template <class T>
struct ScalarLogArithmetic {
  using N = T;
  using Mask = bool;
  using Scalar = T;
  static T Constant(double a) { return static_cast<T>(a); }
  static T Plus(T a, T b) { return a + b; }
  static T Minus(T a, T b) { return a - b; }
  static T Times(T a, T b) { return a * b; }
  static T Over(T a, T b) { return a / b; }
  static T FusedMultiplyAdd(T a, T b, T c) { return std::fma(a, b, c); }
  static bool Greater(T a, T b) { return a > b; }
  static T Select(T a, T b, bool m) { return m ? b : a; }
  static void Decompose(T x, T& m, T& e) {
    if constexpr (sizeof(T) == sizeof(double)) {
      log_positive::SplitExponent(x, m, e);
    } else {
      log_single::SplitExponent(x, m, e);
    }
  }
};

#include "gyrocomp/core/log_ratio_law.inc"

// ln(a / b), within 4 ulp (tested); where a or b is not a positive normal
// number it is std::log(a / b).
inline double LogRatio(double a, double b) {
  if (!log_positive::IsPositiveNormal(a) || !log_positive::IsPositiveNormal(b)) {
    return std::log(a / b);
  }
  return log_ratio::Of<ScalarLogArithmetic<double>>(a, b);
}

// ln x, as LogRatio(x, 1) (the same bits as x's own series would give:
// halving m and doubling 1 give the same s).
inline double LogPositive(double x) { return LogRatio(x, 1.0); }

// ln(a / b) in float, for positive normal a and b (R* and h_eff >= h_min
// always are): the single-precision lubrication knob's.
inline float LogRatioSingle(float a, float b) {
  return log_ratio::Of<ScalarLogArithmetic<float>>(a, b);
}

}  // namespace gyrocomp::core
