// Undamped normal impacts against Hertz theory: contact duration and peak
// overlap within 0.5%, kinetic energy recovered within 0.1%; on an elastic
// wall of the sphere's material and on a rigid one (E* = E / (1 - nu^2)).
#include <gtest/gtest.h>

#include "impact_harness.h"

namespace gyrocomp::core::testing {
namespace {

struct Case {
  Material material;
  double speed;
  bool wall;
  bool rigid = false;
};

class HertzImpact : public ::testing::TestWithParam<Case> {};

TEST_P(HertzImpact, MatchesTheory) {
  const Case& c = GetParam();
  ImpactSetup s;
  s.material = c.material;
  s.velocity = {0, 0, -c.speed};
  s.against_wall = c.wall;
  s.rigid_wall = c.rigid;
  const ImpactResult r = RunImpact(s);
  const double vn = c.wall ? c.speed : 2.0 * c.speed;
  const double tc = TheoryContactDuration(r.effective_youngs, r.effective_radius,
                                          r.effective_mass, vn);
  const double dmax = TheoryPeakOverlap(r.effective_youngs, r.effective_radius, r.effective_mass, vn);
  EXPECT_NEAR(r.duration / tc, 1.0, 0.005) << "duration " << r.duration << " vs " << tc;
  EXPECT_NEAR(r.peak_overlap / dmax, 1.0, 0.005) << "peak " << r.peak_overlap << " vs " << dmax;
  EXPECT_NEAR(r.kinetic_after / r.kinetic_before, 1.0, 0.001);
  // Head-on: the rebound is straight back.
  EXPECT_NEAR(r.velocity_after.z / c.speed, 1.0, 0.001);
}

std::vector<Case> Cases() {
  std::vector<Case> out;
  for (const Material& m : {Glass(), Steel(), Letter(), Rubber()}) {
    for (double v : {0.01, 0.1, 1.0, 3.0}) {
      out.push_back({m, v, false});
      out.push_back({m, v, true});
      out.push_back({m, v, true, true});
    }
  }
  return out;
}

INSTANTIATE_TEST_SUITE_P(MaterialsSpeedsWalls, HertzImpact, ::testing::ValuesIn(Cases()),
                         [](const auto& test_info) {
                           const Case& c = test_info.param;
                           return c.material.name + "_" +
                                  std::to_string(static_cast<int>(c.speed * 1000)) + "mm_s_" +
                                  (c.rigid ? "rigid_wall" : c.wall ? "wall" : "pair");
                         });

// The rigid option matters: a rigid flat's contact is shorter and shallower
// than on a wall of the sphere's own material (E* twice as large), by the
// factors Hertz theory gives, 2^(-2/5) on both.
TEST(RigidWall, StiffensTheContactAsHertzTheorySays) {
  ImpactSetup s;
  s.material = Letter();
  s.against_wall = true;
  const ImpactResult elastic = RunImpact(s);
  s.rigid_wall = true;
  const ImpactResult rigid = RunImpact(s);
  EXPECT_NEAR(rigid.effective_youngs / elastic.effective_youngs, 2.0, 1e-12);
  EXPECT_NEAR(rigid.duration / elastic.duration, std::pow(2.0, -0.4), 0.005);
  EXPECT_NEAR(rigid.peak_overlap / elastic.peak_overlap, std::pow(2.0, -0.4), 0.005);
}

// The rigid wall's shear modulus is the particle's term alone too.
TEST(RigidWall, EffectiveModuliTakeOnlyTheParticlesTerm) {
  const Material m = Steel();
  const Material soft = Rubber();
  EXPECT_DOUBLE_EQ(EffectiveYoungsModulusOnRigid(m), 210e9 / (1.0 - 0.09));
  EXPECT_DOUBLE_EQ(EffectiveShearModulusOnRigid(m), 210e9 / (2.0 * 1.7 * 1.3));
  // An elastic wall of any material is softer than the rigid one.
  EXPECT_LT(EffectiveYoungsModulus(m, soft), EffectiveYoungsModulusOnRigid(m));
  EXPECT_LT(EffectiveShearModulus(m, m), EffectiveShearModulusOnRigid(m));
}

}  // namespace
}  // namespace gyrocomp::core::testing
