// Validation reports every violation at once with field, value and range.
#include <gtest/gtest.h>

#include <algorithm>

#include "gyrocomp/core/validation.h"
#include "scene_fixtures.h"

namespace gyrocomp::core::testing {
namespace {

bool Names(const std::vector<Violation>& v, const std::string& field) {
  return std::any_of(v.begin(), v.end(), [&](const Violation& x) { return x.field == field; });
}

TEST(Validation, GoodSpecsPass) {
  EXPECT_TRUE(ValidateFreeScene(SettlingBox(1)).empty());
  EXPECT_TRUE(ValidateFreeScene(TwoSpheres(1.0)).empty());
}

TEST(Validation, AllViolationsAtOnce) {
  FreeSceneSpec s = TwoSpheres(1.0);
  s.materials[0].poisson_ratio = 0.7;
  s.materials[0].restitution = 0.0;
  s.particles[1].radius = -1.0;
  s.particles[0].material = 3;
  s.duration = 0.0;
  s.rayleigh_fraction = 2.0;
  s.lubrication.viscosity = 0.1;  // cut-offs left at zero
  s.output.trajectory_particles = {7};
  PlaneSpec plane;
  plane.normal = {0, 0, 0};
  plane.target_pressure = 1e3;  // no area or mass
  s.planes.push_back(plane);
  const std::vector<Violation> v = ValidateFreeScene(s);
  for (const char* field :
       {"free_scene.materials[0].poisson_ratio", "free_scene.materials[0].restitution",
        "free_scene.particles[1].radius", "free_scene.particles[0].material",
        "free_scene.duration", "free_scene.rayleigh_fraction",
        "free_scene.lubrication.cutoff_min", "free_scene.lubrication.cutoff_max",
        "free_scene.output.trajectory_particles[0]", "free_scene.planes[0].normal",
        "free_scene.planes[0].area", "free_scene.planes[0].mass"}) {
    EXPECT_TRUE(Names(v, field)) << "missing " << field << "\n" << FormatViolations(v);
  }
  EXPECT_EQ(v.size(), 12u) << FormatViolations(v);
  const std::string text = FormatViolations(v);
  EXPECT_NE(text.find("free_scene.particles[1].radius = -1: allowed > 0 and <= 10 m"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("0 to 0"), std::string::npos) << text;  // the material index range
}

TEST(Validation, AServoPlaneMayNotAlsoMoveAtAGivenVelocity) {
  FreeSceneSpec s = SettlingBox(1);
  s.planes.back().velocity = {0, 0, -0.1};
  EXPECT_TRUE(Names(ValidateFreeScene(s), "free_scene.planes[5].velocity"));
}

TEST(Validation, NoParticlesAtAll) {
  FreeSceneSpec s;
  s.duration = 1.0;
  EXPECT_TRUE(Names(ValidateFreeScene(s), "free_scene.particles"));
}

TEST(Validation, NonFiniteNumbersAreRejected) {
  FreeSceneSpec s = TwoSpheres(1.0);
  s.particles[0].velocity.x = std::nan("");
  s.gravity.z = INFINITY;
  const auto v = ValidateFreeScene(s);
  EXPECT_TRUE(Names(v, "free_scene.particles[0].velocity"));
  EXPECT_TRUE(Names(v, "free_scene.gravity"));
}

TEST(Validation, RandomFillBoxMustHoldTheSpheres) {
  FreeSceneSpec s = SettlingBox(1);
  s.random_fill->box_max = {0.001, 0.01, 0.01};
  EXPECT_TRUE(Names(ValidateFreeScene(s), "free_scene.random_fill.box_max"));
}

TEST(Validation, TooManyTrajectorySamples) {
  FreeSceneSpec s = TwoSpheres(1.0);
  s.duration = 10.0;
  s.output.trajectory_interval = 1e-9;
  EXPECT_TRUE(Names(ValidateFreeScene(s), "free_scene.output.trajectory_interval"));
}

TEST(Validation, AnOverfullRandomFillFailsCleanly) {
  FreeSceneSpec s = SettlingBox(1);
  s.random_fill->count = 5000;  // cannot fit in a 1 x 1 x 2 cm box
  const FreeSceneResult r = RunFreeScene(s);
  ASSERT_TRUE(r.failure.has_value());
  EXPECT_EQ(r.failure->guard, "insertion");
  EXPECT_NE(r.failure->message.find("free_scene.random_fill"), std::string::npos);
}

}  // namespace
}  // namespace gyrocomp::core::testing
