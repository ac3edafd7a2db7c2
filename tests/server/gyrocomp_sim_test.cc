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

#include "gyrocomp/v1/result.pb.h"
#include "spec_json.h"

namespace gyrocomp::server {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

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

}  // namespace
}  // namespace gyrocomp::server
