// The gradation at the edge: mm -> m, d set to its Sauter mean before the
// fields in d, the messages that name the JSON's fields, the exclusion of the
// uniform sizes, and the fines in the result.
#include "gradation_conversion.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "gradation_fixture.h"
#include "gyrocomp/core/gradation.h"
#include "spec_conversion.h"

namespace gyrocomp::server {
namespace {

using ::testing::Contains;
using ::testing::HasSubstr;

v1::GyratoryScene Graded(double cut_mm = 2.36) {
  v1::GyratoryScene g;
  *g.mutable_gradation() = Blend125(cut_mm);
  g.set_mold_diameter_mm(150);
  g.set_gyrations(1);
  return g;
}

std::vector<std::string> Messages(const v1::GyratoryScene& scene) {
  std::vector<std::string> out;
  for (const core::Violation& v : ValidateGyratoryScene(scene)) out.push_back(v.ToString());
  return out;
}

TEST(GradationConversion, SievesInMetresAndDIsTheSauterMean) {
  v1::GyratoryScene scene = Graded();
  scene.set_lubrication_cutoff_max_d(0.5);
  scene.set_core_margin_d(1.5);
  const core::GyratorySpec s = FromProto(scene);
  ASSERT_TRUE(s.gradation.has_value());
  ASSERT_EQ(s.gradation->sieves.size(), 5u);
  EXPECT_DOUBLE_EQ(s.gradation->sieves[1].size, 12.5e-3);
  EXPECT_DOUBLE_EQ(s.gradation->sieves[1].percent_passing, 95.0);
  EXPECT_DOUBLE_EQ(s.gradation->cut, 2.36e-3);
  const double d32 = core::SimulatedSizes(*s.gradation).sauter_diameter;
  EXPECT_DOUBLE_EQ(s.mean_diameter, d32);
  EXPECT_EQ(s.size_spread, 0.0);
  // The fields in d are multiples of the gradation's d.
  EXPECT_DOUBLE_EQ(s.lubrication.cutoff_max, 0.5 * d32);
  EXPECT_DOUBLE_EQ(s.core_margin, 1.5 * d32);
  EXPECT_TRUE(Messages(scene).empty());
  EXPECT_FALSE(FromProto(v1::GyratoryScene()).gradation.has_value());
}

TEST(GradationConversion, MessagesNameTheJsonFieldsInMm) {
  v1::GyratoryScene scene = Graded();
  scene.mutable_gradation()->mutable_sieves(2)->set_percent_passing(120);
  EXPECT_THAT(
      Messages(scene),
      Contains("gyratory.gradation.sieves[2].percent_passing = 120: allowed >= 0 and <= 100"));

  scene = Graded(30);
  EXPECT_THAT(Messages(scene),
              Contains(HasSubstr("gyratory.gradation.cut_mm = 30: allowed >= 2.36 and < 19 mm")));

  scene = Graded();
  scene.mutable_gradation()->mutable_sieves(3)->set_size_mm(10);
  EXPECT_THAT(Messages(scene),
              Contains(HasSubstr("gyratory.gradation.sieves[3].size_mm = 10: allowed < "
                                 "gyratory.gradation.sieves[2].size_mm (9.5 mm)")));

  scene = Graded();
  scene.mutable_gradation()->mutable_sieves(4)->set_percent_passing(70);
  EXPECT_THAT(Messages(scene),
              Contains(HasSubstr("gyratory.gradation.sieves[4].percent_passing = 70: "
                                 "allowed <= gyratory.gradation.sieves[3]")));

  scene = Graded();
  scene.set_mold_diameter_mm(60);
  EXPECT_THAT(Messages(scene),
              Contains(HasSubstr("gyratory.mold_diameter_mm = 60: allowed >= 76 mm")));
}

TEST(GradationConversion, ExcludesTheUniformSizes) {
  v1::GyratoryScene scene = Graded();
  scene.set_mean_diameter_mm(2);
  scene.set_size_spread(0.2);
  const std::vector<std::string> m = Messages(scene);
  EXPECT_THAT(m, Contains(HasSubstr("gyratory.mean_diameter_mm = 2: allowed unset with "
                                    "gyratory.gradation")));
  EXPECT_THAT(m, Contains(HasSubstr("gyratory.size_spread = 0.2: allowed unset with "
                                    "gyratory.gradation")));
}

TEST(GradationConversion, TheResultReportsTheFines) {
  core::GyratoryResult r;
  r.samples.push_back({});
  r.samples.back().solid_fraction = 0.55;
  v1::GyratoryResult none;
  FinesToProto(r, &none);
  EXPECT_FALSE(none.has_fines());

  r.fines_volume_fraction = 0.39;
  v1::GyratoryResult out;
  FinesToProto(r, &out);
  ASSERT_TRUE(out.has_fines());
  EXPECT_DOUBLE_EQ(out.fines().aggregate_fraction(), 0.39);
  EXPECT_DOUBLE_EQ(out.fines().per_simulated_volume(), 0.39 / 0.61);
  EXPECT_DOUBLE_EQ(out.fines().specimen_fraction(), 0.55 * 0.39 / 0.61);
}

}  // namespace
}  // namespace gyrocomp::server
