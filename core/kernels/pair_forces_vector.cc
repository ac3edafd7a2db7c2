// The pair force loop with SIMD lanes (pair_kernel.h): AVX2, four pairs at
// a time, or AVX-512, eight. A pre-pass without data-dependent branches
// collects the touching pairs and, with fluid, the pairs within h_max (the
// list also holds pairs up to a skin beyond), a chunk at a time (dry one
// entry at a time, wet a block width). Touching pairs run the contact law a block
// at a time, in any rows; pairs within h_max run the lubrication law in
// blocks of one row, particle i's data broadcast. The block arithmetic is
// pair_lanes.inc, included once per instruction set; each lane does the
// scalar kernels' operations in their order, and the results are added
// serially in the order pair_kernel.h gives. Opened pairs' histories are
// cleared from the list of last pass's contacts.
#include "pair_kernel.h"

#include "gyrocomp/core/log_positive.h"
#include "gyrocomp/core/lubrication_single.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <numbers>

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define GYROCOMP_PAIR_KERNEL_AVX2 1
// GCC 12's AVX-512 headers fill "undefined" pass-through operands from an
// uninitialised variable (`__Y = __Y`), which -Wmaybe-uninitialized flags
// at every intrinsic that uses one; the warning is for the header's lines.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <immintrin.h>
#pragma GCC diagnostic pop
#else
#define GYROCOMP_PAIR_KERNEL_AVX2 0
#endif

// The lane code puts the intrinsics' vector types in templates (triple.h's
// Triple, lubrication_law.inc's arithmetic), which drops their may_alias
// attribute, as GCC warns; the lanes are never read through another type.
#pragma GCC diagnostic ignored "-Wignored-attributes"

namespace gyrocomp::core {

#if GYROCOMP_PAIR_KERNEL_AVX2

bool VectorPairKernelAvailable() {
  return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
}

int WidestPairKernelLanes() {
  if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq")) return 8;
  return VectorPairKernelAvailable() ? 4 : 0;
}

namespace {

static_assert(sizeof(Vec3) == 3 * sizeof(double));
static_assert(sizeof(HertzMindlinParams) == 4 * sizeof(double));


// The pairs the pre-pass found, a chunk at a time, so that the blocks then
// run back to back (a mispredicted range test in between would cost more
// than a pair). 128 touching pairs: their blocks fit in L1 (the wet step
// 2.5% faster than with 64, the dry one the same). 256 pairs in
// lubrication range (about 15 rows): the wet step ran 8% faster than with
// 64 (and 128 gained 5%, 512 no more than 256).
constexpr unsigned kChunk = 128;
constexpr unsigned kFluidChunk = 256;
constexpr int kMaxLanes = 8;
static_assert(kChunk % kMaxLanes == 0 && kFluidChunk % kMaxLanes == 0);

// Touching pairs, any rows; room past the end for a last block's idle lanes.
struct ContactHits {
  std::uint32_t i[kChunk + kMaxLanes], j[kChunk + kMaxLanes], k[kChunk + kMaxLanes];
  int count = 0;
};

// Pairs within lubrication range, in blocks of one row: a row's last block
// is padded to kLanes (repeating its first), so every block starts at a
// multiple of kLanes and holds the row's pairs n..n+kLanes-1 in range,
// n = 0 mod kLanes.
template <int kLanes>
struct FluidHits {
  // Room past the end for whole-vector stores (a row's padding: a whole
  // store of copies from inside its last block).
  std::uint32_t j[kFluidChunk + 2 * kMaxLanes];
  std::uint32_t row[kFluidChunk + kMaxLanes];  // per entry (the pre-pass stores a whole vector)
  int lanes[kFluidChunk / kLanes];             // pairs in the block (kLanes but at a row's end)
  int count = 0;                               // lanes used, padding included
  FluidHits() { std::fill(lanes, lanes + kFluidChunk / kLanes, kLanes); }
};

// A chunk's lubrication results: the blocks' lane l of pair h at h.
struct FluidResults {
  alignas(64) double force[3][kFluidChunk];
  alignas(64) double torque_i[3][kFluidChunk];
  alignas(64) double torque_j[3][kFluidChunk];
};

// A chunk's lubrication geometry and brackets, between the law's loops
// (fluid_lanes.inc).
struct FluidGeometry {
  alignas(64) double n[3][kFluidChunk];
  alignas(64) double gap[kFluidChunk];
  alignas(64) double r_star[kFluidChunk];
  alignas(64) double ai[kFluidChunk];
  alignas(64) double aj[kFluidChunk];
  alignas(64) double bracket[kFluidChunk];
};

// The contact stream's running row and totals, carried from block to block.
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
};

// The lubrication stream's current row: its four partial sums (lane l:
// the row's pairs n = l mod 4), whatever the block width.
constexpr int kRowSums = 4;
struct FluidSum {
  std::size_t row = SIZE_MAX;
  alignas(32) double force[3][kRowSums]{}, torque[3][kRowSums]{};
};

#define GYROCOMP_AVX2 [[gnu::target("avx2,fma"), gnu::always_inline]] inline

// The row sums in registers while a chunk's blocks are added.
struct RowSums {
  __m256d f[3], t[3];
};
GYROCOMP_AVX2 RowSums LoadRowSums(const FluidSum& s) {
  RowSums r;
  for (int c = 0; c < 3; ++c) {
    r.f[c] = _mm256_load_pd(s.force[c]);
    r.t[c] = _mm256_load_pd(s.torque[c]);
  }
  return r;
}
GYROCOMP_AVX2 void StoreRowSums(FluidSum& s, const RowSums& r) {
  for (int c = 0; c < 3; ++c) {
    _mm256_store_pd(s.force[c], r.f[c]);
    _mm256_store_pd(s.torque[c], r.t[c]);
  }
}
GYROCOMP_AVX2 RowSums ZeroRowSums() {
  RowSums r;
  for (int c = 0; c < 3; ++c) r.f[c] = r.t[c] = _mm256_setzero_pd();
  return r;
}
// Four lanes of a block's force and torque on i added to the sums.
GYROCOMP_AVX2 void AddToRowSums(RowSums& r, const double* fx, const double* fy, const double* fz,
                                const double* tx, const double* ty, const double* tz) {
  r.f[0] = _mm256_add_pd(r.f[0], _mm256_load_pd(fx));
  r.f[1] = _mm256_add_pd(r.f[1], _mm256_load_pd(fy));
  r.f[2] = _mm256_add_pd(r.f[2], _mm256_load_pd(fz));
  r.t[0] = _mm256_add_pd(r.t[0], _mm256_load_pd(tx));
  r.t[1] = _mm256_add_pd(r.t[1], _mm256_load_pd(ty));
  r.t[2] = _mm256_add_pd(r.t[2], _mm256_load_pd(tz));
}
// (s0 + s1) + (s2 + s3), as the scalar loop sums a row.
GYROCOMP_AVX2 double SumLanes(__m256d v) {
  const __m128d pairs = _mm_hadd_pd(_mm256_castpd256_pd128(v), _mm256_extractf128_pd(v, 1));
  return _mm_cvtsd_f64(_mm_add_sd(pairs, _mm_unpackhi_pd(pairs, pairs)));
}
// A lubrication row's end: its partial sums added to its particle.
GYROCOMP_AVX2 void AddRowSums(FluidLoad* fluid, std::size_t row, const RowSums& r) {
  fluid[row].force += Vec3{SumLanes(r.f[0]), SumLanes(r.f[1]), SumLanes(r.f[2])};
  fluid[row].torque += Vec3{SumLanes(r.t[0]), SumLanes(r.t[1]), SumLanes(r.t[2])};
}

}  // namespace

// ---- AVX2: four lanes ------------------------------------------------------
#pragma GCC push_options
#pragma GCC target("avx2,fma")
namespace avx2_lanes {
namespace {

#define GYROCOMP_LANES [[gnu::always_inline]] inline

using D = __m256d;
using M = __m256d;  // all bits set in a lane where true
constexpr int kLanes = 4;

GYROCOMP_LANES D Add(D a, D b) { return _mm256_add_pd(a, b); }
GYROCOMP_LANES D Sub(D a, D b) { return _mm256_sub_pd(a, b); }
GYROCOMP_LANES D Mul(D a, D b) { return _mm256_mul_pd(a, b); }
GYROCOMP_LANES D Fma(D a, D b, D c) { return _mm256_fmadd_pd(a, b, c); }   // a b + c
GYROCOMP_LANES D Fms(D a, D b, D c) { return _mm256_fmsub_pd(a, b, c); }   // a b - c
GYROCOMP_LANES D Fnma(D a, D b, D c) { return _mm256_fnmadd_pd(a, b, c); } // c - a b
// a b (+ c) where mask, else +0: Pick(Zero(), ..., mask)'s bits.
GYROCOMP_LANES D MulKeep(D a, D b, M mask) { return _mm256_and_pd(_mm256_mul_pd(a, b), mask); }
GYROCOMP_LANES D FmaKeep(D a, D b, D c, M mask) {
  return _mm256_and_pd(_mm256_fmadd_pd(a, b, c), mask);
}
GYROCOMP_LANES D Div(D a, D b) { return _mm256_div_pd(a, b); }
GYROCOMP_LANES D Set(double a) { return _mm256_set1_pd(a); }
GYROCOMP_LANES D Sqrt(D a) { return _mm256_sqrt_pd(a); }
GYROCOMP_LANES D Min(D a, D b) { return _mm256_min_pd(a, b); }
// a > b ? a : b, as the scalar code's tests pick (b where unordered or both zero).
GYROCOMP_LANES D Max(D a, D b) { return _mm256_max_pd(a, b); }
GYROCOMP_LANES D Negate(D a) { return _mm256_xor_pd(a, _mm256_set1_pd(-0.0)); }
GYROCOMP_LANES D Zero() { return _mm256_setzero_pd(); }
GYROCOMP_LANES M CmpLT(D a, D b) { return _mm256_cmp_pd(a, b, _CMP_LT_OQ); }
GYROCOMP_LANES M CmpGT(D a, D b) { return _mm256_cmp_pd(a, b, _CMP_GT_OQ); }
GYROCOMP_LANES M CmpLE(D a, D b) { return _mm256_cmp_pd(a, b, _CMP_LE_OQ); }
GYROCOMP_LANES M CmpNGE(D a, D b) { return _mm256_cmp_pd(a, b, _CMP_NGE_UQ); }
GYROCOMP_LANES M And(M a, M b) { return _mm256_and_pd(a, b); }
GYROCOMP_LANES M AndNot(M a, M b) { return _mm256_andnot_pd(a, b); }  // b and not a
// b where mask, else a.
GYROCOMP_LANES D Pick(D a, D b, M mask) { return _mm256_blendv_pd(a, b, mask); }
GYROCOMP_LANES int Bits(M mask) { return _mm256_movemask_pd(mask); }
GYROCOMP_LANES D LaneIndex() { return _mm256_set_pd(3.0, 2.0, 1.0, 0.0); }
GYROCOMP_LANES void Store(double* out, D a) { _mm256_store_pd(out, a); }
GYROCOMP_LANES D Load(const double* a) { return _mm256_loadu_pd(a); }

// x = 2^e m, m in [1, 2), as log_positive.h splits it.
GYROCOMP_LANES void SplitExponent(D x, D& m, D& e) {
  using namespace log_positive;
  const __m256i bits = _mm256_castpd_si256(x);
  m = _mm256_castsi256_pd(_mm256_or_si256(
      _mm256_and_si256(bits, _mm256_set1_epi64x(static_cast<long long>(kMantissaBits))),
      _mm256_set1_epi64x(static_cast<long long>(kExponentOfOne))));
  e = Sub(
      _mm256_castsi256_pd(_mm256_or_si256(
          _mm256_srli_epi64(bits, 52), _mm256_set1_epi64x(static_cast<long long>(kTwoPow52Bits)))),
      Set(kTwoPow52PlusBias));
}

// The Vec3s at four indices, as x, y and z columns (a masked load reads
// just the three doubles, also at the end of an array).
GYROCOMP_LANES void GatherColumns(const Vec3* a, const std::uint32_t* idx, D& x, D& y, D& z) {
  const __m256i xyz = _mm256_set_epi64x(0, -1, -1, -1);
  const __m256d r0 = _mm256_maskload_pd(&a[idx[0]].x, xyz);
  const __m256d r1 = _mm256_maskload_pd(&a[idx[1]].x, xyz);
  const __m256d r2 = _mm256_maskload_pd(&a[idx[2]].x, xyz);
  const __m256d r3 = _mm256_maskload_pd(&a[idx[3]].x, xyz);
  const __m256d x0x1z0z1 = _mm256_unpacklo_pd(r0, r1);
  const __m256d y0y1 = _mm256_unpackhi_pd(r0, r1);
  const __m256d x2x3z2z3 = _mm256_unpacklo_pd(r2, r3);
  const __m256d y2y3 = _mm256_unpackhi_pd(r2, r3);
  x = _mm256_permute2f128_pd(x0x1z0z1, x2x3z2z3, 0x20);
  y = _mm256_permute2f128_pd(y0y1, y2y3, 0x20);
  z = _mm256_permute2f128_pd(x0x1z0z1, x2x3z2z3, 0x31);
}
GYROCOMP_LANES D Gather(const double* a, const std::uint32_t* idx) {
  return _mm256_set_pd(a[idx[3]], a[idx[2]], a[idx[1]], a[idx[0]]);
}

// The contact constants of the lanes' pairs, one column per field.
struct Params {
  D youngs, shear, damping, friction;
};
GYROCOMP_LANES Params GatherParams(const HertzMindlinParams* const* p) {
  const __m256d r0 = _mm256_loadu_pd(&p[0]->effective_youngs);
  const __m256d r1 = _mm256_loadu_pd(&p[1]->effective_youngs);
  const __m256d r2 = _mm256_loadu_pd(&p[2]->effective_youngs);
  const __m256d r3 = _mm256_loadu_pd(&p[3]->effective_youngs);
  const __m256d e01b01 = _mm256_unpacklo_pd(r0, r1);
  const __m256d g01m01 = _mm256_unpackhi_pd(r0, r1);
  const __m256d e23b23 = _mm256_unpacklo_pd(r2, r3);
  const __m256d g23m23 = _mm256_unpackhi_pd(r2, r3);
  return {
      _mm256_permute2f128_pd(e01b01, e23b23, 0x20), _mm256_permute2f128_pd(g01m01, g23m23, 0x20),
      _mm256_permute2f128_pd(e01b01, e23b23, 0x31), _mm256_permute2f128_pd(g01m01, g23m23, 0x31)};
}

// A lubrication block's shares of its partners, lane by lane as a
// FluidLoad adds them: (-f, 0) and (t, 0), two four-by-four transposes.
struct PartnerLoads {
  D force[kLanes], torque[kLanes];
};
GYROCOMP_LANES void Transpose(D r0, D r1, D r2, D r3, D* lane) {
  const D t0 = _mm256_unpacklo_pd(r0, r1);  // r0[0] r1[0] r0[2] r1[2]
  const D t1 = _mm256_unpackhi_pd(r0, r1);  // r0[1] r1[1] r0[3] r1[3]
  const D t2 = _mm256_unpacklo_pd(r2, r3);
  const D t3 = _mm256_unpackhi_pd(r2, r3);
  lane[0] = _mm256_permute2f128_pd(t0, t2, 0x20);
  lane[1] = _mm256_permute2f128_pd(t1, t3, 0x20);
  lane[2] = _mm256_permute2f128_pd(t0, t2, 0x31);
  lane[3] = _mm256_permute2f128_pd(t1, t3, 0x31);
}
// Four 32-byte records (`stride` doubles apart from base) at idx, as four
// columns: an aligned load per lane and a four-by-four transpose.
GYROCOMP_LANES void GatherQuads(const double* base, std::size_t stride, const std::uint32_t* idx,
                                D& c0, D& c1, D& c2, D& c3) {
  D column[4];
  Transpose(_mm256_load_pd(base + stride * idx[0]), _mm256_load_pd(base + stride * idx[1]),
            _mm256_load_pd(base + stride * idx[2]), _mm256_load_pd(base + stride * idx[3]),
            column);
  c0 = column[0];
  c1 = column[1];
  c2 = column[2];
  c3 = column[3];
}
GYROCOMP_LANES void PartnerShares(const double* fx, const double* fy, const double* fz,
                                  const double* tx, const double* ty, const double* tz,
                                  PartnerLoads& p) {
  Transpose(Negate(Load(fx)), Negate(Load(fy)), Negate(Load(fz)), Zero(), p.force);
  Transpose(Load(tx), Load(ty), Load(tz), Zero(), p.torque);
}
// Lane l's share added to its partner's load.
GYROCOMP_LANES void AddShare(FluidLoad& to, const PartnerLoads& p, int l) {
  double* f = &to.force.x;
  double* t = &to.torque.x;
  _mm256_store_pd(f, _mm256_add_pd(_mm256_load_pd(f), p.force[l]));
  _mm256_store_pd(t, _mm256_add_pd(_mm256_load_pd(t), p.torque[l]));
}

// The pre-pass's entry indices, a block width at a time: four in an SSE
// register, compressed with a pshufb table.
using Ids = __m128i;
constexpr unsigned kIdsStored = 4;  // entries one store of Ids writes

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

GYROCOMP_LANES void StoreSelected(std::uint32_t* out, Ids lanes, int mask) {
  const __m128i control = _mm_load_si128(reinterpret_cast<const __m128i*>(kCompress.control[mask]));
  _mm_storeu_si128(reinterpret_cast<__m128i*>(out), _mm_shuffle_epi8(lanes, control));
}
GYROCOMP_LANES void StoreIds(std::uint32_t* out, Ids v) {
  _mm_storeu_si128(reinterpret_cast<__m128i*>(out), v);
}
GYROCOMP_LANES Ids Splat(std::uint32_t v) { return _mm_set1_epi32(static_cast<int>(v)); }
GYROCOMP_LANES Ids EntryIds(std::uint32_t k) {
  return _mm_add_epi32(Splat(k), _mm_set_epi32(3, 2, 1, 0));
}
// The next n <= kLanes partners, also to j for the gathers; idle lanes
// repeat the first (their results are masked off).
GYROCOMP_LANES Ids LoadPartners(const std::uint32_t* partners, unsigned n, std::uint32_t* j) {
  if (n == kLanes) {
    const Ids v = _mm_loadu_si128(reinterpret_cast<const __m128i*>(partners));
    _mm_store_si128(reinterpret_cast<__m128i*>(j), v);
    return v;
  }
  for (unsigned l = 0; l < kLanes; ++l) j[l] = partners[l < n ? l : 0];
  return _mm_load_si128(reinterpret_cast<const __m128i*>(j));
}

namespace lanes_base = avx2_lanes;
#include "twin_lanes.inc"
// The single-precision lubrication block's float lanes: eight, two blocks.
namespace single {
using F = __m256;
using FM = __m256;  // all bits set in a lane where true
GYROCOMP_LANES F Add(F a, F b) { return _mm256_add_ps(a, b); }
GYROCOMP_LANES F Sub(F a, F b) { return _mm256_sub_ps(a, b); }
GYROCOMP_LANES F Mul(F a, F b) { return _mm256_mul_ps(a, b); }
GYROCOMP_LANES F Div(F a, F b) { return _mm256_div_ps(a, b); }
GYROCOMP_LANES F Fma(F a, F b, F c) { return _mm256_fmadd_ps(a, b, c); }
GYROCOMP_LANES F Fms(F a, F b, F c) { return _mm256_fmsub_ps(a, b, c); }
GYROCOMP_LANES F Fnma(F a, F b, F c) { return _mm256_fnmadd_ps(a, b, c); }
GYROCOMP_LANES F MulKeep(F a, F b, FM m) { return _mm256_and_ps(_mm256_mul_ps(a, b), m); }
GYROCOMP_LANES F FmaKeep(F a, F b, F c, FM m) { return _mm256_and_ps(_mm256_fmadd_ps(a, b, c), m); }
GYROCOMP_LANES F Sqrt(F a) { return _mm256_sqrt_ps(a); }
GYROCOMP_LANES F Max(F a, F b) { return _mm256_max_ps(a, b); }
GYROCOMP_LANES F Negate(F a) { return _mm256_xor_ps(a, _mm256_set1_ps(-0.0f)); }
GYROCOMP_LANES F Set(float a) { return _mm256_set1_ps(a); }
GYROCOMP_LANES F Zero() { return _mm256_setzero_ps(); }
GYROCOMP_LANES FM CmpGT(F a, F b) { return _mm256_cmp_ps(a, b, _CMP_GT_OQ); }
GYROCOMP_LANES FM CmpNGE(F a, F b) { return _mm256_cmp_ps(a, b, _CMP_NGE_UQ); }
GYROCOMP_LANES FM And(FM a, FM b) { return _mm256_and_ps(a, b); }
GYROCOMP_LANES F Pick(F a, F b, FM m) { return _mm256_blendv_ps(a, b, m); }
// x = 2^e m, m in [1, 2), as lubrication_single.h splits it.
GYROCOMP_LANES void SplitExponent(F x, F& m, F& e) {
  using namespace log_single;
  const __m256i bits = _mm256_castps_si256(x);
  m = _mm256_castsi256_ps(
      _mm256_or_si256(_mm256_and_si256(bits, _mm256_set1_epi32(static_cast<int>(kMantissaBits))),
                      _mm256_set1_epi32(static_cast<int>(kExponentOfOne))));
  e = Sub(_mm256_castsi256_ps(_mm256_or_si256(_mm256_srli_epi32(bits, 23),
                                              _mm256_set1_epi32(static_cast<int>(kTwoPow23Bits)))),
          Set(kTwoPow23PlusBias));
}
// Twin's two blocks of doubles as one vector of floats (rounded to
// nearest, as static_cast<float> rounds), and back (exactly).
GYROCOMP_LANES F Narrow(twin::D a) {
  return _mm256_set_m128(_mm256_cvtpd_ps(a.hi), _mm256_cvtpd_ps(a.lo));
}
GYROCOMP_LANES twin::D Widen(F a) {
  return {_mm256_cvtps_pd(_mm256_castps256_ps128(a)), _mm256_cvtps_pd(_mm256_extractf128_ps(a, 1))};
}
// The lanes of the two blocks that hold pairs.
GYROCOMP_LANES FM RealLanes(const int* lanes) {
  const F count = _mm256_set_ps(static_cast<float>(lanes[1]), static_cast<float>(lanes[1]),
                                static_cast<float>(lanes[1]), static_cast<float>(lanes[1]),
                                static_cast<float>(lanes[0]), static_cast<float>(lanes[0]),
                                static_cast<float>(lanes[0]), static_cast<float>(lanes[0]));
  return _mm256_cmp_ps(_mm256_set_ps(3.0f, 2.0f, 1.0f, 0.0f, 3.0f, 2.0f, 1.0f, 0.0f), count,
                       _CMP_LT_OQ);
}
#include "fluid_lanes_single.inc"
}  // namespace single
#include "pair_lanes.inc"

// Dry: a pre-pass tests each list entry's range without a data-dependent
// branch and collects the touching pairs for the contact blocks.
template <void (*ComputeContacts)(const PairKernelInput&, ContactHits&, ContactSum&)>
void DryPass(const PairKernelInput& in, std::size_t row_begin, std::size_t row_end,
             ContactSum& contact_sum) {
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
        ComputeContacts(in, contacts, contact_sum);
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
  ComputeContacts(in, contacts, contact_sum);
}

#undef GYROCOMP_LANES
}  // namespace
}  // namespace avx2_lanes
#pragma GCC pop_options

// ---- AVX-512: eight lanes --------------------------------------------------
#pragma GCC push_options
#pragma GCC target("avx512f,avx512dq,fma")
namespace avx512_lanes {
namespace {

#define GYROCOMP_LANES [[gnu::always_inline]] inline

using D = __m512d;
using M = __mmask8;  // bit l set where lane l is true
constexpr int kLanes = 8;

GYROCOMP_LANES D Add(D a, D b) { return _mm512_add_pd(a, b); }
GYROCOMP_LANES D Sub(D a, D b) { return _mm512_sub_pd(a, b); }
GYROCOMP_LANES D Mul(D a, D b) { return _mm512_mul_pd(a, b); }
GYROCOMP_LANES D Fma(D a, D b, D c) { return _mm512_fmadd_pd(a, b, c); }   // a b + c
GYROCOMP_LANES D Fms(D a, D b, D c) { return _mm512_fmsub_pd(a, b, c); }   // a b - c
GYROCOMP_LANES D Fnma(D a, D b, D c) { return _mm512_fnmadd_pd(a, b, c); } // c - a b
// a b (+ c) where mask, else +0, in one instruction.
GYROCOMP_LANES D MulKeep(D a, D b, M mask) { return _mm512_maskz_mul_pd(mask, a, b); }
GYROCOMP_LANES D FmaKeep(D a, D b, D c, M mask) { return _mm512_maskz_fmadd_pd(mask, a, b, c); }
GYROCOMP_LANES D Div(D a, D b) { return _mm512_div_pd(a, b); }
GYROCOMP_LANES D Set(double a) { return _mm512_set1_pd(a); }
GYROCOMP_LANES D Sqrt(D a) { return _mm512_sqrt_pd(a); }
GYROCOMP_LANES D Min(D a, D b) { return _mm512_min_pd(a, b); }
// a > b ? a : b, as the scalar code's tests pick (b where unordered or both zero).
GYROCOMP_LANES D Max(D a, D b) { return _mm512_max_pd(a, b); }
GYROCOMP_LANES D Negate(D a) { return _mm512_xor_pd(a, _mm512_set1_pd(-0.0)); }
GYROCOMP_LANES D Zero() { return _mm512_setzero_pd(); }
GYROCOMP_LANES M CmpLT(D a, D b) { return _mm512_cmp_pd_mask(a, b, _CMP_LT_OQ); }
GYROCOMP_LANES M CmpGT(D a, D b) { return _mm512_cmp_pd_mask(a, b, _CMP_GT_OQ); }
GYROCOMP_LANES M CmpLE(D a, D b) { return _mm512_cmp_pd_mask(a, b, _CMP_LE_OQ); }
GYROCOMP_LANES M CmpNGE(D a, D b) { return _mm512_cmp_pd_mask(a, b, _CMP_NGE_UQ); }
GYROCOMP_LANES M And(M a, M b) { return _kand_mask8(a, b); }
GYROCOMP_LANES M AndNot(M a, M b) { return _kandn_mask8(a, b); }  // b and not a
// b where mask, else a.
GYROCOMP_LANES D Pick(D a, D b, M mask) { return _mm512_mask_blend_pd(mask, a, b); }
GYROCOMP_LANES int Bits(M mask) { return static_cast<int>(_cvtmask8_u32(mask)); }
GYROCOMP_LANES D LaneIndex() { return _mm512_set_pd(7.0, 6.0, 5.0, 4.0, 3.0, 2.0, 1.0, 0.0); }
GYROCOMP_LANES void Store(double* out, D a) { _mm512_store_pd(out, a); }
GYROCOMP_LANES D Load(const double* a) { return _mm512_loadu_pd(a); }

// x = 2^e m, m in [1, 2), as log_positive.h splits it.
GYROCOMP_LANES void SplitExponent(D x, D& m, D& e) {
  using namespace log_positive;
  const __m512i bits = _mm512_castpd_si512(x);
  m = _mm512_castsi512_pd(_mm512_or_si512(
      _mm512_and_si512(bits, _mm512_set1_epi64(static_cast<long long>(kMantissaBits))),
      _mm512_set1_epi64(static_cast<long long>(kExponentOfOne))));
  e = Sub(
      _mm512_castsi512_pd(_mm512_or_si512(
          _mm512_srli_epi64(bits, 52), _mm512_set1_epi64(static_cast<long long>(kTwoPow52Bits)))),
      Set(kTwoPow52PlusBias));
}

GYROCOMP_LANES D Join(__m256d low, __m256d high) {
  return _mm512_insertf64x4(_mm512_castpd256_pd512(low), high, 1);
}

// The Vec3s at eight indices, as x, y and z columns: two four-lane gathers.
GYROCOMP_LANES void GatherColumns(const Vec3* a, const std::uint32_t* idx, D& x, D& y, D& z) {
  __m256d x0, y0, z0, x1, y1, z1;
  avx2_lanes::GatherColumns(a, idx, x0, y0, z0);
  avx2_lanes::GatherColumns(a, idx + 4, x1, y1, z1);
  x = Join(x0, x1);
  y = Join(y0, y1);
  z = Join(z0, z1);
}
GYROCOMP_LANES D Gather(const double* a, const std::uint32_t* idx) {
  return Join(avx2_lanes::Gather(a, idx), avx2_lanes::Gather(a, idx + 4));
}

// Eight 32-byte records (`stride` doubles apart from base) at idx, as four
// columns: an aligned load per lane, the rows joined in the order 0 2, 1 3,
// 4 6, 5 7, so that unpacking pairs of rows and then picking 128-bit
// quarters puts the lanes in order.
GYROCOMP_LANES void GatherQuads(const double* base, std::size_t stride, const std::uint32_t* idx,
                                D& c0, D& c1, D& c2, D& c3) {
  auto row = [&](int l) { return _mm256_load_pd(base + stride * idx[l]); };
  const D a0 = Join(row(0), row(2)), a1 = Join(row(1), row(3));
  const D a2 = Join(row(4), row(6)), a3 = Join(row(5), row(7));
  // t0: c0 of rows 0 1 | c2 of rows 0 1 | c0 of rows 2 3 | c2 of rows 2 3.
  const D t0 = _mm512_unpacklo_pd(a0, a1), t1 = _mm512_unpackhi_pd(a0, a1);
  const D t2 = _mm512_unpacklo_pd(a2, a3), t3 = _mm512_unpackhi_pd(a2, a3);
  c0 = _mm512_shuffle_f64x2(t0, t2, 0x88);
  c1 = _mm512_shuffle_f64x2(t1, t3, 0x88);
  c2 = _mm512_shuffle_f64x2(t0, t2, 0xdd);
  c3 = _mm512_shuffle_f64x2(t1, t3, 0xdd);
}

// The contact constants of the lanes' pairs, one column per field.
struct Params {
  D youngs, shear, damping, friction;
};
GYROCOMP_LANES Params GatherParams(const HertzMindlinParams* const* p) {
  const avx2_lanes::Params low = avx2_lanes::GatherParams(p);
  const avx2_lanes::Params high = avx2_lanes::GatherParams(p + 4);
  return {Join(low.youngs, high.youngs), Join(low.shear, high.shear),
          Join(low.damping, high.damping), Join(low.friction, high.friction)};
}

// A lubrication block's shares of its partners, lane by lane as a
// FluidLoad adds them: (-f, 0, t, 0), an eight-by-eight transpose.
struct PartnerLoads {
  D lane[kLanes];
};
GYROCOMP_LANES void PartnerShares(const double* fx, const double* fy, const double* fz,
                                  const double* tx, const double* ty, const double* tz,
                                  PartnerLoads& p) {
  const D r0 = Negate(Load(fx)), r1 = Negate(Load(fy)), r2 = Negate(Load(fz)), r3 = Zero();
  const D r4 = Load(tx), r5 = Load(ty), r6 = Load(tz), r7 = Zero();
  // Pairs of rows: t0 = r0[0] r1[0] | r0[2] r1[2] | r0[4] r1[4] | r0[6] r1[6].
  const D t0 = _mm512_unpacklo_pd(r0, r1), t1 = _mm512_unpackhi_pd(r0, r1);
  const D t2 = _mm512_unpacklo_pd(r2, r3), t3 = _mm512_unpackhi_pd(r2, r3);
  const D t4 = _mm512_unpacklo_pd(r4, r5), t5 = _mm512_unpackhi_pd(r4, r5);
  const D t6 = _mm512_unpacklo_pd(r6, r7), t7 = _mm512_unpackhi_pd(r6, r7);
  // Quarters: u0 = lanes 0 and 4 of rows 0-3, u1 lanes 1 and 5, ...
  const D u0 = _mm512_shuffle_f64x2(t0, t2, 0x88), u2 = _mm512_shuffle_f64x2(t0, t2, 0xdd);
  const D u1 = _mm512_shuffle_f64x2(t1, t3, 0x88), u3 = _mm512_shuffle_f64x2(t1, t3, 0xdd);
  const D v0 = _mm512_shuffle_f64x2(t4, t6, 0x88), v2 = _mm512_shuffle_f64x2(t4, t6, 0xdd);
  const D v1 = _mm512_shuffle_f64x2(t5, t7, 0x88), v3 = _mm512_shuffle_f64x2(t5, t7, 0xdd);
  p.lane[0] = _mm512_shuffle_f64x2(u0, v0, 0x88);
  p.lane[4] = _mm512_shuffle_f64x2(u0, v0, 0xdd);
  p.lane[1] = _mm512_shuffle_f64x2(u1, v1, 0x88);
  p.lane[5] = _mm512_shuffle_f64x2(u1, v1, 0xdd);
  p.lane[2] = _mm512_shuffle_f64x2(u2, v2, 0x88);
  p.lane[6] = _mm512_shuffle_f64x2(u2, v2, 0xdd);
  p.lane[3] = _mm512_shuffle_f64x2(u3, v3, 0x88);
  p.lane[7] = _mm512_shuffle_f64x2(u3, v3, 0xdd);
}
// Lane l's share added to its partner's load: one cache line.
GYROCOMP_LANES void AddShare(FluidLoad& to, const PartnerLoads& p, int l) {
  double* q = &to.force.x;
  _mm512_store_pd(q, _mm512_add_pd(_mm512_load_pd(q), p.lane[l]));
}

// The pre-pass's entry indices: eight in the low half of a 16-lane
// register, compressed in the register and stored whole (a compress
// straight to memory is slow).
using Ids = __m512i;
constexpr unsigned kIdsStored = 16;  // entries one store of Ids writes

GYROCOMP_LANES void StoreIds(std::uint32_t* out, Ids v) { _mm512_storeu_si512(out, v); }
GYROCOMP_LANES void StoreSelected(std::uint32_t* out, Ids v, int mask) {
  StoreIds(out, _mm512_maskz_compress_epi32(static_cast<__mmask16>(mask), v));
}
GYROCOMP_LANES Ids Splat(std::uint32_t v) { return _mm512_set1_epi32(static_cast<int>(v)); }
GYROCOMP_LANES Ids EntryIds(std::uint32_t k) {
  return _mm512_add_epi32(Splat(k),
                          _mm512_set_epi32(15, 14, 13, 12, 11, 10, 9, 8, 7, 6, 5, 4, 3, 2, 1, 0));
}
// The next n <= kLanes partners, also to j for the gathers; idle lanes
// read particle 0 (a real index; their results are masked off).
GYROCOMP_LANES Ids LoadPartners(const std::uint32_t* partners, unsigned n, std::uint32_t* j) {
  const Ids v = _mm512_maskz_loadu_epi32(static_cast<__mmask16>((1u << n) - 1u), partners);
  _mm256_store_si256(reinterpret_cast<__m256i*>(j), _mm512_castsi512_si256(v));
  return v;
}

namespace lanes_base = avx512_lanes;
#include "twin_lanes.inc"
// The single-precision lubrication block's float lanes: sixteen, two blocks.
namespace single {
using F = __m512;
using FM = __mmask16;  // bit l set where lane l is true
GYROCOMP_LANES F Add(F a, F b) { return _mm512_add_ps(a, b); }
GYROCOMP_LANES F Sub(F a, F b) { return _mm512_sub_ps(a, b); }
GYROCOMP_LANES F Mul(F a, F b) { return _mm512_mul_ps(a, b); }
GYROCOMP_LANES F Div(F a, F b) { return _mm512_div_ps(a, b); }
GYROCOMP_LANES F Fma(F a, F b, F c) { return _mm512_fmadd_ps(a, b, c); }
GYROCOMP_LANES F Fms(F a, F b, F c) { return _mm512_fmsub_ps(a, b, c); }
GYROCOMP_LANES F Fnma(F a, F b, F c) { return _mm512_fnmadd_ps(a, b, c); }
GYROCOMP_LANES F MulKeep(F a, F b, FM m) { return _mm512_maskz_mul_ps(m, a, b); }
GYROCOMP_LANES F FmaKeep(F a, F b, F c, FM m) { return _mm512_maskz_fmadd_ps(m, a, b, c); }
GYROCOMP_LANES F Sqrt(F a) { return _mm512_sqrt_ps(a); }
GYROCOMP_LANES F Max(F a, F b) { return _mm512_max_ps(a, b); }
GYROCOMP_LANES F Negate(F a) { return _mm512_xor_ps(a, _mm512_set1_ps(-0.0f)); }
GYROCOMP_LANES F Set(float a) { return _mm512_set1_ps(a); }
GYROCOMP_LANES F Zero() { return _mm512_setzero_ps(); }
GYROCOMP_LANES FM CmpGT(F a, F b) { return _mm512_cmp_ps_mask(a, b, _CMP_GT_OQ); }
GYROCOMP_LANES FM CmpNGE(F a, F b) { return _mm512_cmp_ps_mask(a, b, _CMP_NGE_UQ); }
GYROCOMP_LANES FM And(FM a, FM b) { return _kand_mask16(a, b); }
GYROCOMP_LANES F Pick(F a, F b, FM m) { return _mm512_mask_blend_ps(m, a, b); }
// x = 2^e m, m in [1, 2), as lubrication_single.h splits it.
GYROCOMP_LANES void SplitExponent(F x, F& m, F& e) {
  using namespace log_single;
  const __m512i bits = _mm512_castps_si512(x);
  m = _mm512_castsi512_ps(
      _mm512_or_si512(_mm512_and_si512(bits, _mm512_set1_epi32(static_cast<int>(kMantissaBits))),
                      _mm512_set1_epi32(static_cast<int>(kExponentOfOne))));
  e = Sub(_mm512_castsi512_ps(_mm512_or_si512(_mm512_srli_epi32(bits, 23),
                                              _mm512_set1_epi32(static_cast<int>(kTwoPow23Bits)))),
          Set(kTwoPow23PlusBias));
}
// Twin's two blocks of doubles as one vector of floats (rounded to
// nearest, as static_cast<float> rounds), and back (exactly).
GYROCOMP_LANES F Narrow(twin::D a) {
  return _mm512_insertf32x8(_mm512_castps256_ps512(_mm512_cvtpd_ps(a.lo)), _mm512_cvtpd_ps(a.hi),
                            1);
}
GYROCOMP_LANES twin::D Widen(F a) {
  return {_mm512_cvtps_pd(_mm512_castps512_ps256(a)), _mm512_cvtps_pd(_mm512_extractf32x8_ps(a, 1))};
}
// The lanes of the two blocks that hold pairs.
GYROCOMP_LANES FM RealLanes(const int* lanes) {
  const __mmask16 low = static_cast<__mmask16>((1u << lanes[0]) - 1u);
  const __mmask16 high = static_cast<__mmask16>(((1u << lanes[1]) - 1u) << 8);
  return static_cast<FM>(low | high);
}
#include "fluid_lanes_single.inc"
}  // namespace single
#include "pair_lanes.inc"

#undef GYROCOMP_LANES
}  // namespace
}  // namespace avx512_lanes
#pragma GCC pop_options

namespace {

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

// The pass at the width asked for; kSpill as in AddContacts.
template <bool kSpill>
void Pass(const PairKernelInput& in, std::size_t row_begin, std::size_t row_end,
          ContactSum& contact_sum) {
  const bool wide = in.lanes == 8;
  if (in.lubrication.enabled()) {
    if (wide) {
      avx512_lanes::WetPass<kSpill>(in, row_begin, row_end, contact_sum);
    } else {
      avx2_lanes::WetPass<kSpill>(in, row_begin, row_end, contact_sum);
    }
  } else if (wide) {
    avx2_lanes::DryPass<avx512_lanes::ComputeContactHits<kSpill>>(in, row_begin, row_end,
                                                                  contact_sum);
  } else {
    avx2_lanes::DryPass<avx2_lanes::ComputeContactHits<kSpill>>(in, row_begin, row_end,
                                                                contact_sum);
  }
}

}  // namespace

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
  if (in.spill.force != nullptr) {
    Pass<true>(in, row_begin, row_end, contact_sum);
  } else {
    Pass<false>(in, row_begin, row_end, contact_sum);
  }
  ClearOpened(in, *open);
  contact_sum.Flush(in);
  totals = contact_sum.totals;
}

void ComputeWallContactsVector(const WallKernelInput& in, WallContactBatch& batch,
                               WallKernelTotals& totals) {
  if (in.lanes == 8) {
    avx512_lanes::ComputeWallBatch(in, batch, totals);
  } else {
    avx2_lanes::ComputeWallBatch(in, batch, totals);
  }
}

#undef GYROCOMP_AVX2

#else  // no vector kernel in this build

bool VectorPairKernelAvailable() { return false; }
int WidestPairKernelLanes() { return 0; }
void ComputePairForcesVector(const PairKernelInput&, std::size_t, std::size_t, PairKernelTotals&) {}
void ComputeWallContactsVector(const WallKernelInput&, WallContactBatch&, WallKernelTotals&) {}

#endif

}  // namespace gyrocomp::core
