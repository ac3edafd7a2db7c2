// The pair force loop with AVX2 (pair_kernel.h). A pre-pass without
// data-dependent branches collects the touching pairs and, with fluid, the
// pairs within h_max (the list also holds pairs up to a skin beyond), a
// chunk at a time (dry one entry at a time, wet four). Touching pairs run
// the contact law four at a time, in any rows; pairs within h_max run the
// lubrication law four of one row at a time, particle i's data broadcast.
// Each lane does the operations of hertz_mindlin.h and lubrication.h in
// their order, without fused multiply-adds, and the results are added
// serially in the order pair_kernel.h gives. Opened pairs' histories are
// cleared from the list of last pass's contacts.
#include "pair_kernel.h"

#include "gyrocomp/core/log_positive.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <numbers>

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define GYROCOMP_PAIR_KERNEL_AVX2 1
#include <immintrin.h>
#else
#define GYROCOMP_PAIR_KERNEL_AVX2 0
#endif

namespace gyrocomp::core {

#if GYROCOMP_PAIR_KERNEL_AVX2

bool VectorPairKernelAvailable() { return __builtin_cpu_supports("avx2"); }

namespace {

constexpr int kLanes = 4;
static_assert(sizeof(Vec3) == 3 * sizeof(double));
static_assert(sizeof(HertzMindlinParams) == 4 * sizeof(double));

// Only these functions are compiled for AVX2; nothing shared with the rest
// of the engine is, so no AVX2 code can reach a CPU without it.
#define GYROCOMP_AVX2 [[gnu::target("avx2"), gnu::always_inline]] inline

struct V3 {
  __m256d x, y, z;
};

GYROCOMP_AVX2 __m256d Add(__m256d a, __m256d b) { return _mm256_add_pd(a, b); }
GYROCOMP_AVX2 __m256d Sub(__m256d a, __m256d b) { return _mm256_sub_pd(a, b); }
GYROCOMP_AVX2 __m256d Mul(__m256d a, __m256d b) { return _mm256_mul_pd(a, b); }
GYROCOMP_AVX2 __m256d Div(__m256d a, __m256d b) { return _mm256_div_pd(a, b); }
GYROCOMP_AVX2 __m256d Set(double a) { return _mm256_set1_pd(a); }
// b where mask, else a.
GYROCOMP_AVX2 __m256d Pick(__m256d a, __m256d b, __m256d mask) { return _mm256_blendv_pd(a, b, mask); }

GYROCOMP_AVX2 V3 Add(const V3& a, const V3& b) { return {Add(a.x, b.x), Add(a.y, b.y), Add(a.z, b.z)}; }
GYROCOMP_AVX2 V3 Sub(const V3& a, const V3& b) { return {Sub(a.x, b.x), Sub(a.y, b.y), Sub(a.z, b.z)}; }
GYROCOMP_AVX2 V3 Mul(const V3& a, __m256d s) { return {Mul(a.x, s), Mul(a.y, s), Mul(a.z, s)}; }
GYROCOMP_AVX2 __m256d Dot(const V3& a, const V3& b) {
  return Add(Add(Mul(a.x, b.x), Mul(a.y, b.y)), Mul(a.z, b.z));
}
GYROCOMP_AVX2 V3 Cross(const V3& a, const V3& b) {
  return {Sub(Mul(a.y, b.z), Mul(a.z, b.y)), Sub(Mul(a.z, b.x), Mul(a.x, b.z)),
          Sub(Mul(a.x, b.y), Mul(a.y, b.x))};
}
GYROCOMP_AVX2 V3 Pick(const V3& a, const V3& b, __m256d mask) {
  return {Pick(a.x, b.x, mask), Pick(a.y, b.y, mask), Pick(a.z, b.z, mask)};
}
GYROCOMP_AVX2 V3 Zero3() { return {_mm256_setzero_pd(), _mm256_setzero_pd(), _mm256_setzero_pd()}; }

// The Vec3s at four indices, as x, y and z columns (a masked load reads
// just the three doubles, also at the end of an array).
GYROCOMP_AVX2 V3 Gather(const Vec3* a, const std::uint32_t* idx) {
  const __m256i xyz = _mm256_set_epi64x(0, -1, -1, -1);
  const __m256d r0 = _mm256_maskload_pd(&a[idx[0]].x, xyz);
  const __m256d r1 = _mm256_maskload_pd(&a[idx[1]].x, xyz);
  const __m256d r2 = _mm256_maskload_pd(&a[idx[2]].x, xyz);
  const __m256d r3 = _mm256_maskload_pd(&a[idx[3]].x, xyz);
  const __m256d x0x1z0z1 = _mm256_unpacklo_pd(r0, r1);
  const __m256d y0y1 = _mm256_unpackhi_pd(r0, r1);
  const __m256d x2x3z2z3 = _mm256_unpacklo_pd(r2, r3);
  const __m256d y2y3 = _mm256_unpackhi_pd(r2, r3);
  return {_mm256_permute2f128_pd(x0x1z0z1, x2x3z2z3, 0x20), _mm256_permute2f128_pd(y0y1, y2y3, 0x20),
          _mm256_permute2f128_pd(x0x1z0z1, x2x3z2z3, 0x31)};
}

GYROCOMP_AVX2 __m256d Gather(const double* a, const std::uint32_t* idx) {
  return _mm256_set_pd(a[idx[3]], a[idx[2]], a[idx[1]], a[idx[0]]);
}

// The contact constants of the four pairs, one column per field.
struct Params4 {
  __m256d youngs, shear, damping, friction;
};
GYROCOMP_AVX2 Params4 GatherParams(const HertzMindlinParams* const* p) {
  const __m256d r0 = _mm256_loadu_pd(&p[0]->effective_youngs);
  const __m256d r1 = _mm256_loadu_pd(&p[1]->effective_youngs);
  const __m256d r2 = _mm256_loadu_pd(&p[2]->effective_youngs);
  const __m256d r3 = _mm256_loadu_pd(&p[3]->effective_youngs);
  const __m256d e01b01 = _mm256_unpacklo_pd(r0, r1);
  const __m256d g01m01 = _mm256_unpackhi_pd(r0, r1);
  const __m256d e23b23 = _mm256_unpacklo_pd(r2, r3);
  const __m256d g23m23 = _mm256_unpackhi_pd(r2, r3);
  return {_mm256_permute2f128_pd(e01b01, e23b23, 0x20), _mm256_permute2f128_pd(g01m01, g23m23, 0x20),
          _mm256_permute2f128_pd(e01b01, e23b23, 0x31), _mm256_permute2f128_pd(g01m01, g23m23, 0x31)};
}

struct Columns {
  alignas(32) double x[kLanes], y[kLanes], z[kLanes];
};
GYROCOMP_AVX2 void Store(Columns& c, const V3& v) {
  _mm256_store_pd(c.x, v.x);
  _mm256_store_pd(c.y, v.y);
  _mm256_store_pd(c.z, v.z);
}
inline Vec3 Lane(const Columns& c, int l) { return {c.x[l], c.y[l], c.z[l]}; }

// Up to four touching pairs, computed together, then added in order.
struct ContactBlock {
  // Four entries each, in the hit list (idle lanes repeat a real pair).
  const std::uint32_t *i, *j, *k;
  int count = 0;
  // Results per lane.
  int contact_mask = 0, sliding_mask = 0;
  alignas(32) double overlap[kLanes];
  alignas(32) double r_min[kLanes];  // the smaller sphere's radius
  Columns force, torque_i, torque_j, history;
};

// The serial half of the contact stream: sums forces in the scalar loop's
// order. The current row's own sums are carried between blocks and added to
// its particle when the row changes, as the scalar loop does at a row's end.
struct ContactSum {
  std::size_t row = SIZE_MAX;
  Vec3 force_i, torque_i;
  PairKernelTotals totals;

  // The row's end: its sums added to its particle.
  static void AddRow(Vec3* force, Vec3* torque, std::size_t row, const Vec3& f, const Vec3& t) {
    if (row == SIZE_MAX) return;
    force[row] += f;
    torque[row] += t;
  }

  void Flush(const PairKernelInput& in) {
    AddRow(in.force, in.torque, row, force_i, torque_i);
    force_i = Vec3{};
    torque_i = Vec3{};
  }

  void Add(const PairKernelInput& in, const ContactBlock& b) {
    // Locals, so that the stores to the forces need not reload them, and
    // the row's sums as six doubles (a Vec3 here made the compiler pack and
    // unpack them around every lane).
    Vec3* __restrict force = in.force;
    Vec3* __restrict torque = in.torque;
    Vec3* __restrict history = in.history;
    const bool rotation = in.rotation;
    std::vector<std::uint32_t>& open = *in.next_open_histories;
    PairKernelTotals t = totals;
    double fx = force_i.x, fy = force_i.y, fz = force_i.z;
    double tx = torque_i.x, ty = torque_i.y, tz = torque_i.z;
    for (int l = 0; l < b.count; ++l) {
      const std::size_t i = b.i[l];
      const std::size_t j = b.j[l];
      if (i != row) {
        AddRow(force, torque, row, {fx, fy, fz}, {tx, ty, tz});
        fx = fy = fz = tx = ty = tz = 0.0;
        row = i;
      }
      const std::uint32_t k = b.k[l];
      if (!(b.contact_mask & (1 << l))) {  // touching by the pre-pass's test only
        ClearTangentialHistory(history[k]);
        continue;
      }
      const double f0 = b.force.x[l], f1 = b.force.y[l], f2 = b.force.z[l];
      fx += f0;
      fy += f1;
      fz += f2;
      force[j].x -= f0;
      force[j].y -= f1;
      force[j].z -= f2;
      if (rotation) {
        tx += b.torque_i.x[l];
        ty += b.torque_i.y[l];
        tz += b.torque_i.z[l];
        torque[j].x += b.torque_j.x[l];
        torque[j].y += b.torque_j.y[l];
        torque[j].z += b.torque_j.z[l];
      }
      t.sliding += (b.sliding_mask >> l) & 1;
      const double r_min = b.r_min[l];
      if (b.overlap[l] > t.max_overlap_ratio * r_min) {
        t.max_overlap_ratio = b.overlap[l] / r_min;
        t.max_overlap_particle = in.id[in.radius[i] <= in.radius[j] ? i : j];
      }
      history[k] = Lane(b.history, l);
      open.push_back(k);
    }
    totals = t;
    force_i = {fx, fy, fz};
    torque_i = {tx, ty, tz};
  }
};

// The lubrication results of up to four pairs of one row.
struct FluidBlock {
  Columns force, torque_i, torque_j;
};

// The lubrication stream's current row: its four partial sums, one per lane.
struct FluidSum {
  std::size_t row = SIZE_MAX;
  Columns force{}, torque{};  // partial sums, lane l: the row's pairs n = l mod 4
};

// The velocity of i's surface point minus j's, lever arms ai and aj:
// (v_i - v_j) - (w_i ai + w_j aj) x n, as both kernels write it.
GYROCOMP_AVX2 V3 SurfaceVelocity(const V3& vi, const V3& vj, const V3& wi, const V3& wj, __m256d ai,
                                 __m256d aj, const V3& n) {
  const V3 arms = Add(Mul(wi, ai), Mul(wj, aj));
  return Sub(Sub(vi, vj), Cross(arms, n));
}

GYROCOMP_AVX2 V3 Broadcast(const Vec3& v) { return {Set(v.x), Set(v.y), Set(v.z)}; }

constexpr double kTwoThirds = 2.0 / 3.0;
constexpr double kEightFifteenths = 8.0 / 15.0;

// Hertz-Mindlin (hertz_mindlin.h, HertzMindlinForce) in four lanes.
GYROCOMP_AVX2 void ContactLanes(const PairKernelInput& in, ContactBlock& b, const V3& n,
                                __m256d overlap, __m256d r_star, __m256d ri, __m256d rj,
                                __m256d contact) {
  const __m256d half_overlap = Mul(Set(0.5), overlap);
  const __m256d ai = Sub(ri, half_overlap);
  const __m256d aj = Sub(rj, half_overlap);
  const V3 slip = Mul(SurfaceVelocity(Gather(in.velocity, b.i), Gather(in.velocity, b.j),
                                      Gather(in.angular_velocity, b.i),
                                      Gather(in.angular_velocity, b.j), ai, aj, n),
                      Set(in.time_step));
  const V3 rel =
      in.predict ? SurfaceVelocity(Gather(in.damper_velocity, b.i), Gather(in.damper_velocity, b.j),
                                   Gather(in.damper_angular_velocity, b.i),
                                   Gather(in.damper_angular_velocity, b.j), ai, aj, n)
                 : Mul(slip, Set(1.0 / in.time_step));
  const __m256d mass =
      Div(Set(1.0), Add(Gather(in.inv_mass, b.i), Gather(in.inv_mass, b.j)));
  Params4 p;
  if (in.material_count == 1) {  // the usual scene: the same constants in every lane
    const HertzMindlinParams& q = in.params[0];
    p = {Set(q.effective_youngs), Set(q.effective_shear), Set(q.damping_factor), Set(q.friction)};
  } else {
    const HertzMindlinParams* pp[kLanes];
    for (int l = 0; l < kLanes; ++l) {
      pp[l] = in.params + static_cast<std::size_t>(in.material[b.i[l]]) * in.material_count +
              static_cast<std::size_t>(in.material[b.j[l]]);
    }
    p = GatherParams(pp);
  }

  const __m256d sqrt_rd = _mm256_sqrt_pd(Mul(r_star, overlap));
  const __m256d vn = Dot(rel, n);
  const __m256d sn = Mul(Mul(Set(2.0), p.youngs), sqrt_rd);
  const __m256d kn_delta = Mul(Mul(Set(kTwoThirds), sn), overlap);
  const __m256d damping = Mul(Set(kHertzDampingPrefactor), p.damping);
  const __m256d gamma_n = Mul(damping, _mm256_sqrt_pd(Mul(sn, mass)));
  __m256d fn = Sub(kn_delta, Mul(gamma_n, vn));
  const __m256d zero = _mm256_setzero_pd();
  fn = Pick(fn, zero, _mm256_cmp_pd(fn, zero, _CMP_LT_OQ));
  const V3 normal_force = Mul(n, fn);

  // Tangential: the history rotated into the tangent plane at its length.
  const V3 vt = Sub(rel, Mul(n, vn));
  V3 h = Gather(in.history, b.k);
  const __m256d h2 = Dot(h, h);
  const V3 projected = Sub(h, Mul(n, Dot(h, n)));
  const __m256d p2 = Dot(projected, projected);
  const V3 rotated = Pick(Zero3(), Mul(projected, _mm256_sqrt_pd(Div(h2, p2))),
                          _mm256_cmp_pd(p2, zero, _CMP_GT_OQ));
  h = Pick(h, rotated, _mm256_cmp_pd(h2, zero, _CMP_GT_OQ));
  h = Add(h, Sub(slip, Mul(n, Dot(slip, n))));

  const __m256d st = Mul(Mul(Set(8.0), p.shear), sqrt_rd);
  const __m256d gamma_t = Mul(damping, _mm256_sqrt_pd(Mul(st, mass)));
  // -st as the scalar code negates it: flip the sign bit (0 - st differs at 0).
  V3 ft = Sub(Mul(h, _mm256_xor_pd(st, Set(-0.0))), Mul(vt, gamma_t));

  const __m256d limit = Mul(p.friction, fn);
  const __m256d ft2 = Dot(ft, ft);
  const __m256d sliding = _mm256_and_pd(_mm256_cmp_pd(ft2, Mul(limit, limit), _CMP_GT_OQ), contact);
  const V3 ft_limited = Mul(ft, Div(limit, _mm256_sqrt_pd(ft2)));
  ft = Pick(ft, ft_limited, sliding);
  h = Pick(h, Mul(ft_limited, Div(Set(-1.0), st)), sliding);

  // Without friction: no history and no tangential force.
  const __m256d frictionless = _mm256_cmp_pd(p.friction, zero, _CMP_LE_OQ);
  ft = Pick(ft, Zero3(), frictionless);
  h = Pick(h, Zero3(), frictionless);
  const V3 force = Pick(Add(normal_force, ft), normal_force, frictionless);
  const V3 torque = Cross(ft, n);

  b.contact_mask = _mm256_movemask_pd(contact);
  b.sliding_mask = _mm256_movemask_pd(_mm256_andnot_pd(frictionless, sliding));
  _mm256_store_pd(b.overlap, overlap);
  _mm256_store_pd(b.r_min, _mm256_min_pd(ri, rj));
  Store(b.force, force);
  Store(b.torque_i, Mul(torque, ai));
  Store(b.torque_j, Mul(torque, aj));
  Store(b.history, h);
}

// LogPositive (log_positive.h) in four lanes, for lanes in its fast range
// (the ratio R* / h_eff always is).
GYROCOMP_AVX2 __m256d LogPositive(__m256d x) {
  using namespace log_positive;
  const __m256i bits = _mm256_castpd_si256(x);
  __m256d m = _mm256_castsi256_pd(_mm256_or_si256(
      _mm256_and_si256(bits, _mm256_set1_epi64x(static_cast<long long>(kMantissaBits))),
      _mm256_set1_epi64x(static_cast<long long>(kExponentOfOne))));
  __m256d e = Sub(_mm256_castsi256_pd(_mm256_or_si256(
                      _mm256_srli_epi64(bits, 52), _mm256_set1_epi64x(static_cast<long long>(kTwoPow52Bits)))),
                  Set(kTwoPow52PlusBias));
  const __m256d high = _mm256_cmp_pd(m, Set(kSqrt2), _CMP_GT_OQ);
  m = Pick(m, Mul(m, Set(0.5)), high);
  e = Pick(e, Add(e, Set(1.0)), high);
  const __m256d one = Set(1.0);
  const __m256d s = Div(Sub(m, one), Add(m, one));
  const __m256d z = Mul(s, s);
  __m256d p = Set(kSeries[kTerms - 1]);
  for (int k = kTerms - 2; k >= 0; --k) p = Add(Mul(p, z), Set(kSeries[k]));
  return Add(Mul(e, Set(kLn2High)), Add(Mul(Mul(Set(2.0), s), p), Mul(e, Set(kLn2Low))));
}

// The geometry of a block's pairs.
struct Geometry {
  V3 n;
  __m256d overlap, r_star, ri, rj;
};
GYROCOMP_AVX2 Geometry PairGeometry(const V3& xi, const V3& xj, __m256d ri, __m256d rj) {
  const V3 d = Sub(xi, xj);
  const __m256d rsum = Add(ri, rj);
  const __m256d dist = _mm256_sqrt_pd(Dot(d, d));
  return {Mul(d, Div(Set(1.0), dist)), Sub(rsum, dist), Div(Mul(ri, rj), rsum), ri, rj};
}

// Four pairs the pre-pass found touching: geometry, then Hertz-Mindlin.
GYROCOMP_AVX2 void ComputeContactBlock(const PairKernelInput& in, ContactBlock& b) {
  const Geometry g = PairGeometry(Gather(in.position, b.i), Gather(in.position, b.j),
                                  Gather(in.radius, b.i), Gather(in.radius, b.j));
  const __m256d contact = _mm256_cmp_pd(g.overlap, _mm256_setzero_pd(), _CMP_GT_OQ);
  ContactLanes(in, b, g.n, g.overlap, g.r_star, g.ri, g.rj, contact);
  b.contact_mask &= (1 << b.count) - 1;
}

// Lubrication (lubrication.h, LubricationPairForce) for up to four pairs of
// row i (partners j, `count` of them; the other lanes repeat the first and
// are zeroed, so that the row's partial sums can add all four).
GYROCOMP_AVX2 void ComputeFluidBlock(const PairKernelInput& in, std::size_t i,
                                     const std::uint32_t* j, int count, FluidBlock& b) {
  const Geometry g = PairGeometry(Broadcast(in.position[i]), Gather(in.position, j),
                                  Set(in.radius[i]), Gather(in.radius, j));
  const LubricationParams& lub = in.lubrication;
  const __m256d gap = _mm256_xor_pd(g.overlap, Set(-0.0));
  const __m256d h_min = Set(lub.cutoff_min);
  const __m256d h_eff = Pick(h_min, gap, _mm256_cmp_pd(gap, h_min, _CMP_GT_OQ));
  const __m256d half_gap = Mul(Set(0.5), h_eff);
  const __m256d ai = Add(g.ri, half_gap);
  const __m256d aj = Add(g.rj, half_gap);
  const V3 rel = SurfaceVelocity(Broadcast(in.damper_velocity[i]), Gather(in.damper_velocity, j),
                                 Broadcast(in.damper_angular_velocity[i]),
                                 Gather(in.damper_angular_velocity, j), ai, aj, g.n);
  // Beyond h_max the force is zero (and still added, as the scalar loop
  // does); so are the idle lanes.
  const __m256d lane = _mm256_set_pd(3.0, 2.0, 1.0, 0.0);
  const __m256d active = _mm256_and_pd(_mm256_cmp_pd(gap, Set(lub.cutoff_max), _CMP_NGE_UQ),
                                       _mm256_cmp_pd(lane, Set(count), _CMP_LT_OQ));

  const double six_pi_eta = 6.0 * std::numbers::pi * lub.viscosity;
  const __m256d minus_six_pi_eta_r = Mul(Set(-six_pi_eta), g.r_star);
  const __m256d dh_dt = Dot(rel, g.n);
  const V3 squeeze = Mul(g.n, Div(Mul(Mul(minus_six_pi_eta_r, g.r_star), dh_dt), h_eff));

  const __m256d zero = _mm256_setzero_pd();
  __m256d bracket = Add(Mul(Set(kEightFifteenths), LogPositive(Div(g.r_star, h_eff))), Set(0.9588));
  bracket = Pick(bracket, zero, _mm256_cmp_pd(bracket, zero, _CMP_LT_OQ));
  const V3 vt = Sub(rel, Mul(g.n, dh_dt));
  const V3 tangential = Pick(Zero3(), Mul(vt, Mul(minus_six_pi_eta_r, bracket)), active);
  const V3 force = Pick(Zero3(), Add(squeeze, tangential), active);
  const V3 torque = Cross(tangential, g.n);
  Store(b.force, force);
  Store(b.torque_i, Mul(torque, ai));
  Store(b.torque_j, Mul(torque, aj));
}

GYROCOMP_AVX2 V3 Load(const Columns& c) {
  return {_mm256_load_pd(c.x), _mm256_load_pd(c.y), _mm256_load_pd(c.z)};
}

// (s0 + s1) + (s2 + s3), as the scalar loop sums a row.
GYROCOMP_AVX2 double SumLanes(__m256d v) {
  const __m128d pairs = _mm_hadd_pd(_mm256_castpd256_pd128(v), _mm256_extractf128_pd(v, 1));
  return _mm_cvtsd_f64(_mm_add_sd(pairs, _mm_unpackhi_pd(pairs, pairs)));
}
GYROCOMP_AVX2 Vec3 SumLanes(const V3& s) { return {SumLanes(s.x), SumLanes(s.y), SumLanes(s.z)}; }

// A lubrication row's end: its partial sums added to its particle.
GYROCOMP_AVX2 void AddRowSums(Vec3* force, Vec3* torque, std::size_t row, const V3& f,
                              const V3& t) {
  force[row] += SumLanes(f);
  torque[row] += SumLanes(t);
}

}  // namespace

// The pairs the pre-pass found, a chunk at a time, so that the four-lane
// blocks then run back to back (a mispredicted range test in between would
// cost more than a pair). 64 of each: their blocks fit in L1.
constexpr unsigned kChunk = 64;
constexpr unsigned kChunkBlocks = kChunk / kLanes;
static_assert(kChunk % kLanes == 0);

// Touching pairs, any rows; room past the end for a last block's idle lanes.
struct ContactHits {
  std::uint32_t i[kChunk + kLanes], j[kChunk + kLanes], k[kChunk + kLanes];
  int count = 0;
};

// Pairs within lubrication range, in blocks of one row: a row's last block
// is padded to four lanes (repeating its first), so every block starts at a
// multiple of four and holds the row's pairs n..n+3 in range, n = 0 mod 4.
struct FluidHits {
  std::uint32_t j[kChunk];
  std::uint32_t row[kChunk];  // per lane (the pre-pass writes four at once)
  int lanes[kChunkBlocks];    // pairs in the block (4 but at a row's end)
  int count = 0;              // lanes used, padding included
  FluidHits() { std::fill(lanes, lanes + kChunkBlocks, kLanes); }
};

// Computes the contact hits four at a time, then adds them in order: the
// blocks are independent, so the CPU overlaps one's long chain of divisions
// and roots with the next. Out of line so that the pre-pass stays tight.
[[gnu::target("avx2"), gnu::noinline]] void ComputeContactHits(const PairKernelInput& in,
                                                               ContactHits& hits,
                                                               ContactBlock* blocks,
                                                               ContactSum& sum) {
  int n = 0;
  for (int h = 0; h < hits.count; h += kLanes, ++n) {
    ContactBlock& block = blocks[n];
    block.count = std::min(kLanes, hits.count - h);
    for (int l = block.count; l < kLanes; ++l) {  // idle lanes repeat lane 0
      hits.i[h + l] = hits.i[h];
      hits.j[h + l] = hits.j[h];
      hits.k[h + l] = hits.k[h];
    }
    block.i = &hits.i[h];
    block.j = &hits.j[h];
    block.k = &hits.k[h];
    ComputeContactBlock(in, block);
  }
  for (int b = 0; b < n; ++b) sum.Add(in, blocks[b]);
  hits.count = 0;
}

// The lubrication blocks of a chunk, all of them, then each one's forces
// added to its row's partial sums and, lane by lane, to the partners.
[[gnu::target("avx2"), gnu::noinline]] void ComputeFluidHits(const PairKernelInput& in,
                                                             FluidHits& hits, FluidBlock* blocks,
                                                             FluidSum& sum) {
  const int n = hits.count / kLanes;
  for (int b = 0; b < n; ++b) {
    ComputeFluidBlock(in, hits.row[b * kLanes], &hits.j[b * kLanes], hits.lanes[b], blocks[b]);
  }
  Vec3* __restrict force = in.fluid_force;
  Vec3* __restrict torque = in.fluid_torque;
  V3 force_i = Load(sum.force), torque_i = Load(sum.torque);
  for (int b = 0; b < n; ++b) {
    const FluidBlock& block = blocks[b];
    const std::size_t i = hits.row[b * kLanes];
    if (i != sum.row) {
      if (sum.row != SIZE_MAX) AddRowSums(force, torque, sum.row, force_i, torque_i);
      force_i = Zero3();
      torque_i = Zero3();
      sum.row = i;
    }
    force_i = Add(force_i, Load(block.force));
    torque_i = Add(torque_i, Load(block.torque_i));
    const std::uint32_t* j = &hits.j[b * kLanes];
    for (int l = 0; l < hits.lanes[b]; ++l) {
      force[j[l]] -= Lane(block.force, l);
      torque[j[l]] += Lane(block.torque_j, l);
    }
    hits.lanes[b] = kLanes;
  }
  Store(sum.force, force_i);
  Store(sum.torque, torque_i);
  hits.count = 0;
}

[[gnu::target("avx2")]] void FlushFluid(const PairKernelInput& in, FluidSum& sum) {
  if (sum.row != SIZE_MAX) {
    AddRowSums(in.fluid_force, in.fluid_torque, sum.row, Load(sum.force), Load(sum.torque));
  }
}

// Clears the history of every pair that was in contact at the last pass
// and is not now: both lists ascend, so one walk through them.
void ClearOpened(const PairKernelInput& in, const std::vector<std::uint32_t>& open) {
  const std::vector<std::uint32_t>& now = *in.next_open_histories;
  std::size_t n = 0;
  for (const std::uint32_t k : open) {
    while (n < now.size() && now[n] < k) ++n;
    if (n == now.size() || now[n] != k) ClearTangentialHistory(in.history[k]);
  }
}

// Dry: a pre-pass tests each list entry's range without a data-dependent
// branch and collects the touching pairs for the contact blocks.
[[gnu::target("avx2")]] void DryPass(const PairKernelInput& in, std::size_t row_begin,
                                     std::size_t row_end, ContactSum& contact_sum) {
  ContactBlock contact_blocks[kChunkBlocks];
  ContactHits contacts;
  const std::uint32_t* __restrict offsets = in.offsets;
  const std::uint32_t* __restrict partners = in.partners;
  const Vec3* __restrict position = in.position;
  const double* __restrict radius = in.radius;
  unsigned count = 0;  // in a register; the hit list sees it when computed
  for (std::size_t i = row_begin; i < row_end; ++i) {
    const Vec3 xi = position[i];
    const double ri = radius[i];
    const std::uint32_t row = static_cast<std::uint32_t>(i);
    const std::uint32_t end = offsets[i + 1];
    for (std::uint32_t k = offsets[i]; k < end; ++k) {
      if (count == kChunk) {
        contacts.count = kChunk;
        ComputeContactHits(in, contacts, contact_blocks, contact_sum);
        count = 0;
      }
      const std::uint32_t j = partners[k];
      const Vec3 d = xi - position[j];
      const double rsum = ri + radius[j];
      contacts.i[count] = row;
      contacts.j[count] = j;
      contacts.k[count] = k;
      count += SquaredNorm(d) < rsum * rsum ? 1 : 0;
    }
  }
  contacts.count = static_cast<int>(count);
  ComputeContactHits(in, contacts, contact_blocks, contact_sum);
}

// pshufb controls that move the 32-bit lanes set in a 4-bit mask to the
// front, in order (the pre-pass's compress-store).
struct CompressTable {
  alignas(16) std::uint8_t control[16][16];
  constexpr CompressTable() : control{} {
    for (int m = 0; m < 16; ++m) {
      int out = 0;
      for (int l = 0; l < 4; ++l) {
        if (!(m & (1 << l))) continue;
        for (int b = 0; b < 4; ++b) control[m][out * 4 + b] = static_cast<std::uint8_t>(l * 4 + b);
        ++out;
      }
      for (; out < 4; ++out) {
        for (int b = 0; b < 4; ++b) control[m][out * 4 + b] = static_cast<std::uint8_t>(b);
      }
    }
  }
};
constexpr CompressTable kCompress;

GYROCOMP_AVX2 void CompressStore(std::uint32_t* out, __m128i lanes, int mask) {
  const __m128i control = _mm_load_si128(reinterpret_cast<const __m128i*>(kCompress.control[mask]));
  _mm_storeu_si128(reinterpret_cast<__m128i*>(out), _mm_shuffle_epi8(lanes, control));
}

// Wet: the pre-pass tests four entries at a time (the same arithmetic as
// the scalar loop's range tests, lane by lane) and compress-stores the
// touching pairs for the contact blocks and the pairs within h_max for the
// lubrication blocks, a row's in blocks of their own.
[[gnu::target("avx2")]] void WetPass(const PairKernelInput& in, std::size_t row_begin,
                                     std::size_t row_end, ContactSum& contact_sum) {
  ContactBlock contact_blocks[kChunkBlocks];
  ContactHits contacts;
  FluidBlock fluid_blocks[kChunkBlocks];
  FluidHits fluid;
  FluidSum fluid_sum;
  const __m256d reach = Set(in.lubrication.cutoff_max);
  const std::uint32_t* __restrict offsets = in.offsets;
  const std::uint32_t* __restrict partners = in.partners;
  const __m128i lane_index = _mm_set_epi32(3, 2, 1, 0);
  unsigned contact_count = 0, fluid_count = 0;
  for (std::size_t i = row_begin; i < row_end; ++i) {
    const V3 xi = Broadcast(in.position[i]);
    const __m256d ri = Set(in.radius[i]);
    const __m128i row = _mm_set1_epi32(static_cast<int>(i));
    const std::uint32_t end = offsets[i + 1];
    for (std::uint32_t k = offsets[i]; k < end; k += kLanes) {
      if (contact_count > kChunk - kLanes) {
        contacts.count = static_cast<int>(contact_count);
        ComputeContactHits(in, contacts, contact_blocks, contact_sum);
        contact_count = 0;
      }
      if (fluid_count > kChunk - kLanes) {
        // The whole blocks now; the current row's partial one moves to the front.
        const unsigned whole = fluid_count & ~(kLanes - 1u);
        fluid.count = static_cast<int>(whole);
        ComputeFluidHits(in, fluid, fluid_blocks, fluid_sum);
        for (unsigned r = whole; r < fluid_count; ++r) {
          fluid.j[r - whole] = fluid.j[r];
          fluid.row[r - whole] = fluid.row[r];
        }
        fluid_count -= whole;
      }
      const unsigned n = std::min<unsigned>(kLanes, end - k);
      alignas(16) std::uint32_t j[kLanes];
      if (n == kLanes) {
        _mm_store_si128(reinterpret_cast<__m128i*>(j),
                        _mm_loadu_si128(reinterpret_cast<const __m128i*>(partners + k)));
      } else {  // the row's last entries: idle lanes repeat the first
        for (unsigned l = 0; l < kLanes; ++l) j[l] = partners[k + (l < n ? l : 0)];
      }
      const V3 d = Sub(xi, Gather(in.position, j));
      const __m256d rsum = Add(ri, Gather(in.radius, j));
      const __m256d dist2 = Dot(d, d);
      const __m256d range = Add(rsum, reach);
      const int real = (1 << n) - 1;
      const int touching =
          _mm256_movemask_pd(_mm256_cmp_pd(dist2, Mul(rsum, rsum), _CMP_LT_OQ)) & real;
      const int in_range =
          _mm256_movemask_pd(_mm256_cmp_pd(dist2, Mul(range, range), _CMP_LT_OQ)) & real;
      const __m128i jv = _mm_load_si128(reinterpret_cast<const __m128i*>(j));
      const __m128i kv = _mm_add_epi32(_mm_set1_epi32(static_cast<int>(k)), lane_index);
      CompressStore(&contacts.j[contact_count], jv, touching);
      CompressStore(&contacts.k[contact_count], kv, touching);
      _mm_storeu_si128(reinterpret_cast<__m128i*>(&contacts.i[contact_count]), row);
      contact_count += static_cast<unsigned>(std::popcount(static_cast<unsigned>(touching)));
      CompressStore(&fluid.j[fluid_count], jv, in_range);
      _mm_storeu_si128(reinterpret_cast<__m128i*>(&fluid.row[fluid_count]), row);
      fluid_count += static_cast<unsigned>(std::popcount(static_cast<unsigned>(in_range)));
    }
    if (fluid_count % kLanes != 0) {  // pad the row's last block
      const unsigned first = fluid_count - fluid_count % kLanes;
      fluid.lanes[first / kLanes] = static_cast<int>(fluid_count - first);
      for (unsigned l = fluid_count - first; l < kLanes; ++l) fluid.j[first + l] = fluid.j[first];
      fluid_count = first + kLanes;
    }
  }
  contacts.count = static_cast<int>(contact_count);
  fluid.count = static_cast<int>(fluid_count);
  ComputeContactHits(in, contacts, contact_blocks, contact_sum);
  ComputeFluidHits(in, fluid, fluid_blocks, fluid_sum);
  FlushFluid(in, fluid_sum);
}

void ComputePairForcesVector(const PairKernelInput& in, std::size_t row_begin, std::size_t row_end,
                             PairKernelTotals& totals) {
  // The entries that may hold a history: known from the last pass, or else
  // (after a rebuild or restore) found by looking at every entry once.
  std::vector<std::uint32_t> found;
  const std::vector<std::uint32_t>* open = in.open_histories;
  if (!in.open_histories_known) {
    for (std::uint32_t k = in.offsets[row_begin]; k < in.offsets[row_end]; ++k) {
      const Vec3& h = in.history[k];
      if (h.x != 0.0 || h.y != 0.0 || h.z != 0.0) found.push_back(k);
    }
    open = &found;
  }
  in.next_open_histories->clear();
  ContactSum contact_sum;
  contact_sum.totals = totals;
  if (in.lubrication.enabled()) {
    WetPass(in, row_begin, row_end, contact_sum);
  } else {
    DryPass(in, row_begin, row_end, contact_sum);
  }
  ClearOpened(in, *open);
  contact_sum.Flush(in);
  totals = contact_sum.totals;
}

#undef GYROCOMP_AVX2

#else  // no AVX2 kernel in this build

bool VectorPairKernelAvailable() { return false; }
void ComputePairForcesVector(const PairKernelInput&, std::size_t, std::size_t, PairKernelTotals&) {}

#endif

}  // namespace gyrocomp::core
