// The vector pair loop, with four lanes (AVX2) and with eight (AVX-512),
// gives the scalar loop's bits: positions, velocities,
// spins, forces, torques and contact histories after hundreds of steps of a
// dense, spinning, partly sliding lattice, dry and wet, with and without
// friction and damping, with mixed materials, on two threads and with rows
// of pairs longer than the loop's chunk, and with contacts that open and
// close again.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <string>
#include <tuple>

#include "gyrocomp/core/random.h"
#include "gyrocomp/core/simulation.h"

namespace gyrocomp::core::testing {
namespace {

struct Variant {
  const char* name;
  double friction = 0.4;
  double restitution = 0.6;
  double viscosity = 0.0;   // Pa s
  bool mixed = false;       // every third sphere frictionless and elastic
  int threads = 1;
  double reach = 2e-3;      // lubrication h_max, m
  double speed = 0.2;       // largest initial velocity component, m/s
  bool moving_walls = false;  // a rising floor and a gyrating mold
  bool single = false;        // the lubrication law in single precision (the knob)
};
void PrintTo(const Variant& v, std::ostream* os) { *os << v.name; }

std::unique_ptr<Simulation> Lattice(const Variant& v, bool vector_kernel, int lanes = 0) {
  std::vector<Material> materials{
      Material{"a", 1e7, 0.25, 2650.0, v.friction, v.restitution},
      Material{"b", 2e7, 0.3, 2500.0, 0.0, 1.0}};
  EngineConfig config;
  config.time_step = 2e-7;
  config.threads = v.threads;
  config.min_pairs_per_thread = 0;  // the team even for this small lattice
  config.vector_kernel = vector_kernel;
  config.vector_lanes = lanes;
  config.gravity = {0, 0, -9.81};
  if (v.viscosity > 0.0) config.lubrication = {v.viscosity, v.reach, 2e-4, false, v.single};
  auto sim = std::make_unique<Simulation>(materials, config);
  Random rng(7);
  const double r = 1e-3, spacing = 1.97 * r;  // most neighbours overlap
  std::int64_t id = 0;
  for (int ix = 0; ix < 8; ++ix)
    for (int iy = 0; iy < 8; ++iy)
      for (int iz = 0; iz < 8; ++iz) {
        const Vec3 x{ix * spacing, iy * spacing, iz * spacing};
        const double u = v.speed;
        const Vec3 vel{rng.Uniform(-u, u), rng.Uniform(-u, u), rng.Uniform(-u, u)};
        const Vec3 spin{rng.Uniform(-50, 50), rng.Uniform(-50, 50), rng.Uniform(-50, 50)};
        const int material = v.mixed && id % 3 == 0 ? 1 : 0;
        sim->AddParticle(id++, r * rng.Uniform(0.9, 1.1), material, x, vel, spin);
      }
  Wall floor = MakePlane({0, 0, -1e-3}, {0, 0, 1}, 0, 0.3);
  Wall mold = MakeCylinder({7e-3, 7e-3, 0}, {0, 0, 1}, 9e-3, 0, 0.3);
  if (v.moving_walls) {
    floor.velocity = {0, 0, 0.05};
    Gyration g;
    g.tilt = 0.02;
    g.speed = 20.0;
    mold.gyration = g;
  }
  sim->AddWall(floor);
  sim->AddWall(mold);
  sim->Initialize();
  return sim;
}

template <typename T>
bool SameBits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
}

class VectorKernel : public ::testing::TestWithParam<std::tuple<Variant, int>> {};

TEST_P(VectorKernel, GivesTheScalarLoopsBits) {
  if (!Simulation::VectorKernelAvailable()) GTEST_SKIP() << "no AVX2 on this CPU";
  const auto& [v, lanes] = GetParam();
  if (Simulation::WidestVectorLanes() < lanes) GTEST_SKIP() << "no AVX-512 on this CPU";
  auto scalar = Lattice(v, false);
  auto vector = Lattice(v, true, lanes);
  ASSERT_FALSE(scalar->vector_kernel());
  ASSERT_EQ(scalar->vector_lanes(), 0);
  ASSERT_TRUE(vector->vector_kernel());
  ASSERT_EQ(vector->vector_lanes(), lanes);
  ASSERT_EQ(vector->threads_active(), v.threads > 1);
  std::int64_t sliding_seen = 0, wall_contacts_seen = 0;
  for (int step = 0; step < 400; ++step) {
    scalar->Step();
    vector->Step();
    sliding_seen += scalar->sliding_contacts();
    ASSERT_EQ(scalar->sliding_contacts(), vector->sliding_contacts()) << "step " << step;
    ASSERT_EQ(scalar->last_max_overlap_ratio(), vector->last_max_overlap_ratio()) << step;
    ASSERT_EQ(scalar->last_max_overlap_particle(), vector->last_max_overlap_particle()) << step;
    for (std::size_t w = 0; w < scalar->walls().size(); ++w) {
      const Wall& a = scalar->walls()[w];
      const Wall& b = vector->walls()[w];
      ASSERT_EQ(std::memcmp(&a.load, &b.load, sizeof(Vec3)), 0) << "wall " << w << " step " << step;
      ASSERT_EQ(a.normal_load, b.normal_load) << "wall " << w << " step " << step;
      ASSERT_EQ(a.contact_stiffness, b.contact_stiffness) << "wall " << w << " step " << step;
      ASSERT_EQ(a.contacts, b.contacts) << "wall " << w << " step " << step;
      wall_contacts_seen += a.contacts;
    }
  }
  const Particles& a = scalar->particles();
  const Particles& b = vector->particles();
  EXPECT_TRUE(SameBits(a.position, b.position));
  EXPECT_TRUE(SameBits(a.velocity, b.velocity));
  EXPECT_TRUE(SameBits(a.angular_velocity, b.angular_velocity));
  EXPECT_TRUE(SameBits(a.force, b.force));
  EXPECT_TRUE(SameBits(a.torque, b.torque));
  EXPECT_TRUE(SameBits(scalar->neighbor_list().history(), vector->neighbor_list().history()));
  // The scene exercises what it claims: contacts, and sliding where there is friction.
  EXPECT_GT(scalar->last_max_overlap_ratio(), 0.0);
  EXPECT_GT(wall_contacts_seen, 0);
  for (std::size_t w = 0; w < scalar->walls().size(); ++w) {
    for (std::size_t i = 0; i < a.position.size(); ++i) {
      ASSERT_EQ(std::memcmp(&scalar->WallHistory(w, i), &vector->WallHistory(w, i), sizeof(Vec3)),
                0)
          << "wall " << w << " particle " << i;
    }
  }
  if (v.friction > 0.0) {
    EXPECT_GT(sliding_seen, 0);
  }
}

INSTANTIATE_TEST_SUITE_P(
    Scenes, VectorKernel,
    ::testing::Combine(
        ::testing::Values(
            Variant{"dry"}, Variant{"frictionless", 0.0}, Variant{"undamped", 0.4, 1.0},
            Variant{"wet", 0.4, 0.6, 0.1}, Variant{"wet_frictionless", 0.0, 0.6, 0.1},
            Variant{"mixed", 0.4, 0.6, 0.0, true}, Variant{"mixed_wet", 0.4, 0.6, 0.05, true},
            Variant{"two_threads_wet", 0.4, 0.6, 0.1, false, 2},
            // Rows of about 150 pairs: longer than the loop's chunk of hits.
            Variant{"wet_wide_reach", 0.4, 0.6, 0.1, false, 1, 6e-3},
            // Elastic and fast enough that contacts open (with some
            // history left: damping would zero it as they open) and
            // close again: opened pairs' histories must be cleared.
            Variant{"rattling", 0.4, 1.0, 0.0, false, 1, 2e-3, 1.0},
            Variant{"rattling_two_threads", 0.4, 1.0, 0.0, false, 2, 2e-3, 1.0},
            Variant{"moving_walls", 0.4, 0.6, 0.0, false, 1, 2e-3, 0.2, true},
            Variant{"moving_walls_mixed_two_threads", 0.4, 0.6, 0.0, true, 2, 2e-3, 0.2, true},
            // The single-precision lubrication knob: its float lanes, two
            // blocks at a time, an odd last block, two threads.
            Variant{"wet_single", 0.4, 0.6, 0.1, false, 1, 2e-3, 0.2, false, true},
            Variant{"mixed_wet_single_two_threads", 0.4, 0.6, 0.05, true, 2, 2e-3, 0.2, false, true},
            Variant{"wet_wide_reach_single", 0.4, 0.6, 0.1, false, 1, 6e-3, 0.2, false, true}),
        ::testing::Values(4, 8)),
    [](const ::testing::TestParamInfo<std::tuple<Variant, int>>& p) {
      return std::string(std::get<0>(p.param).name) + "_lanes" +
             std::to_string(std::get<1>(p.param));
    });

// FNV-1a of the particles' positions, velocities and spins.
std::uint64_t StateHash(const Particles& p) {
  std::uint64_t h = 1469598103934665603ULL;
  for (const std::vector<Vec3>* field : {&p.position, &p.velocity, &p.angular_velocity}) {
    const auto* bytes = reinterpret_cast<const unsigned char*>(field->data());
    for (std::size_t k = 0; k < field->size() * sizeof(Vec3); ++k) {
      h = (h ^ bytes[k]) * 1099511628211ULL;
    }
  }
  return h;
}

// The wet lattice's bits after 200 steps of the scalar loop (the vector
// loops give the same, above), pinned: a change of the lubrication law's
// arithmetic or of its summation order changes them, and should be made
// on purpose, with the golden files. Last changed by the fused
// multiply-adds in lubrication.h (std::fma). With compiler flags that fuse
// other operations (-march=native, -ffp-contract=fast on an FMA target)
// the bits differ; the Release and Debug builds of CMakeLists.txt agree.
TEST(WetBits, PinnedForTheScalarLoop) {
  auto sim = Lattice(Variant{"wet", 0.4, 0.6, 0.1}, false);
  for (int step = 0; step < 200; ++step) sim->Step();
  const std::uint64_t hash = StateHash(sim->particles());
  EXPECT_EQ(hash, 0x6a7ec44ccd17ad18ULL) << std::hex << hash;
}

TEST(VectorLanes, TheWidestByDefaultAndFourOnRequest) {
  if (!Simulation::VectorKernelAvailable()) GTEST_SKIP() << "no AVX2 on this CPU";
  EXPECT_EQ(Lattice(Variant{"dry"}, true)->vector_lanes(), Simulation::WidestVectorLanes());
  EXPECT_EQ(Lattice(Variant{"dry"}, true, 4)->vector_lanes(), 4);
  // Eight where the CPU runs them, else four.
  EXPECT_EQ(Lattice(Variant{"dry"}, true, 8)->vector_lanes(),
            std::min(8, Simulation::WidestVectorLanes()));
}

TEST(VectorLanes, OtherCountsAreRefusedNamingTheField) {
  for (const int lanes : {-1, 1, 2, 5, 16}) {
    EngineConfig config;
    config.vector_lanes = lanes;
    try {
      Simulation sim({Material{"a", 1e7, 0.25, 2650.0, 0.4, 0.6}}, config);
      FAIL() << "vector_lanes " << lanes << " was accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("vector_lanes must be 0 (widest), 4 or 8"),
                std::string::npos)
          << e.what();
    }
  }
}

}  // namespace
}  // namespace gyrocomp::core::testing
