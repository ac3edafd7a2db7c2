// gyrocomp-sim: runs one job spec locally, without a daemon, and writes its
// result as JSON (and, for a gyratory scene, the curve and the per-gyration
// table as CSV). For scripts, tests and verification scenes. Started by
// mpirun or srun as several processes (built with GYROCOMP_MPI), the ranks
// run one job together; rank 0 alone reads the spec and writes.
#include <CLI/CLI.hpp>
#include <exception>
#include <filesystem>
#include <functional>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>
#include <streambuf>
#include <string>
#include <system_error>
#include <vector>

#include "default_job.h"
#include "gyratory_output.h"
#include "io/result_csv.h"
#include "gyrocomp/core/analysis/compaction_analysis.h"
#include "gyrocomp/core/communicator.h"
#include "gyrocomp/core/free_scene.h"
#include "gyrocomp/core/gyratory_scene.h"
#include "gyrocomp/core/validation.h"
#include "io/message_json.h"
#include "io/snapshot_files.h"
#include "snapshot_proto.h"
#include "spec_conversion.h"
#ifdef GYROCOMP_HAVE_MPI
#include "mpi_communicator.h"
#endif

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
    "  0   the run reached its end (a free scene its duration, a gyratory scene its stop\n"
    "      criterion); the result has \"status\": \"SUCCEEDED\"\n"
    "  1   the spec could not be read, the result could not be written, or another error\n"
    "  2   invalid spec: malformed JSON, an unknown field, or values out of range\n"
    "      (every violation is printed, one per line, on stderr)\n"
    "  3   a stability guard stopped the run: the reason is printed on stderr and the\n"
    "      partial result is written with \"status\": \"FAILED\" and its \"failure\";\n"
    "      no CSV is written (and a CSV left at the path by an earlier run is removed)\n"
    "  64  bad command line\n"
    "Started by mpirun or srun as several processes (a build with MPI), the ranks run\n"
    "one gyratory job together; rank 0 writes, and all exit with the same code.\n"
    "The spec format is described in docs/spec.md.";

// What the command line asks for besides the spec.
struct Outputs {
  std::string result = "-";  // the result JSON; "-": stdout
  std::string curve_csv;     // gyratory only; empty: none
  std::string gyrations_csv;
  std::string vtk;     // snapshots: a .pvd series, or one .vtp; empty: none
  std::string lammps;  // snapshots: a LAMMPS dump; empty: none
  bool snapshots() const { return !vtk.empty() || !lammps.empty(); }
  // The job's ranks (null: this process alone). Every rank runs the scene
  // and takes every decision alike; only rank 0 writes.
  core::Communicator* ranks = nullptr;
  bool writes() const { return ranks == nullptr || ranks->rank() == 0; }
};

// Checks the snapshot outputs against how many snapshots the spec asks for,
// before the run: an error here costs nothing.
bool CheckSnapshotOutputs(const Outputs& outputs, std::size_t scheduled, const std::string& fields,
                          std::string* error) {
  if (!outputs.snapshots()) return true;
  if (scheduled == 0) {
    *error = "--vtk and --lammps write the snapshots the spec asks for, and it asks for none: set " +
             fields + " (docs/snapshots.md)";
    return false;
  }
  const std::filesystem::path vtk(outputs.vtk);
  if (!outputs.vtk.empty() && vtk.extension() != ".pvd" && vtk.extension() != ".vtp") {
    *error = "--vtk " + outputs.vtk + ": allowed a .pvd file (a series) or a .vtp file (one snapshot)";
    return false;
  }
  if (vtk.extension() == ".vtp" && scheduled > 1) {
    *error = "--vtk " + outputs.vtk + ": the spec asks for " + std::to_string(scheduled) +
             " snapshots and a .vtp file holds one; give a .pvd path for the series";
    return false;
  }
  return true;
}

// Writes the snapshots a run took; false (with the error) if a file failed.
bool WriteSnapshots(const std::vector<v1::Snapshot>& snapshots, const Outputs& outputs,
                    std::string* error) {
  if (!outputs.snapshots()) return true;
  try {
    std::vector<std::string> written;
    if (!outputs.vtk.empty()) {
      const std::vector<std::string> files =
          std::filesystem::path(outputs.vtk).extension() == ".pvd"
              ? snapshot_files::WriteVtkSeries(snapshots, outputs.vtk)
              : (snapshots.empty() ? std::vector<std::string>{}
                                   : snapshot_files::WriteVtk(snapshots.back(), outputs.vtk));
      written.insert(written.end(), files.begin(), files.end());
    }
    if (!outputs.lammps.empty()) {
      const std::vector<std::string> files = snapshot_files::WriteLammps(snapshots, outputs.lammps);
      written.insert(written.end(), files.begin(), files.end());
    }
    std::cerr << snapshots.size() << " snapshots written to " << written.size() << " files ("
              << (written.empty() ? "" : written.front()) << (written.size() > 1 ? ", ..." : "")
              << ")\n";
  } catch (const std::exception& e) {
    *error = std::string("snapshots: ") + e.what();
    return false;
  }
  return true;
}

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
// sees half a file. "-" writes to stdout. `what` names it in errors.
bool WriteFile(const std::string& path, const std::string& text, const std::string& what,
               std::string* error) {
  if (path == "-") {
    std::cout << text;
    std::cout.flush();
    if (std::cout) return true;
    *error = "cannot write the " + what + " to stdout";
    return false;
  }
  const std::string temporary = path + ".tmp";
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    out << text;
    out.close();
    if (!out) {
      *error = "cannot write the " + what + " to '" + temporary + "'";
      return false;
    }
  }
  std::error_code ec;
  std::filesystem::rename(temporary, path, ec);
  if (ec) {
    std::filesystem::remove(temporary, ec);
    *error = "cannot write the " + what + " to '" + path + "': " + ec.message();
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

bool WriteResult(const std::string& path, const std::string& text, std::string* error) {
  return WriteFile(path, text, "result", error);
}

void PrintViolations(const std::vector<core::Violation>& violations) {
  PrintError("invalid spec (" + std::to_string(violations.size()) + " violations):");
  for (const core::Violation& v : violations) std::cerr << v.ToString() << "\n";
}

int RunFreeScene(const v1::FreeScene& scene, const Outputs& outputs) {
  const core::FreeSceneSpec spec = FromProto(scene);
  const std::vector<core::Violation> violations = core::ValidateFreeScene(spec);
  if (!violations.empty()) {
    PrintViolations(violations);
    return kInvalidSpec;
  }
  // The engine splits gyratory scenes over ranks; a free scene is one
  // process's (the communicator goes here once RunFreeScene takes one).
  if (outputs.ranks != nullptr && outputs.ranks->size() > 1) {
    PrintError("free scenes run on one rank: start this spec without mpirun, or with -np 1");
    return kUsage;
  }
  std::string error;
  const std::size_t scheduled =
      core::SnapshotSchedule(spec.output.snapshot_times, spec.output.snapshot_interval,
                             spec.duration)
          .size();
  if (!CheckSnapshotOutputs(outputs, scheduled,
                            "free_scene.output.snapshot_interval or snapshot_times", &error)) {
    PrintError(error);
    return kUsage;
  }

  std::vector<v1::Snapshot> snapshots;
  std::function<void(const core::Snapshot&)> on_snapshot;
  if (outputs.snapshots()) {
    on_snapshot = [&snapshots](const core::Snapshot& s) { snapshots.push_back(ToProto(s)); };
  }
  const v1::FreeSceneResult result = ToProto(core::RunFreeScene(spec, {}, on_snapshot));
  if (!WriteResult(outputs.result, message_json::PrintJson(result), &error) ||
      !WriteSnapshots(snapshots, outputs, &error)) {
    PrintError(error);
    return kError;
  }
  if (result.status() == v1::FreeSceneResult::FAILED) {
    PrintError(DescribeTrip(result.failure()));
    return kRunFailed;
  }
  return kOk;
}

// A failed run leaves no CSV that could pass for its curve: one that an
// earlier run left at the path is removed.
void RemoveStaleCsv(const std::string& path) {
  std::error_code ec;
  if (!path.empty() && std::filesystem::remove(path, ec)) {
    PrintError("removed '" + path + "' left by an earlier run");
  }
}

int RunGyratoryScene(const v1::GyratoryScene& scene, const Outputs& outputs) {
  const core::GyratorySpec spec = FromProto(scene);
  // Named as the JSON names them (gyratory.pressure_kpa, in kPa).
  const std::vector<core::Violation> violations =
      core::ValidateGyratory(spec, "gyratory", GyratoryFieldDisplays(spec));
  if (!violations.empty()) {
    PrintViolations(violations);
    return kInvalidSpec;
  }

  std::cerr << "gyratory compaction: " << core::GyratoryParticleCount(spec)
            << " particles, d = " << spec.mean_diameter * 1e3
            << " mm, D = " << core::GyratoryMoldDiameter(spec) * 1e3
            << " mm, E = " << spec.material.youngs_modulus * spec.stiffness_scale / 1e6
            << " MPa as simulated (stiffness_scale " << spec.stiffness_scale << ")" << std::endl;
  std::string error;
  const std::size_t scheduled =
      core::GyratorySnapshotTimes(spec).size() + (spec.snapshot_stages ? 3 : 0);
  if (!CheckSnapshotOutputs(outputs, scheduled,
                            "gyratory.snapshot_interval, snapshot_times or snapshot_stages",
                            &error)) {
    PrintError(error);
    return kUsage;
  }
  ProgressPrinter progress(spec, std::cerr, WallSeconds);
  core::GyratoryHooks hooks = progress.Hooks();
  hooks.communicator = outputs.ranks;
  std::vector<v1::Snapshot> snapshots;
  if (outputs.snapshots()) {
    hooks.on_snapshot = [&snapshots](const core::Snapshot& s) { snapshots.push_back(ToProto(s)); };
  }
  const core::GyratoryResult run = core::RunGyratory(spec, hooks);
  // A partial curve is not analysed: its fits would describe the failure.
  std::optional<core::analysis::CompactionAnalysis> analysis;
  if (!run.failure) analysis = core::analysis::AnalyzeCompaction(spec, run);
  const v1::GyratoryResult result = ToProto(run, analysis ? &*analysis : nullptr);

  const bool failed = result.status() == v1::GyratoryResult::FAILED;
  if (!outputs.writes()) return failed ? kRunFailed : kOk;  // rank 0 writes
  if (failed) {
    RemoveStaleCsv(outputs.curve_csv);
    RemoveStaleCsv(outputs.gyrations_csv);
  }
  if (!WriteResult(outputs.result, message_json::PrintJson(result), &error) ||
      !WriteSnapshots(snapshots, outputs, &error)) {
    PrintError(error);
    return kError;
  }
  if (failed) {
    PrintError(DescribeTrip(result.failure()));
    return kRunFailed;
  }
  if (!outputs.curve_csv.empty() &&
      !WriteFile(outputs.curve_csv, result_csv::CurveCsv(result), "curve CSV", &error)) {
    PrintError(error);
    return kError;
  }
  if (!outputs.gyrations_csv.empty() &&
      !WriteFile(outputs.gyrations_csv, result_csv::GyrationsCsv(result), "gyrations CSV", &error)) {
    PrintError(error);
    return kError;
  }
  std::cerr << Summary(result);
  return kOk;
}

// `source` names the spec in messages: its path, or "--default".
int Run(const v1::JobSpec& spec, const std::string& source, const Outputs& outputs) {
  // One case per scene kind.
  switch (spec.scene_case()) {
    case v1::JobSpec::kFreeScene:
      if (!outputs.curve_csv.empty() || !outputs.gyrations_csv.empty()) {
        PrintError("--curve-csv and --gyrations-csv need a gyratory scene; " + source +
                   " is a free scene");
        return kUsage;
      }
      return RunFreeScene(spec.free_scene(), outputs);
    case v1::JobSpec::kGyratory:
      return RunGyratoryScene(spec.gyratory(), outputs);
    case v1::JobSpec::SCENE_NOT_SET:
      break;  // rejected by ParseJobSpecJson
  }
  PrintError(source + ": the job spec sets no scene");
  return kInvalidSpec;
}

// On several ranks rank 0 reads the spec and hands every rank its text (or
// the error), so all run the same spec and agree whether to run at all.
bool ReadSpec(const std::string& path, core::Communicator* ranks, std::string* text,
              std::string* error) {
  if (ranks == nullptr || ranks->size() == 1) return ReadTextFile(path, text, error);
  std::string mine;
  if (ranks->rank() == 0) {
    const bool read = ReadTextFile(path, text, error);
    mine = (read ? "1" : "0") + (read ? *text : *error);
  }
  const std::string first = ranks->AllGather(mine).front();
  const bool read = !first.empty() && first[0] == '1';
  *(read ? text : error) = first.empty() ? "" : first.substr(1);
  return read;
}

int RunSpecFile(const std::string& spec_path, const Outputs& outputs) {
  std::string text;
  std::string error;
  if (!ReadSpec(spec_path, outputs.ranks, &text, &error)) {
    PrintError(error);
    return kError;
  }
  v1::JobSpec spec;
  if (!message_json::ParseJobSpecJson(text, &spec, &error)) {
    PrintError(spec_path + ": " + error);
    return kInvalidSpec;
  }
  return Run(spec, spec_path, outputs);
}

int Main(int argc, char** argv, core::Communicator* ranks) {
  CLI::App app{"Runs a gyrocomp job spec locally and writes its result as JSON."};
  std::string spec_path;
  bool use_default = false;
  Outputs outputs;
  outputs.ranks = ranks;
  auto* spec_option =
      app.add_option("--spec", spec_path, "The job spec, a JSON file (docs/spec.md)");
  auto* default_option =
      app.add_flag("--default", use_default,
                   "Run the default job instead: the letter's baseline gyratory compaction "
                   "(docs/examples/default.json)");
  spec_option->excludes(default_option);
  app.add_option("--out", outputs.result, "Where to write the result JSON; - for stdout")
      ->capture_default_str();
  app.add_option("--curve-csv", outputs.curve_csv,
                 "Gyratory: write the curve, one row per sample, to this CSV file");
  app.add_option("--gyrations-csv", outputs.gyrations_csv,
                 "Gyratory: write one row per gyration to this CSV file");
  app.add_option("--vtk", outputs.vtk,
                 "Write the snapshots the spec asks for (docs/snapshots.md) for ParaView: a .pvd "
                 "series (with a .vtp per snapshot for the particles, _contacts and _walls), or "
                 "one .vtp when the spec asks for one snapshot");
  app.add_option("--lammps", outputs.lammps,
                 "Write the snapshots as a LAMMPS text dump for OVITO, one frame each (the "
                 "contacts beside it, in <name>_contacts as a dump local)");
  app.footer(kExitCodesHelp);
  try {
    app.parse(argc, argv);
    if (spec_path.empty() && !use_default) {
      throw CLI::RequiredError("--spec or --default");
    }
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);  // prints help, or the error and a hint
    return code == 0 ? kOk : kUsage;
  }
  try {
    if (use_default) return Run(DefaultJobSpec(), "--default", outputs);
    return RunSpecFile(spec_path, outputs);
  } catch (const std::exception& e) {
    // The other ranks may be waiting for this one: end them all.
    if (ranks != nullptr && ranks->size() > 1) {
      ranks->Abort(std::string("gyrocomp-sim: error: ") + e.what());
    }
    PrintError(std::string("error: ") + e.what());
    return kError;
  }
}

#ifdef GYROCOMP_HAVE_MPI
// Swallows what is written to it.
class NullBuffer : public std::streambuf {
 protected:
  int overflow(int c) override { return traits_type::not_eof(c); }
};

// One job on the processes mpirun or srun started: ranks other than 0
// print nothing (their lines would repeat rank 0's), and every rank exits
// with the same code, the first nonzero one in rank order (rank 0 may fail
// alone, writing).
int MainOnRanks(int argc, char** argv) {
  mpi::MpiSession session(&argc, &argv);
  if (session.size() != mpi::MpiSession::LaunchedSize()) {
    PrintError("started as " + std::to_string(mpi::MpiSession::LaunchedSize()) +
               " processes, but MPI joins " + std::to_string(session.size()) +
               ": the launcher and this MPI do not match (with srun, try --mpi=pmix)");
    return kError;
  }
  mpi::MpiCommunicator ranks;
  NullBuffer discard;
  std::streambuf* const out = std::cout.rdbuf();
  std::streambuf* const err = std::cerr.rdbuf();
  if (ranks.rank() != 0) {
    std::cout.rdbuf(&discard);
    std::cerr.rdbuf(&discard);
  }
  const int code = Main(argc, argv, &ranks);
  std::cout.flush();
  std::cout.rdbuf(out);
  std::cerr.rdbuf(err);
  for (const std::string& rank_code : ranks.AllGather(std::to_string(code))) {
    if (rank_code != "0") return std::stoi(rank_code);
  }
  return kOk;
}
#endif

}  // namespace
}  // namespace gyrocomp::server

int main(int argc, char** argv) {
  namespace server = gyrocomp::server;
#ifdef GYROCOMP_HAVE_MPI
  if (gyrocomp::mpi::MpiSession::Launched()) {
    try {
      return server::MainOnRanks(argc, argv);
    } catch (const std::exception& e) {
      server::PrintError(std::string("MPI: ") + e.what());
      return server::kError;
    }
  }
#endif
  return server::Main(argc, argv, nullptr);
}
