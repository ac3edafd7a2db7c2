// Two vectors of the includer's width as one of twice the lanes, in the
// namespace `twin`, for the lubrication blocks (fluid_lanes.inc): each
// operation is done on one half and then the other, so that two blocks'
// chains of dependent operations run side by side. A lubrication block is
// one long chain (a root, three divisions, the log's series) and the CPU's
// window holds little more than one block, so one block at a time waits on
// it: two interleaved ran the wet step 4-5% faster (N = 5000, 100 cP: 155
// against 162 ns per particle-step at eight lanes, 240 against 250 at
// four). Each lane does the same operations as at the base width: the
// same bits.
//
// The includer defines the base width's D, M, kLanes and primitives, and
// `lanes_base`, its namespace. No include guard: included once per width.

namespace twin {

using Half = D;
using HalfMask = M;
constexpr int kHalf = kLanes;

struct D {
  Half lo, hi;
};
struct M {
  HalfMask lo, hi;
};
constexpr int kLanes = 2 * kHalf;

GYROCOMP_LANES D Add(D a, D b) { return {lanes_base::Add(a.lo, b.lo), lanes_base::Add(a.hi, b.hi)}; }
GYROCOMP_LANES D Sub(D a, D b) { return {lanes_base::Sub(a.lo, b.lo), lanes_base::Sub(a.hi, b.hi)}; }
GYROCOMP_LANES D Mul(D a, D b) { return {lanes_base::Mul(a.lo, b.lo), lanes_base::Mul(a.hi, b.hi)}; }
GYROCOMP_LANES D Div(D a, D b) { return {lanes_base::Div(a.lo, b.lo), lanes_base::Div(a.hi, b.hi)}; }
GYROCOMP_LANES D Max(D a, D b) { return {lanes_base::Max(a.lo, b.lo), lanes_base::Max(a.hi, b.hi)}; }
GYROCOMP_LANES D Fma(D a, D b, D c) {
  return {lanes_base::Fma(a.lo, b.lo, c.lo), lanes_base::Fma(a.hi, b.hi, c.hi)};
}
GYROCOMP_LANES D Fms(D a, D b, D c) {
  return {lanes_base::Fms(a.lo, b.lo, c.lo), lanes_base::Fms(a.hi, b.hi, c.hi)};
}
GYROCOMP_LANES D Fnma(D a, D b, D c) {
  return {lanes_base::Fnma(a.lo, b.lo, c.lo), lanes_base::Fnma(a.hi, b.hi, c.hi)};
}
GYROCOMP_LANES D MulKeep(D a, D b, M m) {
  return {lanes_base::MulKeep(a.lo, b.lo, m.lo), lanes_base::MulKeep(a.hi, b.hi, m.hi)};
}
GYROCOMP_LANES D FmaKeep(D a, D b, D c, M m) {
  return {lanes_base::FmaKeep(a.lo, b.lo, c.lo, m.lo),
          lanes_base::FmaKeep(a.hi, b.hi, c.hi, m.hi)};
}
GYROCOMP_LANES D Sqrt(D a) { return {lanes_base::Sqrt(a.lo), lanes_base::Sqrt(a.hi)}; }
GYROCOMP_LANES D Negate(D a) { return {lanes_base::Negate(a.lo), lanes_base::Negate(a.hi)}; }
GYROCOMP_LANES D Set(double a) { return {lanes_base::Set(a), lanes_base::Set(a)}; }
GYROCOMP_LANES D Zero() { return {lanes_base::Zero(), lanes_base::Zero()}; }
GYROCOMP_LANES M CmpLT(D a, D b) { return {lanes_base::CmpLT(a.lo, b.lo), lanes_base::CmpLT(a.hi, b.hi)}; }
GYROCOMP_LANES M CmpGT(D a, D b) { return {lanes_base::CmpGT(a.lo, b.lo), lanes_base::CmpGT(a.hi, b.hi)}; }
GYROCOMP_LANES M CmpNGE(D a, D b) {
  return {lanes_base::CmpNGE(a.lo, b.lo), lanes_base::CmpNGE(a.hi, b.hi)};
}
GYROCOMP_LANES M CmpLE(D a, D b) { return {lanes_base::CmpLE(a.lo, b.lo), lanes_base::CmpLE(a.hi, b.hi)}; }
GYROCOMP_LANES M And(M a, M b) { return {lanes_base::And(a.lo, b.lo), lanes_base::And(a.hi, b.hi)}; }
GYROCOMP_LANES M AndNot(M a, M b) {
  return {lanes_base::AndNot(a.lo, b.lo), lanes_base::AndNot(a.hi, b.hi)};
}
GYROCOMP_LANES int Bits(M m) { return lanes_base::Bits(m.lo) | (lanes_base::Bits(m.hi) << kHalf); }
GYROCOMP_LANES D Pick(D a, D b, M m) {
  return {lanes_base::Pick(a.lo, b.lo, m.lo), lanes_base::Pick(a.hi, b.hi, m.hi)};
}
GYROCOMP_LANES void SplitExponent(D x, D& m, D& e) {
  lanes_base::SplitExponent(x.lo, m.lo, e.lo);
  lanes_base::SplitExponent(x.hi, m.hi, e.hi);
}
GYROCOMP_LANES D Load(const double* a) { return {lanes_base::Load(a), lanes_base::Load(a + kHalf)}; }
GYROCOMP_LANES void Store(double* out, D a) {
  lanes_base::Store(out, a.lo);
  lanes_base::Store(out + kHalf, a.hi);
}
GYROCOMP_LANES void GatherQuads(const double* base, std::size_t stride, const std::uint32_t* idx,
                                D& c0, D& c1, D& c2, D& c3) {
  lanes_base::GatherQuads(base, stride, idx, c0.lo, c1.lo, c2.lo, c3.lo);
  lanes_base::GatherQuads(base, stride, idx + kHalf, c0.hi, c1.hi, c2.hi, c3.hi);
}

#include "lane_vectors.inc"
#include "lane_arithmetic.inc"

// Two rows' blocks: the first row's particle in the low lanes, the
// second's in the high ones (row holds one row per entry; lanes, each
// block's real pairs).
GYROCOMP_LANES void BlockRows(const PairKernelInput& in, const std::uint32_t* row,
                              const int* lanes, BlockRow& r) {
  const LaneSite& s0 = in.site[row[0]];
  const LaneSite& s1 = in.site[row[kHalf]];
  const LaneDamper& d0 = in.damper[row[0]];
  const LaneDamper& d1 = in.damper[row[kHalf]];
  auto both = [](double a, double b) { return D{lanes_base::Set(a), lanes_base::Set(b)}; };
  r.x = {both(s0.x.x, s1.x.x), both(s0.x.y, s1.x.y), both(s0.x.z, s1.x.z)};
  r.radius = both(s0.radius, s1.radius);
  r.v = {both(d0.v.x, d1.v.x), both(d0.v.y, d1.v.y), both(d0.v.z, d1.v.z)};
  r.w = {both(d0.w.x, d1.w.x), both(d0.w.y, d1.w.y), both(d0.w.z, d1.w.z)};
  const Half index = lanes_base::LaneIndex();
  r.real = {lanes_base::CmpLT(index, lanes_base::Set(lanes[0])),
            lanes_base::CmpLT(index, lanes_base::Set(lanes[1]))};
}

#include "fluid_lanes.inc"

}  // namespace twin
