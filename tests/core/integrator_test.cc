// The integrator's per-sphere passes (four spheres at a time with AVX2) give
// the bits of the plain Vec3 formulas, for counts and ranges that leave a
// tail of fewer than four, and touch nothing outside their range.
#include "integrate/integrator.h"

#include <gtest/gtest.h>

#include <cstring>

#include "gyrocomp/core/random.h"

namespace gyrocomp::core::testing {
namespace {

Particles RandomParticles(int n, std::uint64_t seed) {
  Random rng(seed);
  Particles p;
  const auto v = [&](double s) {
    return Vec3{rng.Uniform(-s, s), rng.Uniform(-s, s), rng.Uniform(-s, s)};
  };
  for (int i = 0; i < n; ++i) {
    p.Add(i, rng.Uniform(0.8e-3, 1.2e-3), rng.Uniform(2000, 3000), 0, v(1e-2), v(0.3), v(50.0));
    p.force[i] = v(1e-2);
    p.torque[i] = v(1e-6);
  }
  return p;
}

bool SameBits(const Vec3& a, const Vec3& b) { return std::memcmp(&a, &b, sizeof(Vec3)) == 0; }

struct Range {
  int n;
  std::size_t begin, end;
};

class IntegratorPasses : public ::testing::TestWithParam<Range> {};

TEST_P(IntegratorPasses, HalfKickGivesTheVec3FormulasBits) {
  const Range r = GetParam();
  for (const bool rotation : {true, false}) {
    Particles p = RandomParticles(r.n, 3);
    const Particles before = p;
    const double dt = 1.3e-7, half = 0.5 * dt;
    HalfKick(p, dt, rotation, r.begin, r.end);
    for (std::size_t i = 0; i < p.size(); ++i) {
      const bool in = i >= r.begin && i < r.end;
      Vec3 v = before.velocity[i], w = before.angular_velocity[i];
      if (in) v += before.force[i] * (half * before.inv_mass[i]);
      if (in && rotation) w += before.torque[i] * (half * before.inv_inertia[i]);
      EXPECT_TRUE(SameBits(p.velocity[i], v)) << i;
      EXPECT_TRUE(SameBits(p.angular_velocity[i], w)) << i;
    }
  }
}

TEST_P(IntegratorPasses, PredictVelocitiesGivesTheVec3FormulasBits) {
  const Range r = GetParam();
  for (const bool rotation : {true, false}) {
    const Particles p = RandomParticles(r.n, 5);
    const double dt = 2.1e-7, half = 0.5 * dt;
    std::vector<Vec3> v(p.size(), Vec3{7, 7, 7}), w(p.size(), Vec3{7, 7, 7});
    PredictVelocities(p, dt, rotation, v.data(), w.data(), r.begin, r.end);
    for (std::size_t i = 0; i < p.size(); ++i) {
      const bool in = i >= r.begin && i < r.end;
      const Vec3 ev = in ? p.velocity[i] + p.force[i] * (half * p.inv_mass[i]) : Vec3{7, 7, 7};
      const Vec3 ew = !in        ? Vec3{7, 7, 7}
                      : rotation ? p.angular_velocity[i] + p.torque[i] * (half * p.inv_inertia[i])
                                 : p.angular_velocity[i];
      EXPECT_TRUE(SameBits(v[i], ev)) << i;
      EXPECT_TRUE(SameBits(w[i], ew)) << i;
    }
  }
}

TEST_P(IntegratorPasses, ResetForcesGivesTheWeightAndNoTorque) {
  const Range r = GetParam();
  Particles p = RandomParticles(r.n, 9);
  const Particles before = p;
  const Vec3 g{0.3, -1.7, -9.81};
  ResetForces(p, g, r.begin, r.end);
  for (std::size_t i = 0; i < p.size(); ++i) {
    const bool in = i >= r.begin && i < r.end;
    EXPECT_TRUE(SameBits(p.force[i], in ? g * before.Mass(i) : before.force[i])) << i;
    EXPECT_TRUE(SameBits(p.torque[i], in ? Vec3{} : before.torque[i])) << i;
  }
}

INSTANTIATE_TEST_SUITE_P(Ranges, IntegratorPasses,
                         ::testing::Values(Range{11, 0, 11}, Range{16, 0, 16}, Range{17, 3, 14},
                                           Range{3, 0, 3}, Range{9, 2, 2}));

}  // namespace
}  // namespace gyrocomp::core::testing
