// The pair lubrication law (docs/physics.md section 3), written once over
// its arithmetic `A`: the scalar loops' double (lubrication.h) and float
// (lubrication_single.h), and the vector loops' lanes of either
// (core/kernels/fluid_lanes*.inc). A names the number type A::N, its mask
// A::Mask (a bool, or a lane mask) and the operations, each a single
// rounding:
//   Constant(double), Plus, Minus, Times, Over,
//   FusedMultiplyAdd (a b + c), FusedMultiplySubtract (a b - c),
//   FusedNegatedMultiplyAdd (c - a b), Larger (a > b ? a : b),
//   NotAtLeast (!(a >= b), a mask), Both (masks), TimesWhere and
//   FusedMultiplyAddWhere (the product, or +0 where the mask is false), and
//   LogRatio (ln(a / b), log_positive.h's or its float twin).
// So every number type does the same operations in the same order, and a
// lane gives the bits of its scalar loop.
//
// Included inside the namespace of each number type's code (the vector
// loops need the law compiled for their instruction set), where it defines
// the namespace `lubrication_law`. No include guard: included once per
// namespace. Needs triple.h and <numbers>.

namespace lubrication_law {

template <class A>
using Number = typename A::N;
template <class A>
using Vector = Triple<typename A::N>;

// lubrication.h's fused forms: a b + c per component, a . b and a x b.
template <class A>
[[gnu::always_inline]] inline Vector<A> FusedMulAdd(const Vector<A>& a, const Number<A>& b,
                                                    const Vector<A>& c) {
  return {A::FusedMultiplyAdd(a.x, b, c.x), A::FusedMultiplyAdd(a.y, b, c.y),
          A::FusedMultiplyAdd(a.z, b, c.z)};
}
template <class A>
[[gnu::always_inline]] inline Number<A> FusedDot(const Vector<A>& a, const Vector<A>& b) {
  return A::FusedMultiplyAdd(a.z, b.z, A::FusedMultiplyAdd(a.y, b.y, A::Times(a.x, b.x)));
}
template <class A>
[[gnu::always_inline]] inline Vector<A> FusedCross(const Vector<A>& a, const Vector<A>& b) {
  return {A::FusedMultiplySubtract(a.y, b.z, A::Times(a.z, b.y)),
          A::FusedMultiplySubtract(a.z, b.x, A::Times(a.x, b.z)),
          A::FusedMultiplySubtract(a.x, b.y, A::Times(a.y, b.x))};
}

// The velocity of i's surface point minus j's, lever arms ai and aj:
// dv - (w_i ai + w_j aj) x n, dv = v_i - v_j.
template <class A>
[[gnu::always_inline]] inline Vector<A> SurfaceVelocity(const Vector<A>& dv, const Vector<A>& wi,
                                                        const Vector<A>& wj, const Number<A>& ai,
                                                        const Number<A>& aj, const Vector<A>& n) {
  const Vector<A> arms = FusedMulAdd<A>(wi, ai, {A::Times(wj.x, aj), A::Times(wj.y, aj),
                                                 A::Times(wj.z, aj)});
  const Vector<A> spin = FusedCross<A>(arms, n);
  return {A::Minus(dv.x, spin.x), A::Minus(dv.y, spin.y), A::Minus(dv.z, spin.z)};
}

// The force on i and its tangential part (for the torques).
template <class A>
struct Force {
  Vector<A> force, tangential;
};

// The tangential bracket (8/15) ln(R*/h_eff) + 0.9588, clamped at >= 0,
// with h_eff = max(gap, h_min): the law's part that needs only the
// geometry (the vector loops compute it in a loop of its own).
template <class A, class P>
[[gnu::always_inline]] inline Number<A> Bracket(const Number<A>& gap, const Number<A>& r_star,
                                                const P& p) {
  const Number<A> h = A::Larger(gap, A::Constant(p.cutoff_min));
  const Number<A> bracket = A::FusedMultiplyAdd(A::Constant(8.0 / 15.0), A::LogRatio(r_star, h),
                                                A::Constant(0.9588));
  return A::Larger(A::Constant(0.0), bracket);  // zero where it is negative
}

// The law for a pair with unit normal n (from j to i), surface gap `gap`,
// relative surface velocity `rel`, effective radius R* and Bracket's
// `bracket`: zero at and beyond h_max and where `real` is false;
// otherwise, with h_eff = max(gap, h_min), the squeeze force
// -6 pi eta R*^2 (dh/dt) / h_eff n and the tangential force
// -6 pi eta R* v_t bracket. P: LubricationParams (viscosity, cut-offs).
template <class A, class P>
[[gnu::always_inline]] inline Force<A> PairForceWithBracket(const Vector<A>& n,
                                                            const Number<A>& gap,
                                                            const Vector<A>& rel,
                                                            const Number<A>& r_star,
                                                            const Number<A>& bracket,
                                                            const typename A::Mask& real,
                                                            const P& p) {
  using N = Number<A>;
  const typename A::Mask active = A::Both(A::NotAtLeast(gap, A::Constant(p.cutoff_max)), real);
  const N h = A::Larger(gap, A::Constant(p.cutoff_min));
  const double six_pi_eta = 6.0 * std::numbers::pi * p.viscosity;
  const N minus_six_pi_eta_r = A::Times(A::Constant(-six_pi_eta), r_star);
  const N dh_dt = FusedDot<A>(rel, n);
  const N squeeze = A::Over(A::Times(A::Times(minus_six_pi_eta_r, r_star), dh_dt), h);
  const N coefficient = A::Times(minus_six_pi_eta_r, bracket);
  Force<A> out;
  out.tangential = {
      A::TimesWhere(A::FusedNegatedMultiplyAdd(n.x, dh_dt, rel.x), coefficient, active),
      A::TimesWhere(A::FusedNegatedMultiplyAdd(n.y, dh_dt, rel.y), coefficient, active),
      A::TimesWhere(A::FusedNegatedMultiplyAdd(n.z, dh_dt, rel.z), coefficient, active)};
  out.force = {A::FusedMultiplyAddWhere(n.x, squeeze, out.tangential.x, active),
               A::FusedMultiplyAddWhere(n.y, squeeze, out.tangential.y, active),
               A::FusedMultiplyAddWhere(n.z, squeeze, out.tangential.z, active)};
  return out;
}

// The whole law: the bracket, then the forces (docs/physics.md section 3).
template <class A, class P>
[[gnu::always_inline]] inline Force<A> PairForce(const Vector<A>& n, const Number<A>& gap,
                                                 const Vector<A>& rel, const Number<A>& r_star,
                                                 const typename A::Mask& real, const P& p) {
  return PairForceWithBracket<A>(n, gap, rel, r_star, Bracket<A>(gap, r_star, p), real, p);
}

}  // namespace lubrication_law
