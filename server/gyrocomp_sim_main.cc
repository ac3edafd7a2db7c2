// gyrocomp-sim: runs one job spec locally, without a daemon, and writes its
// result as JSON. For scripts, tests and verification scenes.
#include <CLI/CLI.hpp>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <system_error>
#include <vector>

#include "gyrocomp/core/free_scene.h"
#include "gyrocomp/core/validation.h"
#include "spec_conversion.h"
#include "spec_json.h"

namespace gyrocomp::server {
namespace {

// The exit codes are a contract with scripts; --help lists them.
enum ExitCode : int {
  kOk = 0,
  kError = 1,        // a file could not be read or written, or an unexpected error
  kInvalidSpec = 2,  // malformed JSON, an unknown field, or a value out of range
  kRunFailed = 3,    // a guard stopped the run; the result is written with status FAILED
  kUsage = 64,       // bad command line (sysexits' EX_USAGE)
};

constexpr const char* kExitCodesHelp =
    "Exit codes:\n"
    "  0   the run reached its duration; the result has \"status\": \"SUCCEEDED\"\n"
    "  1   the spec could not be read, the result could not be written, or another error\n"
    "  2   invalid spec: malformed JSON, an unknown field, or values out of range\n"
    "      (every violation is printed, one per line, on stderr)\n"
    "  3   a stability guard stopped the run: the reason is printed on stderr and the\n"
    "      partial result is written with \"status\": \"FAILED\" and its \"failure\"\n"
    "  64  bad command line\n"
    "The spec format is described in docs/spec.md.";

void PrintError(const std::string& message) { std::cerr << "gyrocomp-sim: " << message << "\n"; }

bool ReadTextFile(const std::string& path, std::string* text, std::string* error) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    *error = "cannot read spec '" + path +
             "': " + (std::filesystem::exists(path, ec) ? "not a regular file" : "no such file");
    return false;
  }
  std::ifstream in(path, std::ios::binary);
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (!in) {
    *error = "cannot read spec '" + path + "'";
    return false;
  }
  *text = buffer.str();
  return true;
}

// Writes to a temporary file beside `path` and renames it, so a reader never
// sees half a result. "-" writes to stdout.
bool WriteResult(const std::string& path, const std::string& text, std::string* error) {
  if (path == "-") {
    std::cout << text;
    std::cout.flush();
    if (std::cout) return true;
    *error = "cannot write the result to stdout";
    return false;
  }
  const std::string temporary = path + ".tmp";
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    out << text;
    out.close();
    if (!out) {
      *error = "cannot write the result to '" + temporary + "'";
      return false;
    }
  }
  std::error_code ec;
  std::filesystem::rename(temporary, path, ec);
  if (ec) {
    std::filesystem::remove(temporary, ec);
    *error = "cannot write the result to '" + path + "': " + ec.message();
    return false;
  }
  return true;
}

// Core's message already names the guard, step, time, value and limit.
std::string DescribeTrip(const v1::GuardTrip& trip) {
  if (!trip.message().empty()) return "run failed: " + trip.message();
  std::ostringstream text;
  text << "run failed: guard '" << trip.guard() << "' tripped at step " << trip.step()
       << " (t = " << trip.time() << " s): value " << trip.value() << ", limit " << trip.limit();
  return text.str();
}

int RunFreeScene(const v1::FreeScene& scene, const std::string& out_path) {
  const core::FreeSceneSpec spec = FromProto(scene);
  const std::vector<core::Violation> violations = core::ValidateFreeScene(spec);
  if (!violations.empty()) {
    PrintError("invalid spec (" + std::to_string(violations.size()) + " violations):");
    for (const core::Violation& v : violations) std::cerr << v.ToString() << "\n";
    return kInvalidSpec;
  }

  const v1::FreeSceneResult result = ToProto(core::RunFreeScene(spec));
  std::string error;
  if (!WriteResult(out_path, PrintJson(result), &error)) {
    PrintError(error);
    return kError;
  }
  if (result.status() == v1::FreeSceneResult::FAILED) {
    PrintError(DescribeTrip(result.failure()));
    return kRunFailed;
  }
  return kOk;
}

int Run(const std::string& spec_path, const std::string& out_path) {
  std::string text;
  std::string error;
  if (!ReadTextFile(spec_path, &text, &error)) {
    PrintError(error);
    return kError;
  }
  v1::JobSpec spec;
  if (!ParseJobSpecJson(text, &spec, &error)) {
    PrintError(spec_path + ": " + error);
    return kInvalidSpec;
  }
  // One case per scene kind. A later issue adds the gyratory scene here, and a
  // --default flag that builds the JobSpec instead of reading it.
  switch (spec.scene_case()) {
    case v1::JobSpec::kFreeScene:
      return RunFreeScene(spec.free_scene(), out_path);
    case v1::JobSpec::SCENE_NOT_SET:
      break;  // rejected by ParseJobSpecJson
  }
  PrintError(spec_path + ": the job spec sets no scene");
  return kInvalidSpec;
}

}  // namespace
}  // namespace gyrocomp::server

int main(int argc, char** argv) {
  namespace server = gyrocomp::server;
  CLI::App app{"Runs a gyrocomp job spec locally and writes its result as JSON."};
  std::string spec_path;
  std::string out_path = "-";
  app.add_option("--spec", spec_path, "The job spec, a JSON file (docs/spec.md)")->required();
  app.add_option("--out", out_path, "Where to write the result JSON; - for stdout")
      ->capture_default_str();
  app.footer(server::kExitCodesHelp);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);  // prints help, or the error and a hint
    return code == 0 ? server::kOk : server::kUsage;
  }
  try {
    return server::Run(spec_path, out_path);
  } catch (const std::exception& e) {
    server::PrintError(std::string("error: ") + e.what());
    return server::kError;
  }
}
