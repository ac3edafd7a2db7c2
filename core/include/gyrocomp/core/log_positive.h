// A natural logarithm made of plain arithmetic, so that the vector pair
// loops can compute it four or eight lanes at a time with the same
// operations and get the same bits as the scalar loop (a call to libm's log
// from vector code costs more than the rest of a lubrication pair).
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
inline constexpr double kSqrt2 = 1.4142135623730951;
// ln 2 split so that e * kLn2High is exact for every exponent e.
inline constexpr double kLn2High = 6.93147180369123816490e-01;
inline constexpr double kLn2Low = 1.90821492927058770002e-10;
// ln m = 2 s (1 + s^2/3 + s^4/5 + ...), s = (m - 1) / (m + 1), |s| < 0.172.
inline constexpr int kTerms = 10;
inline constexpr double kSeries[kTerms] = {1.0,        1.0 / 3.0,  1.0 / 5.0,  1.0 / 7.0,
                                           1.0 / 9.0,  1.0 / 11.0, 1.0 / 13.0, 1.0 / 15.0,
                                           1.0 / 17.0, 1.0 / 19.0};

// The series' polynomial in z = s^2 by Estrin's scheme: pairs of terms,
// then powers z^2, z^4, z^8, so that the longest chain of dependent
// operations is eight multiplications and additions deep instead of
// Horner's eighteen (in the lubrication blocks that chain sets the pace).
// Each a * b + c is one fused operation (std::fma): one rounding instead
// of two, and one instruction in the vector loops, which do these
// operations in this order.
inline double SeriesPolynomial(double z) {
  static_assert(kTerms == 10, "the scheme below is written out for ten terms");
  const double z2 = z * z;
  const double z4 = z2 * z2;
  const double z8 = z4 * z4;
  const double p01 = std::fma(kSeries[1], z, kSeries[0]);
  const double p23 = std::fma(kSeries[3], z, kSeries[2]);
  const double p45 = std::fma(kSeries[5], z, kSeries[4]);
  const double p67 = std::fma(kSeries[7], z, kSeries[6]);
  const double p89 = std::fma(kSeries[9], z, kSeries[8]);
  // The small terms first and 1 + z/3 last, so that only one addition
  // rounds at the sum's size (as Horner's last step does).
  const double high = std::fma(std::fma(p67, z2, p45), z4, p89 * z8);
  return p01 + std::fma(p23, z2, high);
}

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

// ln(a / b) without forming a / b: a = 2^ea ma and b = 2^eb mb, ma and mb in
// [1, 2), one of them doubled so that ma / mb lies in [sqrt(1/2), sqrt(2)],
// then s = (ma - mb) / (ma + mb) and ln(a / b) = (ea - eb) ln 2 + the series
// in s. One division where ln(a / b) through the quotient takes two, in a
// chain of dependent operations that sets the lubrication blocks' pace; and
// the quotient's rounding is not in the result. Within 4 ulp (tested);
// where a or b is not a positive normal number it is std::log(a / b).
inline double LogRatio(double a, double b) {
  using namespace log_positive;
  if (!IsPositiveNormal(a) || !IsPositiveNormal(b)) return std::log(a / b);
  double ma, ea, mb, eb;
  SplitExponent(a, ma, ea);
  SplitExponent(b, mb, eb);
  double e = ea - eb;
  if (ma > kSqrt2 * mb) {
    mb = mb * 2.0;
    e = e + 1.0;
  } else if (mb > kSqrt2 * ma) {
    ma = ma * 2.0;
    e = e - 1.0;
  }
  const double s = (ma - mb) / (ma + mb);
  const double z = s * s;
  const double p = SeriesPolynomial(z);
  // e * kLn2High is exact, so fusing it changes nothing but the count.
  return std::fma(e, kLn2High, std::fma(2.0 * s, p, e * kLn2Low));
}

// ln x, as LogRatio(x, 1) (the same bits as x's own series would give:
// halving m and doubling 1 give the same s).
inline double LogPositive(double x) { return LogRatio(x, 1.0); }

}  // namespace gyrocomp::core
