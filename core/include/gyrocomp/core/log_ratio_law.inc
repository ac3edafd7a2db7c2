// ln(a / b) without forming a / b, written once over its arithmetic `A`
// (as the contact laws are): a = 2^ea ma and b = 2^eb mb, ma and mb in
// [1, 2), one of them doubled so that ma / mb lies in [sqrt(1/2), sqrt(2)],
// then s = (ma - mb) / (ma + mb) and ln(a / b) = (ea - eb) ln 2 + 2 s P(s^2),
// P the series 1 + z/3 + z^2/5 + ... One division where ln(a / b) through
// the quotient takes two, in a chain of dependent operations that sets the
// lubrication blocks' pace, and the quotient's rounding is not in the
// result. It serves the scalar loops in double and float (log_positive.h)
// and the vector loops' double and float lanes, which so get the same bits.
//
// A names its number type A::N, its mask A::Mask and its precision
// A::Scalar (double or float: log_positive.h's LogConstants), and Constant,
// Plus, Minus, Times, Over, FusedMultiplyAdd, Greater, Select(a, b, m) (b
// where m) and Decompose(x, m, e) (x = 2^e m, m in [1, 2), for positive
// normal x). Included inside the namespace of each number type's code, where
// it defines the namespace `log_ratio`. No include guard.

namespace log_ratio {

// P(z) by Estrin's scheme: pairs of terms, then powers z^2, z^4, z^8, so
// that the longest chain of dependent operations is eight multiplications
// and additions deep instead of Horner's eighteen. Each a * b + c is one
// fused operation: one rounding, and one instruction in the lanes. The small
// terms first and 1 + z/3 last, so that only one addition rounds at the
// sum's size (as Horner's last step does).
template <class A>
[[gnu::always_inline]] inline typename A::N Series(const typename A::N& z) {
  using N = typename A::N;
  using C = LogConstants<typename A::Scalar>;
  const N z2 = A::Times(z, z);
  const N z4 = A::Times(z2, z2);
  const N p01 = A::FusedMultiplyAdd(A::Constant(C::kSeries[1]), z, A::Constant(C::kSeries[0]));
  const N p23 = A::FusedMultiplyAdd(A::Constant(C::kSeries[3]), z, A::Constant(C::kSeries[2]));
  if constexpr (C::kTerms == 10) {
    const N z8 = A::Times(z4, z4);
    const N p45 = A::FusedMultiplyAdd(A::Constant(C::kSeries[5]), z, A::Constant(C::kSeries[4]));
    const N p67 = A::FusedMultiplyAdd(A::Constant(C::kSeries[7]), z, A::Constant(C::kSeries[6]));
    const N p89 = A::FusedMultiplyAdd(A::Constant(C::kSeries[9]), z, A::Constant(C::kSeries[8]));
    const N high =
        A::FusedMultiplyAdd(A::FusedMultiplyAdd(p67, z2, p45), z4, A::Times(p89, z8));
    return A::Plus(p01, A::FusedMultiplyAdd(p23, z2, high));
  } else {
    static_assert(C::kTerms == 5, "the scheme is written out for ten terms and for five");
    return A::Plus(p01, A::FusedMultiplyAdd(p23, z2, A::Times(A::Constant(C::kSeries[4]), z4)));
  }
}

// ln(a / b) for positive normal a and b.
template <class A>
[[gnu::always_inline]] inline typename A::N Of(const typename A::N& a, const typename A::N& b) {
  using N = typename A::N;
  using C = LogConstants<typename A::Scalar>;
  N ma, ea, mb, eb;
  A::Decompose(a, ma, ea);
  A::Decompose(b, mb, eb);
  N e = A::Minus(ea, eb);
  const N sqrt2 = A::Constant(C::kSqrt2);
  const typename A::Mask above = A::Greater(ma, A::Times(sqrt2, mb));
  const typename A::Mask below = A::Greater(mb, A::Times(sqrt2, ma));  // never with above
  mb = A::Select(mb, A::Times(mb, A::Constant(2.0)), above);
  e = A::Select(e, A::Plus(e, A::Constant(1.0)), above);
  ma = A::Select(ma, A::Times(ma, A::Constant(2.0)), below);
  e = A::Select(e, A::Minus(e, A::Constant(1.0)), below);
  const N s = A::Over(A::Minus(ma, mb), A::Plus(ma, mb));
  const N p = Series<A>(A::Times(s, s));
  // e * ln2_high is exact, so fusing it changes nothing but the count.
  return A::FusedMultiplyAdd(
      e, A::Constant(C::kLn2High),
      A::FusedMultiplyAdd(A::Times(A::Constant(2.0), s), p, A::Times(e, A::Constant(C::kLn2Low))));
}

}  // namespace log_ratio
