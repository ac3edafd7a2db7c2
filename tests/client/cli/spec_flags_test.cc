// A JobSpec from flags: each flag sets its field in the API's unit, the
// flags override a --spec file, the stop flags replace the file's criteria,
// and bad values or a free scene are usage errors that name the flag.
#include "spec_flags.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "errors.h"

namespace gyrocomp::cli {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

TEST(SpecFlags, EveryFlagSetsItsGyratoryFieldInTheApiUnit) {
  SpecFlags f;
  f.pressure = "0.6MPa";
  f.speed = "1Hz";
  f.viscosity = "0.1Pa.s";
  f.angle = "0.5deg";
  f.diameter = "3mm";
  f.mold_diameter = "4cm";
  f.sample_interval = "2ms";
  f.particles = "150";
  f.stiffness_scale = "0.005";
  f.seed = "42";
  f.threads = "2";
  f.ranks = "3";
  f.gyrations = "5";
  const v1::JobSpec spec = BuildJobSpec(f);
  EXPECT_EQ(spec.ranks(), 3);
  ASSERT_TRUE(spec.has_gyratory());
  const v1::GyratoryScene& g = spec.gyratory();
  EXPECT_DOUBLE_EQ(g.pressure_kpa(), 600);
  EXPECT_DOUBLE_EQ(g.speed_rpm(), 60);
  EXPECT_DOUBLE_EQ(g.viscosity_cp(), 100);
  EXPECT_DOUBLE_EQ(g.tilt_deg(), 0.5);
  EXPECT_DOUBLE_EQ(g.mean_diameter_mm(), 3);
  EXPECT_DOUBLE_EQ(g.mold_diameter_mm(), 40);
  EXPECT_DOUBLE_EQ(g.sample_interval(), 0.002);
  EXPECT_EQ(g.particle_count(), 150);
  EXPECT_DOUBLE_EQ(g.stiffness_scale(), 0.005);
  EXPECT_EQ(g.seed(), 42u);
  EXPECT_EQ(g.threads(), 2);
  EXPECT_DOUBLE_EQ(g.gyrations(), 5);
  EXPECT_EQ(g.duration(), 0);
}

TEST(SpecFlags, NoFlagsGiveAnEmptyGyratorySceneWithTheServersDefaults) {
  const v1::JobSpec spec = BuildJobSpec(SpecFlags{});
  ASSERT_TRUE(spec.has_gyratory());
  EXPECT_FALSE(spec.gyratory().has_pressure_kpa());
  EXPECT_FALSE(spec.gyratory().has_particle_count());
}

TEST(SpecFlags, ZeroViscosityIsSetNotLeftToTheDefault) {
  SpecFlags f;
  f.viscosity = "0cP";
  const v1::JobSpec spec = BuildJobSpec(f);
  EXPECT_TRUE(spec.gyratory().has_viscosity_cp());
  EXPECT_EQ(spec.gyratory().viscosity_cp(), 0);
}

class SpecFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = std::filesystem::temp_directory_path() /
            ("gyrocomp_spec_flags_" + std::to_string(::getpid()) + ".json");
  }
  void TearDown() override { std::filesystem::remove(path_); }
  void Write(const std::string& text) { std::ofstream(path_) << text; }
  std::filesystem::path path_;
};

TEST_F(SpecFileTest, FlagsOverrideTheFileAndTheStopFlagsReplaceItsCriteria) {
  Write(R"({"gyratory": {"pressure_kpa": 100, "speed_rpm": 30, "particle_count": 1000,
            "duration": 0.2, "target_solid_fraction": 0.6}})");
  SpecFlags f;
  f.spec_path = path_.string();
  f.pressure = "10kPa";
  f.gyrations = "3";
  const v1::JobSpec spec = BuildJobSpec(f);
  const v1::GyratoryScene& g = spec.gyratory();
  EXPECT_DOUBLE_EQ(g.pressure_kpa(), 10);  // the flag
  EXPECT_DOUBLE_EQ(g.speed_rpm(), 30);     // the file
  EXPECT_EQ(g.particle_count(), 1000);     // the file
  EXPECT_DOUBLE_EQ(g.gyrations(), 3);      // the flag ...
  EXPECT_EQ(g.duration(), 0);              // ... replaces the file's stop criteria
  EXPECT_EQ(g.target_solid_fraction(), 0);
}

TEST_F(SpecFileTest, WithoutStopFlagsTheFilesCriteriaStay) {
  Write(R"({"gyratory": {"duration": 0.2}})");
  SpecFlags f;
  f.spec_path = path_.string();
  f.speed = "3rpm";
  EXPECT_DOUBLE_EQ(BuildJobSpec(f).gyratory().duration(), 0.2);
}

std::string UsageErrorOf(const SpecFlags& flags) {
  try {
    BuildJobSpec(flags);
  } catch (const CliError& e) {
    EXPECT_EQ(e.code(), kUsage);
    return e.what();
  }
  ADD_FAILURE() << "accepted";
  return "";
}

TEST_F(SpecFileTest, AnUnknownFieldOrMissingFileOrNoSceneIsAUsageErrorNamingTheFile) {
  Write(R"({"gyratory": {"presure_kpa": 100}})");
  SpecFlags f;
  f.spec_path = path_.string();
  EXPECT_THAT(UsageErrorOf(f), AllOf(HasSubstr(path_.string()), HasSubstr("presure_kpa")));
  Write("{}");
  EXPECT_THAT(UsageErrorOf(f), HasSubstr("sets no scene"));
  Write("{not json");
  EXPECT_THAT(UsageErrorOf(f), HasSubstr("invalid job spec"));
  f.spec_path = "/nonexistent/spec.json";
  EXPECT_THAT(UsageErrorOf(f),
              AllOf(HasSubstr("/nonexistent/spec.json"), HasSubstr("no such file")));
}

TEST_F(SpecFileTest, AGyratoryFlagOnAFreeSceneIsRefused) {
  Write(R"({"free_scene": {"duration": 0.1}})");
  SpecFlags f;
  f.spec_path = path_.string();
  EXPECT_EQ(BuildJobSpec(f).scene_case(), v1::JobSpec::kFreeScene);
  // --ranks is the job's, not the scene's: a free scene takes it too.
  f.ranks = "2";
  EXPECT_EQ(BuildJobSpec(f).ranks(), 2);
  f.pressure = "10kPa";
  EXPECT_THAT(UsageErrorOf(f), AllOf(HasSubstr("--pressure"), HasSubstr("free scene")));
}

TEST(SpecFlags, BadPlainNumbersNameTheFlagAndTheRange) {
  const auto error = [](auto set) {
    SpecFlags f;
    set(f);
    return UsageErrorOf(f);
  };
  EXPECT_THAT(error([](SpecFlags& f) { f.particles = "many"; }),
              AllOf(HasSubstr("--particles 'many'"), HasSubstr("integer")));
  EXPECT_THAT(error([](SpecFlags& f) { f.particles = "0"; }), HasSubstr("--particles '0'"));
  EXPECT_THAT(error([](SpecFlags& f) { f.particles = "12.5"; }), HasSubstr("--particles"));
  EXPECT_THAT(error([](SpecFlags& f) { f.threads = "0"; }), HasSubstr("--threads"));
  EXPECT_THAT(error([](SpecFlags& f) { f.ranks = "0"; }), HasSubstr("--ranks '0'"));
  EXPECT_THAT(error([](SpecFlags& f) { f.seed = "-1"; }), HasSubstr("--seed"));
  EXPECT_THAT(error([](SpecFlags& f) { f.gyrations = "0"; }),
              AllOf(HasSubstr("--gyrations '0'"), HasSubstr("> 0")));
  EXPECT_THAT(error([](SpecFlags& f) { f.target_phi = "1.5"; }), HasSubstr("(0, 1]"));
  EXPECT_THAT(error([](SpecFlags& f) { f.stiffness_scale = "-1"; }),
              HasSubstr("--stiffness-scale"));
  EXPECT_THAT(error([](SpecFlags& f) { f.duration = "5"; }),
              AllOf(HasSubstr("--duration '5'"), HasSubstr("s, ms")));
}

TEST(SpecFlags, TheGradationFlagsSetTheSievesAndTheCut) {
  SpecFlags f;
  f.gradation = "19:100,12.5:95,9.5:89,4.75:63,2.36:39";
  f.gradation_cut = "0.475cm";
  f.gyrations = "1";
  const v1::GyratoryScene g = BuildJobSpec(f).gyratory();
  ASSERT_EQ(g.gradation().sieves_size(), 5);
  EXPECT_DOUBLE_EQ(g.gradation().sieves(1).size_mm(), 12.5);
  EXPECT_DOUBLE_EQ(g.gradation().sieves(1).percent_passing(), 95);
  EXPECT_DOUBLE_EQ(g.gradation().sieves(4).percent_passing(), 39);
  EXPECT_DOUBLE_EQ(g.gradation().cut_mm(), 4.75);
  EXPECT_FALSE(g.has_mean_diameter_mm());

  for (const char* bad : {"19:100,12.5", "19:100,,2.36:39", "19:100,x:95", "19:100,12.5:95%"}) {
    SpecFlags b;
    b.gradation = bad;
    try {
      BuildJobSpec(b);
      ADD_FAILURE() << bad;
    } catch (const CliError& e) {
      EXPECT_THAT(e.what(), AllOf(HasSubstr("--gradation entry '"),
                                  HasSubstr("expected SIZE_MM:PERCENT_PASSING")))
          << bad;
    }
  }
}

TEST(SpecFlags, TheFlagsAreRegisteredOnACommand) {
  CLI::App app;
  SpecFlags f;
  AddSpecFlags(&app, &f);
  app.parse(std::vector<std::string>{"2mm", "--diameter", "10kPa", "--pressure"});  // reversed
  EXPECT_EQ(f.pressure, "10kPa");
  EXPECT_EQ(f.diameter, "2mm");
  EXPECT_FALSE(f.speed.has_value());

  CLI::App sweep;
  SpecFlags base;
  AddSpecFlags(&sweep, &base, SpecFlagSet::kSweepBase);
  EXPECT_EQ(sweep.get_option_no_throw("--pressure"), nullptr);  // the sweep's own list
  EXPECT_NE(sweep.get_option_no_throw("--angle"), nullptr);
}

}  // namespace
}  // namespace gyrocomp::cli
