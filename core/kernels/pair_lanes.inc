// The vector kernels' lane code (pair and wall contact blocks, lubrication
// blocks, the wet pre-pass), written once for any vector width and
// included by pair_forces_vector.cc once per instruction set (AVX2: four
// lanes; AVX-512: eight), each time inside that set's `#pragma GCC target`
// and namespace. The includer first defines the lane type D, the mask type
// M, kLanes and the primitives: Add Sub Mul Fma Fms Fnma MulKeep FmaKeep
// Div Set Sqrt Min Max Negate Zero, CmpLT CmpGT CmpLE CmpNGE, And AndNot
// Pick Bits, LaneIndex, SplitExponent, GatherColumns (Vec3s), Gather
// (doubles), GatherQuads (32-byte records), GatherParams, Load and Store;
// PartnerLoads, PartnerShares and AddShare for the lubrication partners;
// and for the pre-pass's indices Ids, kIdsStored, LoadPartners, EntryIds,
// Splat, StoreIds and StoreSelected; and, from twin_lanes.inc, the
// namespace `twin`: the lubrication block at twice the width. The laws
// come from hertz_mindlin_law.inc and lubrication_law.inc, written once
// over their arithmetic (lane_arithmetic.inc gives the lanes'), so each
// lane does the scalar loops' operations in their order, fused
// multiply-adds only where the laws fuse (the file is built with
// -ffp-contract=off, so the compiler fuses nothing else); the results are
// added serially in the order pair_kernel.h gives, so every width gives
// the scalar loops' bits. No include guard: included twice.

#include "lane_vectors.inc"
#include "lane_arithmetic.inc"
#include "gyrocomp/core/hertz_mindlin_law.inc"

// A lubrication block's rows: one, its particle broadcast to every lane.
GYROCOMP_LANES void BlockRows(const PairKernelInput& in, const std::uint32_t* row,
                              const int* lanes, BlockRow& r) {
  const std::size_t i = row[0];
  r.x = Broadcast(in.site[i].x);
  r.radius = Set(in.site[i].radius);
  r.v = Broadcast(in.damper[i].v);
  r.w = Broadcast(in.damper[i].w);
  r.real = CmpLT(LaneIndex(), Set(lanes[0]));
}

#include "fluid_lanes.inc"

GYROCOMP_LANES V3 Gather(const Vec3* a, const std::uint32_t* idx) {
  V3 v;
  GatherColumns(a, idx, v.x, v.y, v.z);
  return v;
}

// Up to kLanes touching pairs, computed together, then added in order.
struct ContactBlock {
  // kLanes entries each, in the hit list (idle lanes repeat a real pair).
  const std::uint32_t *i, *j, *k;
  int count;
  // Results per lane.
  int contact_mask, sliding_mask;
  alignas(64) double overlap[kLanes];
  alignas(64) double r_min[kLanes];  // the smaller sphere's radius
  Columns force, torque_i, torque_j, history;
};

// The velocity of i's surface point minus j's, lever arms ai and aj:
// (v_i - v_j) - (w_i ai + w_j aj) x n, as both kernels write it.
GYROCOMP_LANES V3 SurfaceVelocity(const V3& vi, const V3& vj, const V3& wi, const V3& wj, D ai,
                                  D aj, const V3& n) {
  const V3 arms = Add(Mul(wi, ai), Mul(wj, aj));
  return Sub(Sub(vi, vj), Cross(arms, n));
}

// The contact constants of the lanes' pairs: one set broadcast (the usual
// scene, one material) or each lane's from `params[row(l) + column(l)]`.
GYROCOMP_LANES Params LaneParams(const HertzMindlinParams* params, std::size_t material_count,
                                 const int* material, const std::uint32_t* i,
                                 const std::uint32_t* j) {
  if (material_count == 1) {
    const HertzMindlinParams& q = params[0];
    return {Set(q.effective_youngs), Set(q.effective_shear), Set(q.damping_factor),
            Set(q.friction)};
  }
  const HertzMindlinParams* pp[kLanes];
  for (int l = 0; l < kLanes; ++l) {
    const std::size_t row = static_cast<std::size_t>(material[i[l]]);
    pp[l] = params + (j ? row * material_count + static_cast<std::size_t>(material[j[l]]) : row);
  }
  return GatherParams(pp);
}

// The contact law in these lanes (hertz_mindlin_law.inc).
using ContactLaw = hertz_mindlin_law::Input<LaneArithmetic>;
using ContactLawOutput = hertz_mindlin_law::Output<LaneArithmetic>;
GYROCOMP_LANES hertz_mindlin_law::Constants<LaneArithmetic> LawConstants(const Params& p) {
  return {p.youngs, p.shear, p.damping, p.friction};
}

// Hertz-Mindlin for a block of particle pairs: the pair's surface
// velocities (hertz_mindlin.h's ContactState as the scalar loop fills it).
GYROCOMP_LANES void ContactLanes(const PairKernelInput& in, ContactBlock& b, const V3& n, D overlap,
                                 D r_star, D ri, D rj, M contact) {
  const D half_overlap = Mul(Set(0.5), overlap);
  const D ai = Sub(ri, half_overlap);
  const D aj = Sub(rj, half_overlap);
  ContactLaw c;
  c.n = n;
  c.overlap = overlap;
  c.r_star = r_star;
  c.contact = contact;
  c.slip = Mul(SurfaceVelocity(Gather(in.velocity, b.i), Gather(in.velocity, b.j),
                               Gather(in.angular_velocity, b.i), Gather(in.angular_velocity, b.j),
                               ai, aj, n),
               Set(in.time_step));
  if (!in.predict) {
    c.rel = Mul(c.slip, Set(1.0 / in.time_step));
  } else if (in.damper) {
    V3 vi, wi, vj, wj;
    GatherDampers(in.damper, b.i, vi, wi);
    GatherDampers(in.damper, b.j, vj, wj);
    c.rel = SurfaceVelocity(vi, vj, wi, wj, ai, aj, n);
  } else {
    c.rel = SurfaceVelocity(Gather(in.damper_velocity, b.i), Gather(in.damper_velocity, b.j),
                            Gather(in.damper_angular_velocity, b.i),
                            Gather(in.damper_angular_velocity, b.j), ai, aj, n);
  }
  c.mass = Div(Set(1.0), Add(Gather(in.inv_mass, b.i), Gather(in.inv_mass, b.j)));
  c.p = LawConstants(LaneParams(in.params, in.material_count, in.material, b.i, b.j));
  const ContactLawOutput out = hertz_mindlin_law::Force<LaneArithmetic>(c, Gather(in.history, b.k));
  const V3 torque = Cross(out.tangential, n);

  b.contact_mask = Bits(contact);
  b.sliding_mask = Bits(out.sliding);
  Store(b.overlap, overlap);
  Store(b.r_min, Min(ri, rj));
  Store(b.force, out.force);
  Store(b.torque_i, Mul(torque, ai));
  Store(b.torque_j, Mul(torque, aj));
  Store(b.history, out.history);
}

// Pairs the pre-pass found touching: geometry, then Hertz-Mindlin.
GYROCOMP_LANES void ComputeContactBlock(const PairKernelInput& in, ContactBlock& b) {
  V3 xi, xj;
  D ri, rj;
  if (in.site) {
    GatherSites(in.site, b.i, xi, ri);
    GatherSites(in.site, b.j, xj, rj);
  } else {
    xi = Gather(in.position, b.i);
    xj = Gather(in.position, b.j);
    ri = Gather(in.radius, b.i);
    rj = Gather(in.radius, b.j);
  }
  const Geometry g = PairGeometry(xi, xj, ri, rj);
  const M contact = CmpGT(g.overlap, Zero());
  ContactLanes(in, b, g.n, g.overlap, g.r_star, g.ri, g.rj, contact);
  b.contact_mask &= (1 << b.count) - 1;
}

// The serial half of the contact stream: a block's forces added in the
// scalar loop's order. The current row's own sums are carried between
// blocks and added to its particle when the row changes, as the scalar
// loop does at a row's end.
// The pairs in contact go to `open`, which the caller has made room for.
// kSpill: a threaded pass's block, whose partners from in.spill.from on get
// their forces in the block's buffers (a template, so that a one-thread
// pass does not test each partner).
template <bool kSpill>
GYROCOMP_LANES void AddContacts(const PairKernelInput& in, const ContactBlock& b, ContactSum& sum,
                                std::uint32_t*& open) {
  // Locals, so that the stores to the forces need not reload them, and
  // the row's sums as six doubles (a Vec3 here made the compiler pack and
  // unpack them around every lane).
  Vec3* __restrict force = in.force;
  Vec3* __restrict torque = in.torque;
  Vec3* __restrict spill_force = in.spill.force;
  Vec3* __restrict spill_torque = in.spill.torque;
  const std::size_t spill_from = in.spill.from;
  Vec3* __restrict history = in.history;
  const bool rotation = in.rotation;
  std::uint32_t* __restrict next_open = open;
  PairKernelTotals t = sum.totals;
  std::size_t row = sum.row;
  double fx = sum.force_i.x, fy = sum.force_i.y, fz = sum.force_i.z;
  double tx = sum.torque_i.x, ty = sum.torque_i.y, tz = sum.torque_i.z;
  for (int l = 0; l < b.count; ++l) {
    const std::size_t i = b.i[l];
    const std::size_t j = b.j[l];
    if (i != row) {
      ContactSum::AddRow(force, torque, row, {fx, fy, fz}, {tx, ty, tz});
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
    const bool spill = kSpill && j >= spill_from;
    Vec3& force_j = (spill ? spill_force : force)[j];
    force_j.x -= f0;
    force_j.y -= f1;
    force_j.z -= f2;
    if (rotation) {
      tx += b.torque_i.x[l];
      ty += b.torque_i.y[l];
      tz += b.torque_i.z[l];
      Vec3& torque_j = (spill ? spill_torque : torque)[j];
      torque_j.x += b.torque_j.x[l];
      torque_j.y += b.torque_j.y[l];
      torque_j.z += b.torque_j.z[l];
    }
    t.sliding += (b.sliding_mask >> l) & 1;
    const double r_min = b.r_min[l];
    if (b.overlap[l] > t.max_overlap_ratio * r_min) {
      t.max_overlap_ratio = b.overlap[l] / r_min;
      t.max_overlap_particle = in.id[in.radius[i] <= in.radius[j] ? i : j];
    }
    history[k] = Lane(b.history, l);
    *next_open++ = k;
  }
  open = next_open;
  sum.totals = t;
  sum.row = row;
  sum.force_i = {fx, fy, fz};
  sum.torque_i = {tx, ty, tz};
}

// Computes the contact hits kLanes at a time, then adds them in order: the
// blocks are independent, so the CPU overlaps one's long chain of divisions
// and roots with the next. Out of line so that the pre-pass stays tight.
template <bool kSpill>
[[gnu::noinline]] void ComputeContactHits(const PairKernelInput& in, ContactHits& hits,
                                          ContactSum& sum) {
  ContactBlock blocks[kChunk / kLanes];
  // What the serial add writes, first: in a large scene the histories lie
  // far apart in memory (one per list entry), and asking for them and the
  // partners' forces all at once overlaps their misses. Then the partners'
  // velocities, which the pre-pass did not read (dry step -2%, two
  // threads -3%).
  for (int h = 0; h < hits.count; ++h) {
    __builtin_prefetch(&in.history[hits.k[h]], 1);
    const std::uint32_t j = hits.j[h];
    const bool spill = kSpill && j >= in.spill.from;
    __builtin_prefetch(&(spill ? in.spill.force : in.force)[j], 1);
    __builtin_prefetch(&(spill ? in.spill.torque : in.torque)[j], 1);
    __builtin_prefetch(&in.velocity[j]);
    __builtin_prefetch(&in.angular_velocity[j]);
    if (in.damper) {
      __builtin_prefetch(&in.damper[j]);
    } else {
      __builtin_prefetch(&in.damper_velocity[j]);
      __builtin_prefetch(&in.damper_angular_velocity[j]);
    }
  }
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
  std::vector<std::uint32_t>& open = *in.next_open_histories;
  const std::size_t before = open.size();
  open.resize(before + static_cast<std::size_t>(hits.count));
  std::uint32_t* next = open.data() + before;
  for (int b = 0; b < n; ++b) AddContacts<kSpill>(in, blocks[b], sum, next);
  open.resize(static_cast<std::size_t>(next - open.data()));
  hits.count = 0;
}

// The lubrication blocks of a chunk, all of them (fluid_lanes.inc's three
// loops, two blocks at a time, twin's interleaved lanes, where the chunk
// has two left), then each one's forces added to its row's partial sums
// (four at a time: lanes l and l + 4 go to sum l, in that order) and, lane
// by lane, to the partners' loads.
template <bool kSpill>
[[gnu::noinline]] void ComputeFluidHits(const PairKernelInput& in, FluidHits<kLanes>& hits,
                                        FluidSum& sum) {
  FluidResults results;
  const int n = hits.count / kLanes;
  int b = 0;
  if (in.lubrication.single_precision) {
    for (; b + 1 < n; b += 2) {
      const std::size_t h = static_cast<std::size_t>(b) * kLanes;
      single::ComputeFluidBlock(in, &hits.row[h], &hits.lanes[b], &hits.j[h], results, h);
    }
    if (b < n) {  // a last block alone, beside an empty copy of it (the hits
                  // past it may hold the next row's pairs: not written to)
      const std::size_t h = static_cast<std::size_t>(b) * kLanes;
      std::uint32_t row[2 * kLanes], j[2 * kLanes];
      std::copy_n(&hits.row[h], kLanes, row);
      std::copy_n(&hits.j[h], kLanes, j);
      std::copy_n(&hits.row[h], kLanes, row + kLanes);
      std::copy_n(&hits.j[h], kLanes, j + kLanes);
      const int lanes[2] = {hits.lanes[b], 0};
      single::ComputeFluidBlock(in, row, lanes, j, results, h);
    }
  } else {
    FluidGeometry geometry;
    for (b = 0; b + 1 < n; b += 2) {
      const std::size_t h = static_cast<std::size_t>(b) * kLanes;
      twin::ComputeFluidGeometry(in, &hits.row[h], &hits.lanes[b], &hits.j[h], geometry, h);
    }
    for (; b < n; ++b) {
      const std::size_t h = static_cast<std::size_t>(b) * kLanes;
      ComputeFluidGeometry(in, &hits.row[h], &hits.lanes[b], &hits.j[h], geometry, h);
    }
    for (b = 0; b + 1 < n; b += 2) {
      twin::ComputeFluidBracket(in, geometry, static_cast<std::size_t>(b) * kLanes);
    }
    for (; b < n; ++b) ComputeFluidBracket(in, geometry, static_cast<std::size_t>(b) * kLanes);
    for (b = 0; b + 1 < n; b += 2) {
      const std::size_t h = static_cast<std::size_t>(b) * kLanes;
      twin::ComputeFluidForces(in, &hits.row[h], &hits.lanes[b], &hits.j[h], geometry, results, h);
    }
    for (; b < n; ++b) {
      const std::size_t h = static_cast<std::size_t>(b) * kLanes;
      ComputeFluidForces(in, &hits.row[h], &hits.lanes[b], &hits.j[h], geometry, results, h);
    }
  }
  FluidLoad* __restrict fluid = in.fluid;
  FluidLoad* __restrict spill_fluid = in.spill.fluid;
  RowSums row_sums = LoadRowSums(sum);
  for (b = 0; b < n; ++b) {
    const std::size_t h = static_cast<std::size_t>(b) * kLanes;
    const std::size_t i = hits.row[h];
    if (i != sum.row) {
      if (sum.row != SIZE_MAX) AddRowSums(fluid, sum.row, row_sums);
      row_sums = ZeroRowSums();
      sum.row = i;
    }
    const double* const force[3] = {results.force[0] + h, results.force[1] + h,
                                    results.force[2] + h};
    const double* const torque_i[3] = {results.torque_i[0] + h, results.torque_i[1] + h,
                                       results.torque_i[2] + h};
    for (int q = 0; q < kLanes; q += kRowSums) {
      AddToRowSums(row_sums, force[0] + q, force[1] + q, force[2] + q, torque_i[0] + q,
                   torque_i[1] + q, torque_i[2] + q);
    }
    const std::uint32_t* j = &hits.j[h];
    PartnerLoads shares;
    PartnerShares(force[0], force[1], force[2], results.torque_j[0] + h, results.torque_j[1] + h,
                  results.torque_j[2] + h, shares);
    for (int l = 0; l < hits.lanes[b]; ++l) {
      const bool spill = kSpill && j[l] >= in.spill.from;
      AddShare((spill ? spill_fluid : fluid)[j[l]], shares, l);
    }
    hits.lanes[b] = kLanes;
  }
  StoreRowSums(sum, row_sums);
  hits.count = 0;
}

// A block of one wall's contacts: the lanes' results, added in order after.
struct WallBlock {
  int count, sliding_mask;
  Columns force, torque, history;
  alignas(64) double sn[kLanes], normal_force[kLanes];
};

// Hertz-Mindlin against a wall for the batch's contacts h..h+kLanes-1
// (hertz_mindlin.h's ContactState as the scalar wall loop fills it: R* and
// m* the sphere's, lever arm R - delta, the wall's velocity at the point).
GYROCOMP_LANES void ComputeWallBlock(const WallKernelInput& in, const WallContactBatch& batch,
                                     std::size_t h, WallBlock& b) {
  const std::uint32_t* i = &batch.particle[h];
  ContactLaw c;
  c.n = {Load(batch.nx + h), Load(batch.ny + h), Load(batch.nz + h)};
  c.overlap = Load(batch.overlap + h);
  const V3 wall_velocity = {Load(batch.vx + h), Load(batch.vy + h), Load(batch.vz + h)};
  c.r_star = Gather(in.radius, i);
  const D ai = Sub(c.r_star, c.overlap);
  c.slip = Mul(Sub(Sub(Gather(in.velocity, i), Cross(Mul(Gather(in.angular_velocity, i), ai), c.n)),
                   wall_velocity),
               Set(in.time_step));
  c.rel = Sub(Sub(Gather(in.damper_velocity, i),
                  Cross(Mul(Gather(in.damper_angular_velocity, i), ai), c.n)),
              wall_velocity);
  c.mass = Div(Set(1.0), Gather(in.inv_mass, i));
  c.p = LawConstants(LaneParams(in.params, in.material_count, in.material, i, nullptr));
  c.contact = CmpGT(c.overlap, Zero());
  const ContactLawOutput out = hertz_mindlin_law::Force<LaneArithmetic>(c, Gather(in.history, i));
  b.sliding_mask = Bits(out.sliding);
  Store(b.force, out.force);
  Store(b.torque, Mul(Cross(out.tangential, c.n), ai));
  Store(b.history, out.history);
  Store(b.sn, out.sn);
  Store(b.normal_force, Dot(out.force, c.n));
}

// The batch a block at a time, then each contact's results added in the
// batch's order, as the scalar wall loop adds them.
[[gnu::noinline]] void ComputeWallBatch(const WallKernelInput& in, WallContactBatch& batch,
                                        WallKernelTotals& totals) {
  WallBlock blocks[WallContactBatch::kCapacity / kLanes];
  const std::size_t count = batch.count;
  int n = 0;
  for (std::size_t h = 0; h < count; h += kLanes, ++n) {
    WallBlock& block = blocks[n];
    block.count = static_cast<int>(std::min<std::size_t>(kLanes, count - h));
    for (std::size_t l = h + static_cast<std::size_t>(block.count); l < h + kLanes; ++l) {
      // Idle lanes repeat lane 0 (and are not added).
      batch.particle[l] = batch.particle[h];
      batch.nx[l] = batch.nx[h];
      batch.ny[l] = batch.ny[h];
      batch.nz[l] = batch.nz[h];
      batch.overlap[l] = batch.overlap[h];
      batch.vx[l] = batch.vx[h];
      batch.vy[l] = batch.vy[h];
      batch.vz[l] = batch.vz[h];
    }
    ComputeWallBlock(in, batch, h, block);
  }
  Vec3* __restrict force = in.force;
  Vec3* __restrict torque = in.torque;
  Vec3* __restrict history = in.history;
  WallKernelTotals t = totals;
  for (int b = 0; b < n; ++b) {
    const WallBlock& block = blocks[b];
    const std::size_t h = static_cast<std::size_t>(b) * kLanes;
    for (int l = 0; l < block.count; ++l) {
      const std::size_t i = batch.particle[h + static_cast<std::size_t>(l)];
      const Vec3 f = Lane(block.force, l);
      if (in.rotation) torque[i] += Lane(block.torque, l);
      t.sliding += (block.sliding_mask >> l) & 1;
      t.stiffness += block.sn[l];
      ++t.contacts;
      const double ratio = batch.overlap[h + static_cast<std::size_t>(l)] / in.radius[i];
      if (ratio > t.max_overlap_ratio) {
        t.max_overlap_ratio = ratio;
        t.max_overlap_particle = in.id[i];
      }
      force[i] += f;
      t.load -= f;
      t.normal_load += block.normal_force[l];
      history[i] = Lane(block.history, l);
      if (in.keep_results) {
        const std::size_t c = h + static_cast<std::size_t>(l);
        batch.fx[c] = f.x;
        batch.fy[c] = f.y;
        batch.fz[c] = f.z;
        batch.normal_force[c] = block.normal_force[l];
        batch.stiffness[c] = block.sn[l];
      }
    }
  }
  totals = t;
  batch.count = 0;
}

// Wet: the pre-pass tests kLanes list entries of a row at a time (a wet row
// holds about 36) with the scalar loop's range tests lane by lane, and
// stores the touching pairs for the contact blocks and the pairs within
// h_max for the lubrication blocks, a row's in blocks of their own.
template <bool kSpill>
void WetPass(const PairKernelInput& in, std::size_t row_begin, std::size_t row_end,
             ContactSum& contact_sum) {
  static_assert(kChunk + kMaxLanes >= kChunk - kLanes + kIdsStored, "room for whole stores");
  static_assert(kFluidChunk + kMaxLanes >= kFluidChunk - kLanes + kIdsStored, "room, lubrication");
  static_assert(kFluidChunk + 2 * kMaxLanes >= kFluidChunk - 1 + kIdsStored &&
                    kIdsStored >= static_cast<unsigned>(kLanes),
                "room for the padding's store, and it fills a block");
  ContactHits contacts;
  FluidHits<kLanes> fluid;
  FluidSum fluid_sum;
  const D reach = Set(in.lubrication.cutoff_max);
  const std::uint32_t* __restrict offsets = in.offsets;
  const std::uint32_t* __restrict partners = in.partners;
  unsigned contact_count = 0, fluid_count = 0;
  // The whole lubrication blocks now; the current row's partial one moves
  // to the front.
  auto flush_fluid = [&] {
    const unsigned whole = fluid_count & ~(kLanes - 1u);
    fluid.count = static_cast<int>(whole);
    ComputeFluidHits<kSpill>(in, fluid, fluid_sum);
    for (unsigned r = whole; r < fluid_count; ++r) {
      fluid.j[r - whole] = fluid.j[r];
      fluid.row[r - whole] = fluid.row[r];
    }
    fluid_count -= whole;
  };
  for (std::size_t i = row_begin; i < row_end; ++i) {
    const V3 xi = Broadcast(in.site[i].x);
    const D ri = Set(in.site[i].radius);
    const Ids row = Splat(static_cast<std::uint32_t>(i));
    const std::uint32_t row_end_entry = offsets[i + 1];
    const std::uint32_t end = in.sure_begin ? in.sure_begin[i] : row_end_entry;
    for (std::uint32_t k = offsets[i]; k < end; k += kLanes) {
      if (contact_count > kChunk - kLanes) {
        contacts.count = static_cast<int>(contact_count);
        ComputeContactHits<kSpill>(in, contacts, contact_sum);
        contact_count = 0;
      }
      if (fluid_count > kFluidChunk - kLanes) flush_fluid();
      const unsigned n = std::min<unsigned>(kLanes, end - k);
      alignas(32) std::uint32_t j[kLanes];
      const Ids jv = LoadPartners(partners + k, n, j);
      V3 xj;
      D rj;
      GatherSites(in.site, j, xj, rj);
      const V3 d = Sub(xi, xj);
      const D rsum = Add(ri, rj);
      const D dist2 = Dot(d, d);
      const D range = Add(rsum, reach);
      const int real = (1 << n) - 1;
      const int touching = Bits(CmpLT(dist2, Mul(rsum, rsum))) & real;
      const int in_range = Bits(CmpLT(dist2, Mul(range, range))) & real;
      StoreSelected(&contacts.j[contact_count], jv, touching);
      StoreSelected(&contacts.k[contact_count], EntryIds(k), touching);
      StoreIds(&contacts.i[contact_count], row);
      contact_count += static_cast<unsigned>(std::popcount(static_cast<unsigned>(touching)));
      StoreSelected(&fluid.j[fluid_count], jv, in_range);
      StoreIds(&fluid.row[fluid_count], row);
      fluid_count += static_cast<unsigned>(std::popcount(static_cast<unsigned>(in_range)));
    }
    // The row's sure pairs: in range and apart (neighbor_list.h), straight
    // to the lubrication blocks after the tested ones, in list order.
    for (std::uint32_t k = end; k < row_end_entry; k += kLanes) {
      if (fluid_count > kFluidChunk - kLanes) flush_fluid();
      const unsigned n = std::min<unsigned>(kLanes, row_end_entry - k);
      alignas(32) std::uint32_t j[kLanes];
      StoreIds(&fluid.j[fluid_count], LoadPartners(partners + k, n, j));
      StoreIds(&fluid.row[fluid_count], row);
      fluid_count += n;
    }
    // Pad the row's last block with its first partner: one whole store of
    // copies (what falls past the block is written over), where a loop of
    // scalar stores of a varying count ran the wet step 5% slower.
    if (fluid_count % kLanes != 0) {
      const unsigned first = fluid_count - fluid_count % kLanes;
      fluid.lanes[first / kLanes] = static_cast<int>(fluid_count - first);
      StoreIds(&fluid.j[fluid_count], Splat(fluid.j[first]));
      fluid_count = first + kLanes;
    }
  }
  contacts.count = static_cast<int>(contact_count);
  fluid.count = static_cast<int>(fluid_count);
  ComputeContactHits<kSpill>(in, contacts, contact_sum);
  ComputeFluidHits<kSpill>(in, fluid, fluid_sum);
  if (fluid_sum.row != SIZE_MAX) {
    AddRowSums(in.fluid, fluid_sum.row, LoadRowSums(fluid_sum));
  }
}
