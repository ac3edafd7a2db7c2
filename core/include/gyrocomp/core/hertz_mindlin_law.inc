// The Hertz-Mindlin contact law with Tsuji-type damping and Coulomb
// friction (docs/physics.md section 2), written once over its arithmetic
// `A`, as lubrication_law.inc is (that file lists the operations A names);
// this law also needs SquareRoot, Negated, Select(a, b, m) (b where m, else
// a), Less, Greater and LessEqual (masks), Unless(a, b) (b and not a), Any
// and All (a mask with some lane set, with every lane set). The scalar
// law's branches are selections here, skipped where no lane needs them, so
// the scalar loops (hertz_mindlin.h) and the lanes (the vector loops'
// particle and wall blocks) do the same operations in the same order and
// get the same bits.
//
// Included inside the namespace of each number type's code, where it
// defines the namespace `hertz_mindlin_law`. No include guard: included
// once per namespace. Needs triple.h and hertz_mindlin.h's
// kHertzDampingPrefactor.

namespace hertz_mindlin_law {

template <class A>
using Number = typename A::N;
template <class A>
using Vector = Triple<typename A::N>;

template <class A>
[[gnu::always_inline]] inline Vector<A> Plus(const Vector<A>& a, const Vector<A>& b) {
  return {A::Plus(a.x, b.x), A::Plus(a.y, b.y), A::Plus(a.z, b.z)};
}
template <class A>
[[gnu::always_inline]] inline Vector<A> Minus(const Vector<A>& a, const Vector<A>& b) {
  return {A::Minus(a.x, b.x), A::Minus(a.y, b.y), A::Minus(a.z, b.z)};
}
template <class A>
[[gnu::always_inline]] inline Vector<A> Times(const Vector<A>& a, const Number<A>& s) {
  return {A::Times(a.x, s), A::Times(a.y, s), A::Times(a.z, s)};
}
template <class A>
[[gnu::always_inline]] inline Number<A> Dot(const Vector<A>& a, const Vector<A>& b) {
  return A::Plus(A::Plus(A::Times(a.x, b.x), A::Times(a.y, b.y)), A::Times(a.z, b.z));
}
template <class A>
[[gnu::always_inline]] inline Vector<A> Select(const Vector<A>& a, const Vector<A>& b,
                                               const typename A::Mask& m) {
  return {A::Select(a.x, b.x, m), A::Select(a.y, b.y, m), A::Select(a.z, b.z, m)};
}

// The constants of a material pair (or particle-wall pair): E*, G*, the
// damping factor b and the friction coefficient mu.
template <class A>
struct Constants {
  Number<A> youngs, shear, damping, friction;
};

// What the law needs of a contact (hertz_mindlin.h's ContactState).
template <class A>
struct Input {
  Vector<A> n;  // unit, from j (or the wall) to i
  Number<A> overlap, r_star, mass;
  Vector<A> slip, rel;  // the step's slip; the dampers' relative velocity
  Constants<A> p;
  typename A::Mask contact;  // in contact (the Coulomb test counts only these)
};

template <class A>
struct Output {
  Vector<A> force, tangential, history;
  Number<A> sn;  // 2 E* sqrt(R* delta), dF/d(delta) of the Hertz spring
  Number<A> fn;  // |F_n| >= 0
  typename A::Mask sliding;  // at the Coulomb limit, with friction
};

// dF/d(delta) of the Hertz spring, 2 E* sqrt(R* delta), from E* and
// sqrt(R* delta) (hertz_mindlin.h's HertzTangentStiffness in double).
template <class A>
[[gnu::always_inline]] inline Number<A> TangentStiffness(const Number<A>& youngs,
                                                         const Number<A>& sqrt_rd) {
  return A::Times(A::Times(A::Constant(2.0), youngs), sqrt_rd);
}

// The normal part alone: the Hertz spring's tangent stiffness sn and |F_n|,
// the spring plus the damping against the overlap rate, never attractive
// (Force's own, and the contact models' normal load).
template <class A>
struct Normal {
  Number<A> sn, fn;
};
template <class A>
[[gnu::always_inline]] inline Normal<A> NormalForce(const Input<A>& c, const Number<A>& sqrt_rd) {
  using N = Number<A>;
  const N vn = Dot<A>(c.rel, c.n);  // < 0 while approaching
  const N sn = TangentStiffness<A>(c.p.youngs, sqrt_rd);
  const N kn_delta = A::Times(A::Times(A::Constant(2.0 / 3.0), sn), c.overlap);
  const N damping = A::Times(A::Constant(kHertzDampingPrefactor), c.p.damping);
  const N gamma_n = A::Times(damping, A::SquareRoot(A::Times(sn, c.mass)));
  N fn = A::Minus(kn_delta, A::Times(gamma_n, vn));
  fn = A::Select(fn, A::Constant(0.0), A::Less(fn, A::Constant(0.0)));
  return {sn, fn};
}

// The force on i, and the tangential history `h` advanced by the step:
// rotated into the current tangent plane at its length, incremented by the
// slip's tangential part, and shortened at the Coulomb limit so that the
// spring alone gives mu |F_n|.
template <class A>
[[gnu::always_inline]] inline Output<A> Force(const Input<A>& c, Vector<A> h) {
  using N = Number<A>;
  using V = Vector<A>;
  const V& n = c.n;
  const Constants<A>& p = c.p;
  const N zero = A::Constant(0.0);
  const N sqrt_rd = A::SquareRoot(A::Times(c.r_star, c.overlap));

  // Normal: Hertz spring plus damping against the overlap rate, never attractive.
  const Normal<A> normal = NormalForce<A>(c, sqrt_rd);
  const N& sn = normal.sn;
  const N& fn = normal.fn;
  const N vn = Dot<A>(c.rel, n);  // < 0 while approaching
  const N damping = A::Times(A::Constant(kHertzDampingPrefactor), p.damping);
  const V normal_force = Times<A>(n, fn);
  const V none = {zero, zero, zero};

  // Without friction: no history and no tangential force (what the
  // selections at the end would give; skipped where every lane has none).
  const typename A::Mask frictionless = A::LessEqual(p.friction, zero);
  if (A::All(frictionless)) {
    return {normal_force, none, none, sn, fn, A::Less(zero, zero)};  // no lane slides
  }

  // Tangential: the history kept in the tangent plane at its length (where
  // there is one: a new contact has none).
  const V vt = Minus<A>(c.rel, Times<A>(n, vn));
  const N h2 = Dot<A>(h, h);
  const typename A::Mask held = A::Greater(h2, zero);
  if (A::Any(held)) {
    const V projected = Minus<A>(h, Times<A>(n, Dot<A>(h, n)));
    const N p2 = Dot<A>(projected, projected);
    const V rotated = Select<A>(none, Times<A>(projected, A::SquareRoot(A::Over(h2, p2))),
                                A::Greater(p2, zero));
    h = Select<A>(h, rotated, held);
  }
  h = Plus<A>(h, Minus<A>(c.slip, Times<A>(n, Dot<A>(c.slip, n))));

  const N st = A::Times(A::Times(A::Constant(8.0), p.shear), sqrt_rd);  // k_t delta^(1/2)
  const N gamma_t = A::Times(damping, A::SquareRoot(A::Times(st, c.mass)));
  // -st by its sign bit (0 - st would differ at 0).
  V ft = Minus<A>(Times<A>(h, A::Negated(st)), Times<A>(vt, gamma_t));

  const N limit = A::Times(p.friction, fn);
  const N ft2 = Dot<A>(ft, ft);
  const typename A::Mask sliding =
      A::Both(A::Greater(ft2, A::Times(limit, limit)), c.contact);
  if (A::Any(sliding)) {  // gross sliding is rare: skip a root and two divisions
    // The force is mu |F_n| along the trial force, and the spring is
    // shortened so that it alone would give that force.
    const V ft_limited = Times<A>(ft, A::Over(limit, A::SquareRoot(ft2)));
    ft = Select<A>(ft, ft_limited, sliding);
    h = Select<A>(h, Times<A>(ft_limited, A::Over(A::Constant(-1.0), st)), sliding);
  }

  // The lanes without friction: no history and no tangential force.
  ft = Select<A>(ft, none, frictionless);
  h = Select<A>(h, none, frictionless);
  return {Select<A>(Plus<A>(normal_force, ft), normal_force, frictionless), ft, h, sn, fn,
          A::Unless(frictionless, sliding)};
}

}  // namespace hertz_mindlin_law
