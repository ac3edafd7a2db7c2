// The JSON form (proto/io/message_json.h, shared by the CLI and
// gyrocomp-sim): what parses, what does not and what the error says, and
// what the printer writes.
#include "io/message_json.h"

#include <gmock/gmock.h>
#include <google/protobuf/util/message_differencer.h>
#include <gtest/gtest.h>

#include <limits>
#include <string>

#include "gyrocomp/v1/result.pb.h"

namespace gyrocomp::message_json {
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

// The message's own units, as a lab writes them.
TEST(ParseJobSpecJsonTest, ParsesAGyratoryScene) {
  v1::JobSpec spec;
  std::string error;
  ASSERT_TRUE(ParseJobSpecJson(R"({"gyratory": {
      "pressure_kpa": 250, "speed_rpm": 60, "tilt_deg": 1.25, "viscosity_cp": 0,
      "mean_diameter_mm": 3, "lubrication_cutoff_max_d": 0.5,
      "material": {"friction": 0.4}, "particle_count": 500, "gyrations": 30,
      "histogram_times": [0.5, 1], "guards": {"max_overlap_ratio": 0.03}}})",
                               &spec, &error))
      << error;
  ASSERT_EQ(spec.scene_case(), v1::JobSpec::kGyratory);
  const v1::GyratoryScene& g = spec.gyratory();
  EXPECT_EQ(g.pressure_kpa(), 250.0);
  EXPECT_EQ(g.speed_rpm(), 60.0);
  EXPECT_EQ(g.tilt_deg(), 1.25);
  ASSERT_TRUE(g.has_viscosity_cp());  // an explicit 0 (dry) is not "unset"
  EXPECT_EQ(g.viscosity_cp(), 0.0);
  EXPECT_EQ(g.mean_diameter_mm(), 3.0);
  EXPECT_EQ(g.lubrication_cutoff_max_d(), 0.5);
  EXPECT_FALSE(g.has_lubrication_cutoff_min_d());
  EXPECT_EQ(g.material().friction(), 0.4);
  EXPECT_EQ(g.particle_count(), 500);
  EXPECT_EQ(g.gyrations(), 30.0);
  EXPECT_EQ(g.histogram_times_size(), 2);
  EXPECT_EQ(g.guards().max_overlap_ratio(), 0.03);
  EXPECT_FALSE(g.has_stiffness_scale());
}

// A lab that writes the SI name of a unit-suffixed field learns the right one.
TEST(ParseJobSpecJsonTest, AnSiNameInAGyratorySceneIsAnUnknownField) {
  v1::JobSpec spec;
  std::string error;
  EXPECT_FALSE(ParseJobSpecJson(R"({"gyratory": {"pressure": 1e5}})", &spec, &error));
  EXPECT_THAT(error, HasSubstr("pressure"));
  EXPECT_THAT(error, HasSubstr("gyratory"));
}

TEST(ParseJobSpecJsonTest, AWrongTypeInAGyratorySceneNamesTheField) {
  v1::JobSpec spec;
  std::string error;
  EXPECT_FALSE(ParseJobSpecJson(R"({"gyratory": {"speed_rpm": "fast"}})", &spec, &error));
  EXPECT_THAT(error, HasSubstr("gyratory.speed_rpm"));
}

TEST(ParseJobSpecJsonTest, TwoScenesAreAnError) {
  v1::JobSpec spec;
  std::string error;
  EXPECT_FALSE(ParseJobSpecJson(R"({"free_scene": {}, "gyratory": {}})", &spec, &error));
  EXPECT_THAT(error, HasSubstr("invalid job spec: "));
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
  EXPECT_THAT(error, HasSubstr("\"gyratory\""));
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

TEST(PrintJsonTest, AGyratoryResultRoundTripsThroughAJobResult) {
  v1::JobResult job;
  v1::GyratoryResult* result = job.mutable_gyratory();
  result->set_status(v1::GyratoryResult::SUCCEEDED);
  result->set_stop_reason("gyrations");
  v1::CompactionSample* sample = result->add_samples();
  sample->set_solid_fraction(0.6123456789012345);
  result->add_samples()->set_visco_plastic_solid_fraction(0.0);
  v1::CompactionFit* fit = result->mutable_fits()->add_laws();
  fit->add_parameters()->set_standard_error(std::numeric_limits<double>::infinity());
  const std::string json = PrintJson(job);
  EXPECT_THAT(json, HasSubstr("\"gyratory\""));
  EXPECT_THAT(json, HasSubstr("\"status\": \"SUCCEEDED\""));
  EXPECT_THAT(json, HasSubstr("\"standard_error\": \"Infinity\""));
  // An unset optional stays out; a set one is printed even at zero.
  EXPECT_EQ(json.find("\"visco_plastic_solid_fraction\""),
            json.rfind("\"visco_plastic_solid_fraction\""));
  v1::JobResult again;
  std::string error;
  ASSERT_TRUE(ParseJson(json, &again, &error)) << error;
  EXPECT_TRUE(google::protobuf::util::MessageDifferencer::Equals(job, again));
  EXPECT_FALSE(again.gyratory().samples(0).has_visco_plastic_solid_fraction());
  EXPECT_TRUE(again.gyratory().samples(1).has_visco_plastic_solid_fraction());
}

}  // namespace
}  // namespace gyrocomp::message_json
