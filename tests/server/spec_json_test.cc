// The JSON form: what parses, what does not and what the error says, and
// what the printer writes.
#include "spec_json.h"

#include <gmock/gmock.h>
#include <google/protobuf/util/message_differencer.h>
#include <gtest/gtest.h>

#include <string>

#include "gyrocomp/v1/result.pb.h"

namespace gyrocomp::server {
namespace {

using ::testing::HasSubstr;

TEST(ParseJobSpecJsonTest, ParsesAFreeScene) {
  v1::JobSpec spec;
  std::string error;
  ASSERT_TRUE(ParseJobSpecJson(R"({"free_scene": {
      "particles": [{"radius": 1e-3, "velocity": {"x": 0.5}}],
      "duration": 1e-3, "seed": 9, "output": {"trajectory_particles": [0]}}})",
                               &spec, &error))
      << error;
  ASSERT_EQ(spec.scene_case(), v1::JobSpec::kFreeScene);
  const v1::FreeScene& scene = spec.free_scene();
  EXPECT_EQ(scene.particles(0).radius(), 1e-3);
  EXPECT_EQ(scene.particles(0).velocity().x(), 0.5);
  EXPECT_EQ(scene.duration(), 1e-3);
  EXPECT_EQ(scene.seed(), 9u);
  EXPECT_EQ(scene.output().trajectory_particles(0), 0);
  EXPECT_FALSE(scene.has_rayleigh_fraction());
}

TEST(ParseJobSpecJsonTest, MalformedJsonIsAnErrorThatQuotesTheText) {
  v1::JobSpec spec;
  std::string error;
  EXPECT_FALSE(ParseJobSpecJson(R"({"free_scene": {"duration": 1,, }})", &spec, &error));
  EXPECT_THAT(error, HasSubstr("invalid job spec: "));
  EXPECT_THAT(error, HasSubstr("\"duration\": 1,,"));
}

TEST(ParseJobSpecJsonTest, TruncatedJsonIsAnError) {
  v1::JobSpec spec;
  std::string error;
  EXPECT_FALSE(ParseJobSpecJson(R"({"free_scene": {"duration": 1)", &spec, &error));
  EXPECT_THAT(error, HasSubstr("invalid job spec: "));
}

// A misspelt field must not silently take its default.
TEST(ParseJobSpecJsonTest, AnUnknownFieldIsNamedWithItsPath) {
  v1::JobSpec spec;
  std::string error;
  EXPECT_FALSE(ParseJobSpecJson(
      R"({"free_scene": {"particles": [{"radius": 1e-3, "positon": {"x": 1}}]}})", &spec, &error));
  EXPECT_THAT(error, HasSubstr("positon"));
  EXPECT_THAT(error, HasSubstr("free_scene.particles[0]"));
}

TEST(ParseJobSpecJsonTest, AnUnknownSceneIsNamed) {
  v1::JobSpec spec;
  std::string error;
  EXPECT_FALSE(ParseJobSpecJson(R"({"free_scen": {}})", &spec, &error));
  EXPECT_THAT(error, HasSubstr("free_scen"));
}

TEST(ParseJobSpecJsonTest, AWrongTypeNamesTheField) {
  v1::JobSpec spec;
  std::string error;
  EXPECT_FALSE(ParseJobSpecJson(R"({"free_scene": {"duration": "long"}})", &spec, &error));
  EXPECT_THAT(error, HasSubstr("free_scene.duration"));
}

TEST(ParseJobSpecJsonTest, ASpecWithoutASceneIsAnError) {
  v1::JobSpec spec;
  std::string error;
  EXPECT_FALSE(ParseJobSpecJson("{}", &spec, &error));
  EXPECT_THAT(error, HasSubstr("sets no scene"));
}

TEST(PrintJsonTest, UsesProtoFieldNamesAndPrintsZeros) {
  v1::FreeSceneResult result;
  result.set_status(v1::FreeSceneResult::SUCCEEDED);
  result.mutable_statistics()->set_ns_per_particle_step(3.0);
  const std::string json = PrintJson(result);
  EXPECT_THAT(json, HasSubstr("\"status\": \"SUCCEEDED\""));
  EXPECT_THAT(json, HasSubstr("\"ns_per_particle_step\": 3"));
  EXPECT_THAT(json, HasSubstr("\"simulated_time\": 0"));
  // An unset message stays out: a success carries no "failure".
  EXPECT_EQ(json.find("\"failure\""), std::string::npos);
}

TEST(PrintJsonTest, AFailedResultSaysSo) {
  v1::FreeSceneResult result;
  result.set_status(v1::FreeSceneResult::FAILED);
  result.mutable_failure()->set_guard("overlap");
  const std::string json = PrintJson(result);
  EXPECT_THAT(json, HasSubstr("\"status\": \"FAILED\""));
  EXPECT_THAT(json, HasSubstr("\"guard\": \"overlap\""));
}

TEST(PrintJsonTest, RoundTrips) {
  v1::JobSpec spec;
  std::string error;
  ASSERT_TRUE(ParseJobSpecJson(R"({"free_scene": {
      "materials": [{"youngs_modulus": 1e9}],
      "particles": [{"radius": 1e-3}], "duration": 1e-3,
      "guards": {"check_interval": 10}}})",
                               &spec, &error))
      << error;
  v1::JobSpec again;
  ASSERT_TRUE(ParseJobSpecJson(PrintJson(spec), &again, &error)) << error;
  EXPECT_TRUE(google::protobuf::util::MessageDifferencer::Equals(spec, again));
  // Unset `optional` fields stay unset through the round trip.
  EXPECT_FALSE(again.free_scene().materials(0).has_density());
  EXPECT_FALSE(again.free_scene().guards().has_max_overlap_ratio());
}

}  // namespace
}  // namespace gyrocomp::server
