// gyrocomp-sim end to end: the real binary, run as a process on real spec
// files, judged by its exit code, its stderr and the result JSON it writes.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "csv_reader.h"
#include "gyrocomp/v1/result.pb.h"
#include "io/message_json.h"

namespace gyrocomp::server {
namespace {

using message_json::ParseJobSpecJson;
using message_json::ParseJson;

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

struct SimRun {
  int exit_code = -1;
  std::string out;  // stdout
  std::string err;  // stderr
};

std::string ReadFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

std::string Quoted(const std::string& s) { return "'" + s + "'"; }

class GyrocompSimTest : public ::testing::Test {
 protected:
  void SetUp() override {
    // One folder per test: ctest runs the tests in parallel.
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::path(::testing::TempDir()) /
           (std::string("gyrocomp_sim_test_") + info->test_suite_name() + "_" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Runs gyrocomp-sim with `args` (already quoted where needed).
  SimRun Run(const std::string& args) const {
    const fs::path out = dir_ / "stdout.txt";
    const fs::path err = dir_ / "stderr.txt";
    const std::string command = Quoted(GYROCOMP_SIM_PATH) + " " + args + " >" +
                                Quoted(out.string()) + " 2>" + Quoted(err.string());
    const int status = std::system(command.c_str());
    SimRun run;
    run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    run.out = ReadFile(out);
    run.err = ReadFile(err);
    return run;
  }

  SimRun RunSpec(const fs::path& spec, const fs::path& result) const {
    return Run("--spec " + Quoted(spec.string()) + " --out " + Quoted(result.string()));
  }

  fs::path WriteSpec(const std::string& name, const std::string& json) const {
    const fs::path path = dir_ / name;
    std::ofstream(path) << json;
    return path;
  }

  static v1::FreeSceneResult ParseResult(const std::string& json) {
    v1::FreeSceneResult result;
    std::string error;
    EXPECT_TRUE(ParseJson(json, &result, &error)) << error;
    return result;
  }

  static v1::GyratoryResult ParseGyratoryResult(const std::string& json) {
    v1::GyratoryResult result;
    std::string error;
    EXPECT_TRUE(ParseJson(json, &result, &error)) << error;
    return result;
  }

  static v1::JobSpec ParseSpec(const fs::path& path) {
    v1::JobSpec spec;
    std::string error;
    EXPECT_TRUE(ParseJobSpecJson(ReadFile(path), &spec, &error)) << error;
    return spec;
  }

  fs::path dir_;
};

const fs::path kExamples = GYROCOMP_EXAMPLES_DIR;

// Head-on, so the rebound is along x only: each sphere leaves with its
// velocity reversed and scaled by the restitution.
TEST_F(GyrocompSimTest, TwoSpheresReboundWithTheRestitution) {
  const fs::path spec_path = kExamples / "two_spheres.json";
  const fs::path result_path = dir_ / "result.json";
  const SimRun run = RunSpec(spec_path, result_path);
  ASSERT_EQ(run.exit_code, 0) << run.err;

  const v1::FreeScene scene = ParseSpec(spec_path).free_scene();
  const double restitution = scene.materials(0).restitution();
  const v1::FreeSceneResult result = ParseResult(ReadFile(result_path));
  EXPECT_EQ(result.status(), v1::FreeSceneResult::SUCCEEDED);
  EXPECT_FALSE(result.has_failure());
  ASSERT_EQ(result.final_state_size(), 2);
  for (int k = 0; k < 2; ++k) {
    const double before = scene.particles(k).velocity().x();
    const v1::Vec3& after = result.final_state(k).velocity();
    EXPECT_NEAR(after.x(), -restitution * before, 0.02 * restitution * std::abs(before))
        << "particle " << k;
    EXPECT_NEAR(after.y(), 0.0, 1e-9);
    EXPECT_NEAR(after.z(), 0.0, 1e-9);
  }
  // Apart again, and moving apart.
  const double gap = result.final_state(1).position().x() - result.final_state(0).position().x() -
                     scene.particles(0).radius() - scene.particles(1).radius();
  EXPECT_GT(gap, 0.0);
  EXPECT_EQ(result.contacts().particle_contacts(), 0);
  // The trajectory holds both spheres from t = 0 to the end.
  ASSERT_GE(result.trajectory_size(), 4);
  EXPECT_EQ(result.trajectory(0).time(), 0.0);
  EXPECT_NEAR(result.trajectory(result.trajectory_size() - 1).time(), scene.duration(),
              1e-3 * scene.duration());
  EXPECT_GT(result.statistics().steps(), 0);
  EXPECT_EQ(result.statistics().particles(), 2);
}

TEST_F(GyrocompSimTest, WritesToStdoutForADash) {
  const SimRun run =
      Run("--spec " + Quoted((kExamples / "two_spheres.json").string()) + " --out -");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_EQ(ParseResult(run.out).status(), v1::FreeSceneResult::SUCCEEDED);
}

TEST_F(GyrocompSimTest, InvalidFieldsExitWithTwoAndAreAllNamed) {
  const fs::path spec = WriteSpec("invalid.json", R"({"free_scene": {
    "materials": [{"restitution": 1.5}],
    "particles": [
      {"radius": -1e-3},
      {"radius": 1e-3, "material": 3, "position": {"x": 0.01}}
    ],
    "duration": 0
  }})");
  const fs::path result_path = dir_ / "result.json";
  const SimRun run = RunSpec(spec, result_path);
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_THAT(run.err, HasSubstr("free_scene.materials[0].restitution"));
  EXPECT_THAT(run.err, HasSubstr("free_scene.particles[0].radius"));
  EXPECT_THAT(run.err, HasSubstr("free_scene.particles[1].material"));
  EXPECT_THAT(run.err, HasSubstr("free_scene.duration"));
  EXPECT_THAT(run.err, HasSubstr("4 violations"));
  EXPECT_FALSE(fs::exists(result_path));
}

TEST_F(GyrocompSimTest, MalformedJsonExitsWithTwo) {
  const SimRun run =
      RunSpec(WriteSpec("bad.json", R"({"free_scene": {"duration": 1,, }})"), dir_ / "r.json");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_THAT(run.err, HasSubstr("invalid job spec"));
  EXPECT_THAT(run.err, HasSubstr("bad.json"));
}

TEST_F(GyrocompSimTest, AnUnknownFieldExitsWithTwoAndIsNamed) {
  const SimRun run =
      RunSpec(WriteSpec("unknown.json", R"({"free_scene": {"duration": 1, "durration": 2}})"),
              dir_ / "r.json");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_THAT(run.err, HasSubstr("durration"));
}

TEST_F(GyrocompSimTest, AMissingSpecFileExitsWithOne) {
  const SimRun run = RunSpec(dir_ / "no_such_spec.json", dir_ / "r.json");
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_THAT(run.err, HasSubstr("no_such_spec.json"));
  EXPECT_THAT(run.err, HasSubstr("no such file"));
}

// Two spheres that meet within one step: the first force pass finds an
// overlap far past the guard's limit, so the run stops.
TEST_F(GyrocompSimTest, ATimeStepFarTooLargeExitsWithThreeAndAFailedResult) {
  const fs::path spec = WriteSpec("too_large_step.json", R"({"free_scene": {
    "particles": [
      {"radius": 1e-3, "position": {"x": -1.005e-3}, "velocity": {"x": 1}},
      {"radius": 1e-3, "position": {"x": 1.005e-3}, "velocity": {"x": -1}}
    ],
    "duration": 1e-2,
    "time_step": 1e-4,
    "guards": {"check_interval": 1},
    "output": {"final_state": true}
  }})");
  const fs::path result_path = dir_ / "result.json";
  const SimRun run = RunSpec(spec, result_path);
  EXPECT_EQ(run.exit_code, 3) << run.err;
  EXPECT_THAT(run.err, HasSubstr("run failed"));

  const std::string json = ReadFile(result_path);
  EXPECT_THAT(json, HasSubstr("\"status\": \"FAILED\""));
  const v1::FreeSceneResult result = ParseResult(json);
  EXPECT_EQ(result.status(), v1::FreeSceneResult::FAILED);
  ASSERT_TRUE(result.has_failure());
  EXPECT_FALSE(result.failure().guard().empty());
  EXPECT_FALSE(result.failure().message().empty());
  EXPECT_THAT(run.err, HasSubstr(result.failure().guard()));
  EXPECT_LT(result.statistics().simulated_time(), 1e-2);
  EXPECT_EQ(result.statistics().time_step().binding(), "spec");
}

TEST_F(GyrocompSimTest, HelpListsTheExitCodes) {
  const SimRun run = Run("--help");
  EXPECT_EQ(run.exit_code, 0);
  EXPECT_THAT(run.out, HasSubstr("--spec"));
  EXPECT_THAT(run.out, HasSubstr("Exit codes"));
  EXPECT_THAT(run.out, HasSubstr("FAILED"));
}

TEST_F(GyrocompSimTest, AMissingSpecFlagIsAUsageError) {
  const SimRun run = Run("--out -");
  EXPECT_EQ(run.exit_code, 64);
  EXPECT_THAT(run.err, HasSubstr("--spec"));
}

// ---------------------------------------------------------------------------
// The gyratory scene.

using testing::Csv;
using testing::Number;
using testing::ParseCsv;

// The index of `name` in a header row; fails the test if it is missing.
std::size_t Column(const std::vector<std::string>& header, const std::string& name) {
  for (std::size_t k = 0; k < header.size(); ++k) {
    if (header[k] == name) return k;
  }
  ADD_FAILURE() << "no column " << name;
  return 0;
}

void ExpectRelativelyNear(double actual, double expected, double tolerance,
                          const std::string& what) {
  EXPECT_LE(std::abs(actual - expected), tolerance * std::abs(expected))
      << what << ": " << actual << " vs " << expected;
}

// The small example end to end: the result, both tables, and the two read
// back against the result.
TEST_F(GyrocompSimTest, GyratorySmallWritesTheResultAndBothCsvs) {
  const fs::path result_path = dir_ / "result.json";
  const fs::path curve_path = dir_ / "curve.csv";
  const fs::path gyrations_path = dir_ / "gyrations.csv";
  const SimRun run =
      Run("--spec " + Quoted((kExamples / "gyratory_small.json").string()) + " --out " +
          Quoted(result_path.string()) + " --curve-csv " + Quoted(curve_path.string()) +
          " --gyrations-csv " + Quoted(gyrations_path.string()));
  ASSERT_EQ(run.exit_code, 0) << run.err;

  const v1::GyratoryScene scene = ParseSpec(kExamples / "gyratory_small.json").gyratory();
  const v1::GyratoryResult result = ParseGyratoryResult(ReadFile(result_path));
  EXPECT_EQ(result.status(), v1::GyratoryResult::SUCCEEDED);
  EXPECT_FALSE(result.has_failure());
  EXPECT_EQ(result.stop_reason(), "duration");
  EXPECT_EQ(result.particle_count(), scene.particle_count());
  ASSERT_GE(result.samples_size(), 2);
  EXPECT_EQ(result.samples(0).t(), 0.0);
  EXPECT_NEAR(result.samples(result.samples_size() - 1).t(), scene.duration(),
              1e-3 * scene.duration());
  ASSERT_GE(result.gyrations_size(), 1);
  EXPECT_EQ(result.gyrations(0).gyration(), 0);
  ASSERT_TRUE(result.has_elastic());
  ASSERT_TRUE(result.has_fits());
  EXPECT_EQ(result.fits().laws_size(), 4);
  EXPECT_GT(result.statistics().steps(), 0);
  EXPECT_GT(result.time_scales().shear_time(), 0.0);

  // The run spoke: stages, the summary.
  EXPECT_THAT(run.err, HasSubstr("stage settle done"));
  EXPECT_THAT(run.err, HasSubstr("stage load_and_gyrate done"));
  EXPECT_THAT(run.err, HasSubstr("stopped: duration"));
  EXPECT_THAT(run.err, HasSubstr("best law"));
  EXPECT_THAT(run.err, HasSubstr("tau_s"));
  EXPECT_THAT(run.err, HasSubstr("elastic correction"));

  // The curve: one row per sample, the same numbers.
  const Csv curve = ParseCsv(ReadFile(curve_path));
  ASSERT_GE(curve.size(), 2u);
  const std::vector<std::string>& header = curve[0];
  EXPECT_EQ(header.size(), 13u);
  const std::size_t t_col = Column(header, "t_s");
  const std::size_t n_col = Column(header, "gyrations");
  const std::size_t h_col = Column(header, "height_mm");
  const std::size_t phi_col = Column(header, "solid_fraction");
  const std::size_t vp_col = Column(header, "visco_plastic_solid_fraction");
  const std::size_t p_col = Column(header, "pressure_kpa");
  ASSERT_EQ(curve.size() - 1, static_cast<std::size_t>(result.samples_size()));
  double previous_gyrations = -1.0;
  for (int k = 0; k < result.samples_size(); ++k) {
    const std::vector<std::string>& row = curve[static_cast<std::size_t>(k) + 1];
    const v1::CompactionSample& s = result.samples(k);
    const std::string at = "row " + std::to_string(k + 1);
    ASSERT_EQ(row.size(), header.size()) << at;
    ExpectRelativelyNear(Number(row[phi_col]), s.solid_fraction(), 1e-9, at + " solid_fraction");
    ExpectRelativelyNear(Number(row[vp_col]), s.visco_plastic_solid_fraction(), 1e-9,
                         at + " visco_plastic_solid_fraction");
    ExpectRelativelyNear(Number(row[h_col]), s.height() * 1e3, 1e-9, at + " height_mm");
    ExpectRelativelyNear(Number(row[p_col]), s.pressure() * 1e-3, 1e-9, at + " pressure_kpa");
    EXPECT_NEAR(Number(row[t_col]), s.t(), 1e-12) << at;
    const double gyrations = Number(row[n_col]);
    EXPECT_GE(gyrations, previous_gyrations) << at << ": the gyrations column must not decrease";
    previous_gyrations = gyrations;
  }
  EXPECT_GT(previous_gyrations, 0.0);

  // The per-gyration table.
  const Csv table = ParseCsv(ReadFile(gyrations_path));
  ASSERT_EQ(table.size() - 1, static_cast<std::size_t>(result.gyrations_size()));
  const std::size_t g_col = Column(table[0], "gyration");
  const std::size_t g_phi_col = Column(table[0], "solid_fraction");
  const std::size_t voids_col = Column(table[0], "air_voids_percent");
  for (int k = 0; k < result.gyrations_size(); ++k) {
    const std::vector<std::string>& row = table[static_cast<std::size_t>(k) + 1];
    EXPECT_EQ(row[g_col], std::to_string(result.gyrations(k).gyration()));
    ExpectRelativelyNear(Number(row[g_phi_col]), result.gyrations(k).solid_fraction(), 1e-9,
                         "gyration row " + std::to_string(k));
    EXPECT_NEAR(Number(row[voids_col]), 100.0 * (1.0 - Number(row[g_phi_col])), 1e-9);
  }
}

TEST_F(GyrocompSimTest, InvalidGyratoryFieldsExitWithTwoAndAreAllNamedAsInTheJson) {
  const fs::path spec = WriteSpec("invalid_gyratory.json", R"({"gyratory": {
    "pressure_kpa": 0,
    "tilt_deg": 45,
    "speed_rpm": -30,
    "mean_diameter_mm": 0,
    "material": {"restitution": 0},
    "particle_count": 0
  }})");
  const fs::path result_path = dir_ / "result.json";
  const SimRun run = RunSpec(spec, result_path);
  EXPECT_EQ(run.exit_code, 2) << run.err;
  // The JSON's names and units, not core's SI ones.
  EXPECT_THAT(run.err, HasSubstr("gyratory.pressure_kpa = 0: allowed"));
  EXPECT_THAT(run.err, HasSubstr("kPa"));
  EXPECT_THAT(run.err, HasSubstr("gyratory.tilt_deg = 45: allowed >= 0 and <= 10 deg"));
  EXPECT_THAT(run.err, HasSubstr("gyratory.speed_rpm = -30: allowed"));
  EXPECT_THAT(run.err, HasSubstr("gyratory.mean_diameter_mm = 0: allowed"));
  EXPECT_THAT(run.err, HasSubstr("gyratory.material.restitution = 0"));
  EXPECT_THAT(run.err, HasSubstr("gyratory.particle_count = 0"));
  EXPECT_THAT(run.err, HasSubstr("gyratory.duration"));  // no stop criterion
  EXPECT_THAT(run.err, HasSubstr("7 violations"));
  EXPECT_THAT(run.err, Not(HasSubstr("gyratory.pressure ")));
  EXPECT_THAT(run.err, Not(HasSubstr("gyratory.tilt ")));
  EXPECT_FALSE(fs::exists(result_path));
}

// Nothing can settle under a kinetic-energy cap of 1e-15 J: the first guard
// check during settling stops the run.
TEST_F(GyrocompSimTest, AGyratoryGuardTripExitsWithThreeAndLeavesNoCsv) {
  const fs::path spec = WriteSpec("trip.json", R"({"gyratory": {
    "particle_count": 40, "stiffness_scale": 0.01, "viscosity_cp": 0, "duration": 0.1,
    "guards": {"kinetic_energy_limit": 1e-15}
  }})");
  const fs::path result_path = dir_ / "result.json";
  const fs::path curve_path = dir_ / "curve.csv";
  const fs::path gyrations_path = dir_ / "gyrations.csv";
  // A table from an earlier run must not survive to pass for this one's.
  std::ofstream(curve_path) << "t_s,solid_fraction\n0,0.6\n";
  std::ofstream(gyrations_path) << "gyration,solid_fraction\n0,0.6\n";
  const SimRun run =
      Run("--spec " + Quoted(spec.string()) + " --out " + Quoted(result_path.string()) +
          " --curve-csv " + Quoted(curve_path.string()) + " --gyrations-csv " +
          Quoted(gyrations_path.string()));
  EXPECT_EQ(run.exit_code, 3) << run.err;
  EXPECT_THAT(run.err, HasSubstr("run failed"));
  EXPECT_FALSE(fs::exists(curve_path));
  EXPECT_FALSE(fs::exists(gyrations_path));

  const std::string json = ReadFile(result_path);
  EXPECT_THAT(json, HasSubstr("\"status\": \"FAILED\""));
  const v1::GyratoryResult result = ParseGyratoryResult(json);
  EXPECT_EQ(result.status(), v1::GyratoryResult::FAILED);
  ASSERT_TRUE(result.has_failure());
  EXPECT_EQ(result.failure().guard(), "kinetic_energy");
  EXPECT_THAT(run.err, HasSubstr(result.failure().guard()));
  EXPECT_FALSE(result.has_fits());
  EXPECT_FALSE(result.has_elastic());
}

TEST_F(GyrocompSimTest, SpecAndDefaultAreExclusive) {
  const SimRun run =
      Run("--default --spec " + Quoted((kExamples / "gyratory_small.json").string()));
  EXPECT_EQ(run.exit_code, 64);
  EXPECT_THAT(run.err, HasSubstr("--default"));
}

TEST_F(GyrocompSimTest, CsvFlagsNeedAGyratoryScene) {
  const fs::path curve_path = dir_ / "curve.csv";
  const SimRun run =
      Run("--spec " + Quoted((kExamples / "two_spheres.json").string()) + " --out " +
          Quoted((dir_ / "r.json").string()) + " --curve-csv " + Quoted(curve_path.string()));
  EXPECT_EQ(run.exit_code, 64);
  EXPECT_THAT(run.err, HasSubstr("gyratory"));
  EXPECT_FALSE(fs::exists(curve_path));
}

TEST_F(GyrocompSimTest, HelpListsTheGyratoryOptions) {
  const SimRun run = Run("--help");
  EXPECT_EQ(run.exit_code, 0);
  EXPECT_THAT(run.out, HasSubstr("--default"));
  EXPECT_THAT(run.out, HasSubstr("--curve-csv"));
  EXPECT_THAT(run.out, HasSubstr("--gyrations-csv"));
}

}  // namespace
}  // namespace gyrocomp::server
