// The lane code both kinds of vector block share: three-vectors of lanes
// (triple.h's Triple), the packed records' gathers, columns of results,
// and a pair's geometry. Included by pair_lanes.inc for its width
// and by twin_lanes.inc for twice that width, after the includer has
// defined D, M, kLanes and the primitives pair_lanes.inc lists. No include
// guard: included once per width.

using V3 = Triple<D>;

GYROCOMP_LANES V3 Add(const V3& a, const V3& b) {
  return {Add(a.x, b.x), Add(a.y, b.y), Add(a.z, b.z)};
}
GYROCOMP_LANES V3 Sub(const V3& a, const V3& b) {
  return {Sub(a.x, b.x), Sub(a.y, b.y), Sub(a.z, b.z)};
}
GYROCOMP_LANES V3 Mul(const V3& a, D s) { return {Mul(a.x, s), Mul(a.y, s), Mul(a.z, s)}; }
GYROCOMP_LANES D Dot(const V3& a, const V3& b) {
  return Add(Add(Mul(a.x, b.x), Mul(a.y, b.y)), Mul(a.z, b.z));
}
GYROCOMP_LANES V3 Cross(const V3& a, const V3& b) {
  return {Sub(Mul(a.y, b.z), Mul(a.z, b.y)), Sub(Mul(a.z, b.x), Mul(a.x, b.z)),
          Sub(Mul(a.x, b.y), Mul(a.y, b.x))};
}
GYROCOMP_LANES V3 Pick(const V3& a, const V3& b, M mask) {
  return {Pick(a.x, b.x, mask), Pick(a.y, b.y, mask), Pick(a.z, b.z, mask)};
}
GYROCOMP_LANES V3 Zero3() { return {Zero(), Zero(), Zero()}; }
GYROCOMP_LANES V3 Broadcast(const Vec3& v) { return {Set(v.x), Set(v.y), Set(v.z)}; }

// Position and radius, and the damper velocities, from the packed records
// (lane_records.h): the same values as the four arrays' gathers.
GYROCOMP_LANES void GatherSites(const LaneSite* s, const std::uint32_t* idx, V3& x, D& r) {
  GatherQuads(&s[0].x.x, 4, idx, x.x, x.y, x.z, r);
}
GYROCOMP_LANES void GatherDampers(const LaneDamper* d, const std::uint32_t* idx, V3& v, V3& w) {
  D pad;
  GatherQuads(&d[0].v.x, 8, idx, v.x, v.y, v.z, pad);
  GatherQuads(&d[0].w.x, 8, idx, w.x, w.y, w.z, pad);
}

struct Columns {
  alignas(64) double x[kLanes], y[kLanes], z[kLanes];
};
GYROCOMP_LANES void Store(Columns& c, const V3& v) {
  Store(c.x, v.x);
  Store(c.y, v.y);
  Store(c.z, v.z);
}
inline Vec3 Lane(const Columns& c, int l) { return {c.x[l], c.y[l], c.z[l]}; }

// The geometry of a block's pairs.
struct Geometry {
  V3 n;
  D overlap, r_star, ri, rj;
};
GYROCOMP_LANES Geometry PairGeometry(const V3& xi, const V3& xj, D ri, D rj) {
  const V3 d = Sub(xi, xj);
  const D rsum = Add(ri, rj);
  const D dist = Sqrt(Dot(d, d));
  return {Mul(d, Div(Set(1.0), dist)), Sub(rsum, dist), Div(Mul(ri, rj), rsum), ri, rj};
}


// What a lubrication block needs of its rows' particles (position and
// radius, damper velocities), in each lane, and which lanes hold a pair.
struct BlockRow {
  V3 x, v, w;
  D radius;
  M real;
};

// A three-vector's lanes into columns of a chunk's results, at h.
GYROCOMP_LANES void Store(double (*columns)[kFluidChunk], std::size_t h, const V3& v) {
  Store(columns[0] + h, v.x);
  Store(columns[1] + h, v.y);
  Store(columns[2] + h, v.z);
}
