// The default job: docs/examples/default.json is exactly DefaultJobSpec(),
// it is valid, and it is the letter's baseline case at the stated size.
#include "default_job.h"

#include <google/protobuf/util/message_differencer.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>

#include "gyrocomp/core/gyratory_scene.h"
#include "gyrocomp/core/validation.h"
#include "spec_conversion.h"
#include "io/message_json.h"

namespace gyrocomp::server {
namespace {

using message_json::ParseJobSpecJson;
using message_json::PrintJson;

v1::JobSpec ReadDefaultJson() {
  const std::filesystem::path path = std::filesystem::path(GYROCOMP_EXAMPLES_DIR) / "default.json";
  std::ifstream in(path);
  EXPECT_TRUE(in) << path;
  std::ostringstream text;
  text << in.rdbuf();
  v1::JobSpec spec;
  std::string error;
  EXPECT_TRUE(ParseJobSpecJson(text.str(), &spec, &error)) << error;
  return spec;
}

// The file and the function must never drift: a change to one is a change
// to both (regenerate the file from the message printed below).
TEST(DefaultJobTest, DefaultJsonIsTheDefaultJobSpec) {
  const v1::JobSpec from_file = ReadDefaultJson();
  const v1::JobSpec from_code = DefaultJobSpec();
  std::string differences;
  google::protobuf::util::MessageDifferencer differencer;
  differencer.ReportDifferencesToString(&differences);
  EXPECT_TRUE(differencer.Compare(from_code, from_file))
      << "docs/examples/default.json differs from DefaultJobSpec():\n"
      << differences << "DefaultJobSpec() as JSON:\n"
      << PrintJson(from_code);
}

TEST(DefaultJobTest, IsAValidGyratoryJob) {
  const v1::JobSpec job = DefaultJobSpec();
  ASSERT_EQ(job.scene_case(), v1::JobSpec::kGyratory);
  const auto violations = ValidateGyratoryScene(job.gyratory());
  EXPECT_TRUE(violations.empty()) << core::FormatViolations(violations);
}

TEST(DefaultJobTest, IsTheLettersBaselineAtTheStatedSize) {
  const core::GyratorySpec s = FromProto(DefaultJobSpec().gyratory());
  // The letter's baseline.
  EXPECT_DOUBLE_EQ(s.pressure, 100e3);
  // The speed: the top of the letter's range (3-100 rpm), to show the slow stage.
  EXPECT_DOUBLE_EQ(s.gyration_speed, 100.0 / 60.0);
  EXPECT_DOUBLE_EQ(s.tilt, 0.25 * std::numbers::pi / 180.0);
  EXPECT_DOUBLE_EQ(s.lubrication.viscosity, 0.1);
  EXPECT_DOUBLE_EQ(s.mean_diameter, 2e-3);
  // The mold is 10 d, not the letter's 20 d: 1000 spheres would lie 3 d deep.
  EXPECT_DOUBLE_EQ(core::GyratoryMoldDiameter(s), 10.0 * s.mean_diameter);
  EXPECT_DOUBLE_EQ(s.material.youngs_modulus, 30e9);
  EXPECT_DOUBLE_EQ(s.material.friction, 0.2);
  EXPECT_DOUBLE_EQ(s.material.restitution, 0.5);
  // The size, the softening and the stop.
  EXPECT_EQ(core::GyratoryParticleCount(s), 1000);
  EXPECT_DOUBLE_EQ(s.stiffness_scale, 0.05);
  EXPECT_DOUBLE_EQ(s.material.youngs_modulus * s.stiffness_scale, 1.5e9);
  EXPECT_DOUBLE_EQ(s.rayleigh_fraction, 0.2);
  EXPECT_DOUBLE_EQ(s.duration, 0.6);
  EXPECT_FALSE(s.load_time.has_value());  // the automatic ramp, 2 tau_i
  EXPECT_EQ(s.samples_per_decade, 10);
  EXPECT_EQ(s.gyrations, 0.0);
  EXPECT_EQ(s.target_solid_fraction, 0.0);
  EXPECT_EQ(s.seed, 1u);
}

}  // namespace
}  // namespace gyrocomp::server
