// The neighbour list must give the same forces as an all-pairs reference on
// random dense polydisperse packings, before and after rebuilds, with the
// tangential history carried across the rebuilds and the particle reordering.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "gyrocomp/core/byte_stream.h"
#include "gyrocomp/core/random.h"
#include "gyrocomp/core/simulation.h"

namespace gyrocomp::core {
namespace {

// A dense packing: a jittered cubic lattice of polydisperse spheres whose
// spacing is a little under the mean diameter, so most neighbours overlap.
std::unique_ptr<Simulation> DensePacking(std::uint64_t seed, const EngineConfig& config, int side) {
  Material m{"m", 1e7, 0.25, 2650.0, 0.4, 0.6};
  Material n{"n", 3e7, 0.3, 2000.0, 0.2, 0.8};
  auto sim = std::make_unique<Simulation>(std::vector<Material>{m, n}, config);
  Random rng(seed);
  const double r = 1e-3, spacing = 1.99 * r;
  std::int64_t id = 0;
  for (int ix = 0; ix < side; ++ix) {
    for (int iy = 0; iy < side; ++iy) {
      for (int iz = 0; iz < side; ++iz) {
        const Vec3 x{ix * spacing + rng.Uniform(-0.01, 0.01) * r,
                     iy * spacing + rng.Uniform(-0.01, 0.01) * r,
                     iz * spacing + rng.Uniform(-0.01, 0.01) * r};
        const Vec3 v{rng.Uniform(-0.05, 0.05), rng.Uniform(-0.05, 0.05), rng.Uniform(-0.05, 0.05)};
        const Vec3 w{rng.Uniform(-50, 50), rng.Uniform(-50, 50), rng.Uniform(-50, 50)};
        sim->AddParticle(id, r * rng.Uniform(0.97, 1.03), static_cast<int>(id % 2), x, v, w);
        ++id;
      }
    }
  }
  sim->Initialize();
  return sim;
}

struct Reference {
  std::vector<Vec3> force, torque;  // indexed by stable id
  int contacts = 0;
};

// Every pair, with the same kernels, the histories taken from the list.
Reference AllPairs(const Simulation& sim, const std::vector<Vec3>& history_by_pair_index,
                   const NeighborList& list) {
  const Particles& p = sim.particles();
  const std::size_t n = p.size();
  Reference out;
  out.force.assign(n, {});
  out.torque.assign(n, {});
  const double dt = sim.time_step();
  const LubricationParams& lub = sim.config().lubrication;
  auto history_of = [&](std::size_t i, std::size_t j) {
    for (std::uint32_t k = list.offsets()[i]; k < list.offsets()[i + 1]; ++k)
      if (list.partners()[k] == j) return history_by_pair_index[k];
    for (std::uint32_t k = list.offsets()[j]; k < list.offsets()[j + 1]; ++k)
      if (list.partners()[k] == i) return -history_by_pair_index[k];
    return Vec3{};
  };
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      const Vec3 d = p.position[i] - p.position[j];
      const double dist = Norm(d);
      const double rsum = p.radius[i] + p.radius[j];
      const Vec3 nrm = d / dist;
      const double r_star = p.radius[i] * p.radius[j] / rsum;
      Vec3 f, t_i, t_j;
      if (dist < rsum) {
        ++out.contacts;
        const double overlap = rsum - dist;
        const double ai = p.radius[i] - 0.5 * overlap, aj = p.radius[j] - 0.5 * overlap;
        // The engine predicts velocities to the end of the step for dampers;
        // at rest forces are zero here, so mid-step and predicted coincide
        // only when forces vanish: use the engine's own forces (previous pass).
        ContactState c;
        c.normal = nrm;
        c.overlap = overlap;
        c.slip = (p.velocity[i] - p.velocity[j] -
                  Cross(p.angular_velocity[i] * ai + p.angular_velocity[j] * aj, nrm)) * dt;
        c.relative_velocity = c.slip / dt;
        c.effective_radius = r_star;
        c.effective_mass = 1.0 / (p.inv_mass[i] + p.inv_mass[j]);
        Vec3 h = history_of(i, j);
        const ContactForce cf = HertzMindlinForce(c, sim.PairParams(p.material[i], p.material[j]), h);
        f = cf.force;
        t_i = Cross(cf.tangential, nrm) * ai;
        t_j = Cross(cf.tangential, nrm) * aj;
      }
      if (lub.enabled() && dist - rsum < lub.cutoff_max) {
        const double h_eff = EffectiveGap(dist - rsum, lub);
        const double ai = p.radius[i] + 0.5 * h_eff, aj = p.radius[j] + 0.5 * h_eff;
        LubricationState s{nrm, dist - rsum,
                           p.velocity[i] - p.velocity[j] -
                               Cross(p.angular_velocity[i] * ai + p.angular_velocity[j] * aj, nrm),
                           r_star};
        const LubricationForce lf = LubricationPairForce(s, lub);
        f += lf.force;
        t_i += Cross(lf.tangential, nrm) * ai;
        t_j += Cross(lf.tangential, nrm) * aj;
      }
      out.force[p.id[i]] += f;
      out.force[p.id[j]] -= f;
      out.torque[p.id[i]] += t_i;
      out.torque[p.id[j]] += t_j;
    }
  }
  return out;
}

// Compares the engine's force pass with the reference; velocities are
// zero-force-consistent because the comparison runs on a copy whose forces
// were zeroed (so predicted = mid-step velocities).
void ExpectSameForces(Simulation& sim) {
  NeighborList list = sim.neighbor_list();  // histories before the pass
  const std::vector<Vec3> histories = list.history();
  // Zero forces so that the velocity prediction adds nothing.
  for (auto& f : sim.particles().force) f = Vec3{};
  for (auto& t : sim.particles().torque) t = Vec3{};
  sim.ComputeForces();
  const Reference ref = AllPairs(sim, histories, list);
  const Particles& p = sim.particles();
  double scale = 0.0;
  for (const Vec3& f : ref.force) scale = std::max(scale, Norm(f));
  double tscale = 0.0;
  for (const Vec3& t : ref.torque) tscale = std::max(tscale, Norm(t));
  ASSERT_GT(ref.contacts, static_cast<int>(p.size()));
  for (std::size_t i = 0; i < p.size(); ++i) {
    EXPECT_NEAR(Norm(p.force[i] - ref.force[p.id[i]]), 0.0, 1e-10 * scale) << "particle " << p.id[i];
    EXPECT_NEAR(Norm(p.torque[i] - ref.torque[p.id[i]]), 0.0, 1e-10 * tscale) << "particle " << p.id[i];
  }
}

class NeighborListVsAllPairs : public ::testing::TestWithParam<bool> {};

TEST_P(NeighborListVsAllPairs, SameForcesBeforeAndAfterRebuilds) {
  EngineConfig config;
  config.time_step = 2e-7;
  config.skin = 5e-5;  // small, to force frequent rebuilds
  config.guards.max_overlap_ratio = 0.5;
  if (GetParam()) config.lubrication = {0.5, 2e-3, 2e-4, false};
  auto sim = DensePacking(3, config, 8);
  ExpectSameForces(*sim);
  const std::uint64_t builds = sim->neighbor_list().build_count();
  for (int k = 0; k < 1500; ++k) sim->Step();
  EXPECT_GT(sim->neighbor_list().build_count(), builds + 2) << "expected rebuilds";
  // Histories are non-trivial by now.
  double longest = 0.0;
  for (const Vec3& h : sim->neighbor_list().history()) longest = std::max(longest, Norm(h));
  EXPECT_GT(longest, 0.0);
  ExpectSameForces(*sim);
}

INSTANTIATE_TEST_SUITE_P(DryAndWet, NeighborListVsAllPairs, ::testing::Values(false, true));

// The sure pairs at each row's end (a force pass does not test them) must
// be apart and within the lubrication range at every step until the next
// build, whatever the particles do meanwhile.
TEST(NeighborList, SurePairsStayApartAndInRangeUntilTheNextBuild) {
  EngineConfig config;
  config.time_step = 2e-7;
  config.skin = 5e-5;
  config.guards.max_overlap_ratio = 0.5;
  config.lubrication = {0.5, 2e-3, 2e-4, false};
  auto sim = DensePacking(7, config, 7);
  const std::uint64_t builds = sim->neighbor_list().build_count();
  std::size_t checked = 0;
  for (int step = 0; step < 1200; ++step) {
    sim->Step();
    const NeighborList& list = sim->neighbor_list();
    const Particles& p = sim->particles();
    ASSERT_EQ(list.sure_begin().size(), p.size());
    for (std::size_t i = 0; i < p.size(); ++i) {
      const std::uint32_t begin = list.sure_begin()[i];
      ASSERT_GE(begin, list.offsets()[i]);
      ASSERT_LE(begin, list.offsets()[i + 1]);
      for (std::uint32_t k = begin; k < list.offsets()[i + 1]; ++k) {
        const std::size_t j = list.partners()[k];
        const double gap = Norm(p.position[i] - p.position[j]) - p.radius[i] - p.radius[j];
        ASSERT_GT(gap, 0.0) << "step " << step << " pair " << p.id[i] << "-" << p.id[j];
        ASSERT_LT(gap, config.lubrication.cutoff_max) << "step " << step;
        ++checked;
      }
    }
  }
  EXPECT_GT(sim->neighbor_list().build_count(), builds + 2) << "expected rebuilds";
  EXPECT_GT(checked, 1200u * 343u) << "expected sure pairs in most rows";
}

// Two spheres of radius 1 mm on the x axis, the second's centre at x.
Particles TwoSpheres(double x) {
  Particles p;
  p.Add(0, 1e-3, 1000, 0, {0, 0, 0});
  p.Add(1, 1e-3, 1000, 0, {x, 0, 0});
  return p;
}

TEST(NeighborList, NoSurePairsWithoutAnExtraRange) {
  Particles p = TwoSpheres(2.1e-3);
  NeighborList dry(1e-3, 0.0);
  dry.Build(p);
  EXPECT_TRUE(dry.sure_begin().empty());
  NeighborList wet(1e-4, 2e-3);  // gap 0.1 mm: within a skin of contact, tested
  wet.Build(p);
  ASSERT_EQ(wet.sure_begin().size(), 2u);
  EXPECT_EQ(wet.sure_begin()[0], wet.offsets()[1]);
  p.position[1].x = 3e-3;  // gap 1 mm: sure
  wet.Build(p);
  EXPECT_EQ(wet.sure_begin()[0], wet.offsets()[0]);
  EXPECT_EQ(wet.pair_count(), 1u);
}

// A saved list comes back with the same rows and sure pairs; one that does
// not fit the particles (another count, a partner past the end) is refused
// with a clear error instead of being used.
TEST(NeighborList, RestoresItsRowsAndRefusesAListThatDoesNotFit) {
  Particles p = TwoSpheres(3e-3);
  NeighborList wet(1e-4, 2e-3);
  wet.Build(p);
  ByteWriter out;
  wet.SaveState(out);
  NeighborList back(1e-4, 2e-3);
  ByteReader in(out.bytes());
  back.RestoreState(in, p.radius);
  EXPECT_EQ(back.partners(), wet.partners());
  EXPECT_EQ(back.sure_begin(), wet.sure_begin());
  ByteReader again(out.bytes());
  const std::vector<double> three_radii{1e-3, 1e-3, 1e-3};
  try {
    back.RestoreState(again, three_radii);
    FAIL() << "a list for two particles restored for three";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("neighbour list"), std::string::npos) << e.what();
  }
}

TEST(NeighborList, RebuildsOnlyPastHalfTheSkin) {
  Particles p = TwoSpheres(2.5e-3);
  NeighborList list(1e-3, 0.0);
  list.Build(p);
  EXPECT_EQ(list.pair_count(), 1u);  // within 2R + skin
  p.position[0].x += 0.49e-3;
  EXPECT_FALSE(list.NeedsRebuild(p));
  p.position[0].x += 0.02e-3;
  EXPECT_TRUE(list.NeedsRebuild(p));
}

TEST(NeighborList, HistorySurvivesReorderingWithTheRightSign) {
  Particles p;
  // Built in reverse cell order so the build reorders them.
  p.Add(0, 1e-3, 1000, 0, {0.02, 0.02, 0.02});
  p.Add(1, 1e-3, 1000, 0, {0.02, 0.02, 0.0219});
  p.Add(2, 1e-3, 1000, 0, {0, 0, 0});
  NeighborList list(2e-4, 0.0);
  list.Build(p);
  const std::size_t a = std::find(p.id.begin(), p.id.end(), 0) - p.id.begin();
  const std::size_t b = std::find(p.id.begin(), p.id.end(), 1) - p.id.begin();
  ASSERT_EQ(list.pair_count(), 1u);
  list.history()[0] = {1e-7, 2e-7, 0};
  const Vec3 seen_by_a = list.HistoryOf(a, b);
  // Move particle 2 far so the order changes, and rebuild.
  p.position[a] = p.position[a] + Vec3{-0.03, -0.03, -0.03};
  p.position[b] = p.position[b] + Vec3{-0.03, -0.03, -0.03};
  list.Build(p);
  const std::size_t a2 = std::find(p.id.begin(), p.id.end(), 0) - p.id.begin();
  const std::size_t b2 = std::find(p.id.begin(), p.id.end(), 1) - p.id.begin();
  EXPECT_EQ(list.HistoryOf(a2, b2), seen_by_a);
  EXPECT_EQ(list.HistoryOf(b2, a2), -seen_by_a);
}

}  // namespace
}  // namespace gyrocomp::core

namespace gyrocomp::core {
namespace {

// The histories' store: carried negated for a pair seen from its other
// particle, reordered within a row, every channel alike.
TEST(ContactHistories, CarryAndReorderEveryChannel) {
  ContactHistories old;
  old.set_channels(2);
  old.Assign(3);
  for (std::uint32_t k = 0; k < 3; ++k) {
    old.channel(0)[k] = {double(k), 0, 0};
    old.channel(1)[k] = {0, 10.0 + k, 0};
  }
  ContactHistories now;
  now.set_channels(2);
  now.Assign(3);
  EXPECT_TRUE(now.Fits(3));
  EXPECT_FALSE(now.Fits(4));
  now.Carry(old, 2, 0, false);
  now.Carry(old, 1, 1, true);
  EXPECT_EQ(now.channel(0)[0].x, 2.0);
  EXPECT_EQ(now.channel(1)[1].y, -11.0);
  EXPECT_EQ(now.channel(0)[2].x, 0.0);  // not carried: zero
  now.Reorder(0, {1, 2, 0});
  EXPECT_EQ(now.channel(0)[0].x, -1.0);
  EXPECT_EQ(now.channel(1)[2].y, 12.0);
}

}  // namespace
}  // namespace gyrocomp::core
