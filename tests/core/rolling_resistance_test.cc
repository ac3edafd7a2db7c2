// Rolling resistance (contact/rolling_resistance.h), the first model on the
// contact-model seam: its law against hand-worked cases, a sphere rolling
// to rest on a plane against the rigid-body result, a pair's torques, and
// the engine's promises (a resumed run and any team size give the same
// bits; histories survive rebuilds; a material without it changes nothing).
#include "contact/rolling_resistance.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>

#include "gyrocomp/core/random.h"
#include "gyrocomp/core/simulation.h"

namespace gyrocomp::core::testing {
namespace {

constexpr double kGravity = 9.81;

ModelContact Contact() {
  ModelContact c;
  c.normal = {0, 0, 1};
  c.effective_radius = 1e-3;
  c.normal_force = 2.0;
  c.normal_stiffness = 1e5;
  c.time_step = 1e-6;
  return c;
}

TEST(RollingResistanceLaw, ASmallTurnWindsTheSpringAgainstIt) {
  ModelContact c = Contact();
  c.relative_spin = {0, 3.0, 0};
  Vec3 history;
  const Vec3 m = RollingResistanceTorque(c, 0.1, history);
  // k_r = 2.25 mu_r^2 R^2 k_n, worked by hand: 2.25 * 0.01 * 1e-6 * 1e5.
  const double k_r = 2.25e-3;
  EXPECT_NEAR(m.y, -k_r * 3.0 * 1e-6, 1e-22);
  EXPECT_EQ(m.x, 0.0);
  EXPECT_EQ(m.z, 0.0);
  EXPECT_EQ(history.y, m.y);
  EXPECT_DOUBLE_EQ(RollingStiffness(0.1, 1e-3, 1e5), k_r);
}

TEST(RollingResistanceLaw, ATwistAboutTheNormalMeetsNoResistance) {
  ModelContact c = Contact();
  c.relative_spin = {0, 0, 50.0};
  Vec3 history;
  const Vec3 m = RollingResistanceTorque(c, 0.1, history);
  EXPECT_EQ(Norm(m), 0.0);
}

TEST(RollingResistanceLaw, TheTorqueStopsAtMuRTimesRTimesTheNormalForce) {
  ModelContact c = Contact();
  c.relative_spin = {4.0, -7.0, 0};
  Vec3 history;
  const double limit = 0.1 * 1e-3 * 2.0;
  Vec3 m;
  for (int step = 0; step < 200000; ++step) m = RollingResistanceTorque(c, 0.1, history);
  EXPECT_NEAR(Norm(m), limit, 1e-15);
  // Against the rolling's direction.
  EXPECT_NEAR(Dot(Normalized(m), Normalized(c.relative_spin)), -1.0, 1e-12);
  // Turning back unwinds it elastically from the cap.
  c.relative_spin = -c.relative_spin;
  const Vec3 back = RollingResistanceTorque(c, 0.1, history);
  EXPECT_LT(Norm(back), limit);
}

TEST(RollingResistanceLaw, TheSpringTurnsWithTheContactAtItsLength) {
  ModelContact c = Contact();
  Vec3 history{0, 1e-4, 0};
  c.normal = Normalized(Vec3{0, 0.1, 1});  // the contact has turned
  const Vec3 m = RollingResistanceTorque(c, 0.1, history);
  EXPECT_NEAR(Dot(m, c.normal), 0.0, 1e-18);
  EXPECT_NEAR(Norm(m), 1e-4, 1e-18);
}

// A sphere rolling without slip on a plane decelerates at
// M / (R (m + I / R^2)) = (5/7) mu_r g while the torque is at its cap
// mu_r R m g, and stops after v0^2 / (2 a) = 7 v0^2 / (10 mu_r g).
struct Roll {
  double stop_time = -1.0, stop_distance = 0.0, deceleration = 0.0;
  double speed_after = 0.0, drift_after = 0.0;  // after the stop
  double final_speed = 0.0;
};

Roll RollOnAPlane(double mu_r, double v0) {
  const double radius = 5e-3;
  Material m{"ball", 5e7, 0.2, 2650.0, 0.5, 0.5};
  m.rolling_friction = mu_r;
  EngineConfig config;
  config.time_step = 1e-5;
  config.gravity = {0, 0, -kGravity};
  Simulation sim({m}, config);
  Wall floor = MakePlane({0, 0, 0}, {0, 0, 1}, 0, 0.5);
  floor.rigid = true;
  sim.AddWall(floor);
  // At rest at its static overlap (m g / k_n)^(2/3), then let it settle.
  const double mass = m.density * 4.0 / 3.0 * std::acos(-1.0) * std::pow(radius, 3);
  const double e_star = m.youngs_modulus / (1.0 - m.poisson_ratio * m.poisson_ratio);
  const double k_n = 4.0 / 3.0 * e_star * std::sqrt(radius);
  const double delta = std::pow(mass * kGravity / k_n, 2.0 / 3.0);
  sim.AddParticle(0, radius, 0, {0, 0, radius - delta});
  sim.Initialize();
  for (int step = 0; step < 3000; ++step) sim.Step();
  Particles& p = sim.particles();
  const double lever = radius - (radius - p.position[0].z);
  p.velocity[0] = {v0, 0, 0};
  p.angular_velocity[0] = {0, v0 / lever, 0};  // no slip at the contact

  Roll r;
  const double x0 = p.position[0].x, t0 = sim.time();
  const double a_expected = 5.0 / 7.0 * mu_r * kGravity;
  const double horizon = mu_r > 0.0 ? 3.0 * v0 / a_expected : 0.05;
  double stop_x = 0.0;
  bool fitted = false;
  while (sim.time() - t0 < horizon) {
    sim.Step();
    const double t = sim.time() - t0, v = p.velocity[0].x;
    // The deceleration over the middle of the roll, away from its ends.
    if (!fitted && mu_r > 0.0 && v < 0.5 * v0) {
      r.deceleration = (v0 - v) / t;
      fitted = true;
    }
    if (r.stop_time < 0.0 && v <= 0.0) {
      r.stop_time = t;
      r.stop_distance = p.position[0].x - x0;
      stop_x = p.position[0].x;
    }
    if (r.stop_time >= 0.0) {
      r.speed_after = std::max(r.speed_after, Norm(p.velocity[0]));
      r.drift_after = std::max(r.drift_after, std::abs(p.position[0].x - stop_x));
    }
  }
  r.final_speed = Norm(p.velocity[0]);
  return r;
}

TEST(RollingResistance, ASphereRollsToRestWhereTheRigidBodyResultSays) {
  const double mu_r = 0.1, v0 = 0.05;
  const Roll r = RollOnAPlane(mu_r, v0);
  const double a = 5.0 / 7.0 * mu_r * kGravity;
  ASSERT_GT(r.stop_time, 0.0);
  std::printf(
      "deceleration / (5/7 mu_r g) = %.5f, stop time %.5f, distance %.5f, drift after %.3g, speed "
      "after %.3g\n",
      r.deceleration / a, r.stop_time / (v0 / a), r.stop_distance / (v0 * v0 / (2.0 * a)),
      r.drift_after / r.stop_distance, r.speed_after / v0);
  // Measured: 0.9985, 1.0008 and 1.0015 (the start and the stop, where the
  // spring winds and unwinds, and the lever R - delta account for the rest).
  EXPECT_NEAR(r.deceleration / a, 1.0, 0.005);
  EXPECT_NEAR(r.stop_time / (v0 / a), 1.0, 0.005);
  EXPECT_NEAR(r.stop_distance / (v0 * v0 / (2.0 * a)), 1.0, 0.005);
  // Then it stays where it stopped: the spring (no dashpot in EPSD2) rocks
  // it by at most the elastic turn mu_r R m g / k_r, far below the roll.
  EXPECT_LT(r.drift_after, 0.01 * r.stop_distance);
  EXPECT_LT(r.speed_after, 0.15 * v0);
}

TEST(RollingResistance, WithoutItTheSphereRollsOn) {
  const Roll r = RollOnAPlane(0.0, 0.05);
  EXPECT_LT(r.stop_time, 0.0);
  EXPECT_NEAR(r.final_speed, 0.05, 1e-4);
}

// Two touching spheres, one spinning about a tangent: the rolling torques
// are equal and opposite, -k_r w dt on the spinner after one step.
TEST(RollingResistance, APairGetsOppositeTorques) {
  Material m{"m", 1e8, 0.25, 2650.0, 0.0, 0.5};  // frictionless: only this torque
  m.rolling_friction = 0.2;
  EngineConfig config;
  config.time_step = 1e-7;
  Simulation sim({m}, config);
  const double r = 1e-3, overlap = 2e-6;
  sim.AddParticle(0, r, 0, {0, 0, 0}, {}, {0, 40.0, 0});
  sim.AddParticle(1, r, 0, {2 * r - overlap, 0, 0});
  sim.Initialize();
  ASSERT_EQ(sim.contact_model_count(), 1u);
  const Particles& p = sim.particles();
  const std::size_t a = *sim.IndexOf(0), b = *sim.IndexOf(1);
  const Vec3 ta = p.torque[a], tb = p.torque[b];
  EXPECT_EQ(ta.y, -tb.y);
  // k_r by hand: R* = r/2, k_n = 2 E* sqrt(R* delta), E* = E / (2 (1 - nu^2)).
  const double e_star = 1e8 / (2.0 * (1.0 - 0.25 * 0.25));
  const double k_n = 2.0 * e_star * std::sqrt(0.5 * r * overlap);
  const double k_r = 2.25 * 0.04 * 0.25 * r * r * k_n;
  EXPECT_NEAR(ta.y, -k_r * 40.0 * 1e-7, 1e-9 * k_r * 40.0 * 1e-7 + 1e-30);
  EXPECT_EQ(ta.x, 0.0);
  EXPECT_EQ(ta.z, 0.0);
}

std::unique_ptr<Simulation> RollingLattice(int threads, bool vector_kernel = true) {
  Material m{"m", 1e7, 0.25, 2650.0, 0.4, 0.6};
  m.rolling_friction = 0.3;
  EngineConfig config;
  config.time_step = 2e-7;
  config.threads = threads;
  config.min_pairs_per_thread = 0;
  config.skin = 1e-5;  // rebuilds within the run
  config.vector_kernel = vector_kernel;
  auto sim = std::make_unique<Simulation>(std::vector<Material>{m}, config);
  Random rng(5);
  const double r = 1e-3, spacing = 1.99 * r;
  std::int64_t id = 0;
  for (int ix = 0; ix < 7; ++ix)
    for (int iy = 0; iy < 7; ++iy)
      for (int iz = 0; iz < 7; ++iz) {
        const Vec3 x{ix * spacing, iy * spacing, iz * spacing};
        const Vec3 v{rng.Uniform(-0.2, 0.2), rng.Uniform(-0.2, 0.2), rng.Uniform(-0.2, 0.2)};
        sim->AddParticle(id++, r * rng.Uniform(0.97, 1.03), 0, x, v,
                         {rng.Uniform(-90, 90), rng.Uniform(-90, 90), 0});
      }
  sim->AddWall(MakePlane({0, 0, -1e-3}, {0, 0, 1}, 0, 0.3));
  sim->Initialize();
  return sim;
}

void ExpectSameBits(const Simulation& a, const Simulation& b, const char* what) {
  const Particles& pa = a.particles();
  const Particles& pb = b.particles();
  ASSERT_EQ(pa.size(), pb.size());
  const std::size_t bytes = pa.size() * sizeof(Vec3);
  EXPECT_EQ(std::memcmp(pa.position.data(), pb.position.data(), bytes), 0) << what;
  EXPECT_EQ(std::memcmp(pa.angular_velocity.data(), pb.angular_velocity.data(), bytes), 0) << what;
  EXPECT_EQ(std::memcmp(pa.torque.data(), pb.torque.data(), bytes), 0) << what;
}

TEST(RollingResistance, AnyTeamSizeAndAResumedRunGiveTheSameBits) {
  auto two = RollingLattice(2);
  auto three = RollingLattice(3);
  ASSERT_TRUE(two->threads_active());
  for (int step = 0; step < 300; ++step) {
    two->Step();
    three->Step();
  }
  EXPECT_GT(two->neighbor_list().build_count(), 1u);
  ExpectSameBits(*two, *three, "2 and 3 threads");

  for (const int threads : {1, 2}) {
    auto a = RollingLattice(threads);
    for (int step = 0; step < 150; ++step) a->Step();
    ByteWriter out;
    a->SaveState(out);
    auto b = RollingLattice(threads);
    ByteReader in(out.bytes());
    b->RestoreState(in);
    for (int step = 0; step < 150; ++step) {
      a->Step();
      b->Step();
    }
    ExpectSameBits(*a, *b, threads == 1 ? "resumed, 1 thread" : "resumed, 2 threads");
  }
}

// The models' pass takes the vector pass's list of touching pairs; after a
// rebuild, or with the scalar kernel, it looks at every entry: the same bits.
TEST(RollingResistance, TheVectorPassesListGivesTheScalarPassesBits) {
  if (!Simulation::VectorKernelAvailable()) GTEST_SKIP() << "no AVX2 here";
  auto lanes = RollingLattice(1, true);
  auto scalar = RollingLattice(1, false);
  ASSERT_GT(lanes->vector_lanes(), 0);
  ASSERT_EQ(scalar->vector_lanes(), 0);
  for (int step = 0; step < 300; ++step) {
    lanes->Step();
    scalar->Step();
  }
  EXPECT_GT(lanes->neighbor_list().build_count(), 1u);
  ExpectSameBits(*lanes, *scalar, "vector and scalar kernels");
}

// The history is carried across rebuilds with the pair: a run whose list is
// rebuilt every step (skin ~0) matches one with a wide skin to rounding.
TEST(RollingResistance, TheHistorySurvivesRebuildsAndReordering) {
  auto run = [](double skin) {
    Material m{"m", 1e7, 0.25, 2650.0, 0.0, 0.6};  // no friction: the model's torque alone
    m.rolling_friction = 0.3;
    EngineConfig config;
    config.time_step = 1e-7;
    config.skin = skin;
    auto sim = std::make_unique<Simulation>(std::vector<Material>{m}, config);
    // A sphere pressed on another and turning about a tangent, and a third
    // drifting by to move the particles' order.
    sim->AddParticle(0, 1e-3, 0, {0, 0, 0}, {}, {0, 30.0, 0});
    sim->AddParticle(1, 1e-3, 0, {2e-3 - 3e-6, 0, 0});
    sim->AddParticle(2, 1e-3, 0, {-6e-3, 4e-3, 0}, {0.5, 0, 0});
    sim->Initialize();
    for (int step = 0; step < 500; ++step) sim->Step();  // before they part
    return sim;
  };
  auto wide = run(1e-3);
  auto narrow = run(1e-9);
  EXPECT_GT(narrow->neighbor_list().build_count(), 400u);
  EXPECT_LE(wide->neighbor_list().build_count(), 2u);
  const Vec3 tw = wide->particles().torque[*wide->IndexOf(0)];
  const Vec3 tn = narrow->particles().torque[*narrow->IndexOf(0)];
  ASSERT_GT(Norm(tw), 0.0);
  EXPECT_NEAR(tn.y / tw.y, 1.0, 1e-9);
}

// A wall contact's history follows its particle when a rebuild reorders the
// particles: a sphere held against a wall by gravity, turning, while another
// passes it in the cells' order; rebuilt every step or hardly ever, the
// turning sphere's torque agrees to rounding.
TEST(RollingResistance, AWallContactsHistoryFollowsItsParticle) {
  auto run = [](double skin) {
    Material m{"m", 1e7, 0.25, 2650.0, 0.0, 0.6};
    m.rolling_friction = 0.3;
    EngineConfig config;
    config.time_step = 1e-6;
    config.skin = skin;
    config.gravity = {-9.81, 0, 0};
    auto sim = std::make_unique<Simulation>(std::vector<Material>{m}, config);
    sim->AddWall(MakePlane({0, 0, 0}, {1, 0, 0}, 0, 0.0));
    // At its static overlap (m g / k_n)^(2/3), so that it stays in contact.
    const double mass = 2650.0 * 4.0 / 3.0 * std::acos(-1.0) * 1e-9;
    const double k_n = 4.0 / 3.0 * 1e7 / (2.0 * (1.0 - 0.25 * 0.25)) * std::sqrt(1e-3);
    const double delta = std::pow(mass * 9.81 / k_n, 2.0 / 3.0);
    sim->AddParticle(0, 1e-3, 0, {1e-3 - delta, 0, 0}, {}, {0, 20.0, 0});
    // It passes below the first, and ahead of it in the cells' order.
    sim->AddParticle(1, 1e-3, 0, {6e-3, 3e-3, 2e-3}, {0, 0, -1.0});
    sim->Initialize();
    const std::size_t first = *sim->IndexOf(0);
    for (int step = 0; step < 6000; ++step) sim->Step();
    return std::make_pair(std::move(sim), first);
  };
  auto [wide, wide_first] = run(20e-3);
  auto [narrow, narrow_first] = run(1e-9);
  EXPECT_NE(*narrow->IndexOf(0), narrow_first) << "the particles were not reordered";
  EXPECT_LE(wide->neighbor_list().build_count(), 2u);
  EXPECT_GT(narrow->neighbor_list().build_count(), 5000u);
  const Vec3 tw = wide->particles().torque[*wide->IndexOf(0)];
  const Vec3 tn = narrow->particles().torque[*narrow->IndexOf(0)];
  ASSERT_GT(std::abs(tw.y), 0.0);
  EXPECT_NEAR(tn.y / tw.y, 1.0, 1e-9);
  EXPECT_NEAR(Norm(wide->WallModelHistory(0, 0, *wide->IndexOf(0))),
              Norm(narrow->WallModelHistory(0, 0, *narrow->IndexOf(0))), 1e-12);
}

TEST(RollingResistance, OffByDefault) {
  Material m;
  EXPECT_EQ(m.rolling_friction, 0.0);
  Simulation sim({m}, EngineConfig{});
  sim.AddParticle(0, 1e-3, 0, {0, 0, 0});
  sim.Initialize();
  EXPECT_EQ(sim.contact_model_count(), 0u);
  EXPECT_EQ(sim.model_history_size(), 0u);
}

}  // namespace
}  // namespace gyrocomp::core::testing
