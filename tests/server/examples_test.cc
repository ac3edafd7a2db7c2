// Every spec in docs/examples parses and passes validation, so the
// documentation cannot drift from the schema. (default.json is also checked
// against DefaultJobSpec() in default_job_test.cc.)
#include <gtest/gtest.h>

#include <cctype>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "gyrocomp/core/validation.h"
#include "spec_conversion.h"
#include "io/message_json.h"

namespace gyrocomp::server {
namespace {

using message_json::ParseJobSpecJson;

std::vector<std::string> ExampleFiles() {
  std::vector<std::string> files;
  for (const auto& entry : std::filesystem::directory_iterator(GYROCOMP_EXAMPLES_DIR)) {
    if (entry.path().extension() == ".json") files.push_back(entry.path().filename().string());
  }
  return files;
}

class ExampleTest : public ::testing::TestWithParam<std::string> {};

TEST_P(ExampleTest, ParsesAndValidates) {
  std::ifstream in(std::filesystem::path(GYROCOMP_EXAMPLES_DIR) / GetParam());
  ASSERT_TRUE(in) << GetParam();
  std::ostringstream text;
  text << in.rdbuf();
  v1::JobSpec spec;
  std::string error;
  ASSERT_TRUE(ParseJobSpecJson(text.str(), &spec, &error)) << error;
  std::vector<core::Violation> violations;
  switch (spec.scene_case()) {
    case v1::JobSpec::kFreeScene:
      violations = core::ValidateFreeScene(FromProto(spec.free_scene()));
      break;
    case v1::JobSpec::kGyratory:
      violations = ValidateGyratoryScene(spec.gyratory());
      break;
    case v1::JobSpec::SCENE_NOT_SET:
      FAIL() << "no scene";
  }
  EXPECT_TRUE(violations.empty()) << core::FormatViolations(violations);
}

// A name a test id can hold: "two_spheres.json" -> "two_spheres".
std::string ExampleName(const ::testing::TestParamInfo<std::string>& info) {
  std::string name = std::filesystem::path(info.param).stem().string();
  for (char& c : name) {
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  }
  return name;
}

INSTANTIATE_TEST_SUITE_P(DocsExamples, ExampleTest, ::testing::ValuesIn(ExampleFiles()),
                         ExampleName);

TEST(DocsExamplesTest, TheDocumentedExamplesExist) {
  for (const char* name : {"two_spheres.json", "sphere_on_plane.json", "random_box.json",
                           "default.json", "gyratory_small.json"}) {
    EXPECT_TRUE(std::filesystem::exists(std::filesystem::path(GYROCOMP_EXAMPLES_DIR) / name))
        << name;
  }
}

}  // namespace
}  // namespace gyrocomp::server
