// gyrocomp sweep: a cartesian product over pressures, speeds and
// viscosities of a base spec, each point an ordinary job; and sweep show,
// list, cancel.
#include <algorithm>
#include <charconv>
#include <chrono>
#include <cstdint>
#include <iostream>
#include <map>
#include <memory>
#include <thread>

#include "command.h"
#include "format.h"
#include "job_list.h"
#include "io/message_json.h"
#include "json_io.h"
#include "spec_flags.h"
#include "table.h"
#include "units.h"

namespace gyrocomp::cli {
namespace {

// "1,2,3" -> {1, 2, 3}: seeds are whole numbers of 0 to 2^64 - 1.
std::vector<std::uint64_t> ParseSeedList(const std::string& text) {
  std::vector<std::uint64_t> seeds;
  for (std::size_t start = 0;;) {
    const std::size_t comma = std::min(text.find(',', start), text.size());
    const char* first = text.data() + start;
    const char* last = text.data() + comma;
    std::uint64_t seed = 0;
    const auto [rest, error] = std::from_chars(first, last, seed);
    if (first == last || error != std::errc() || rest != last) {
      throw UsageError("--seeds '" + text.substr(0, 64) + "': '" +
                       std::string(first, last).substr(0, 32) +
                       "' is not a seed (a whole number from 0 to 18446744073709551615)");
    }
    seeds.push_back(seed);
    if (comma == text.size()) return seeds;
    start = comma + 1;
  }
}

struct SweepOptions {
  SpecFlags base;
  std::string pressures;
  std::string speeds;
  std::string viscosities;
  std::string seeds;
  int priority = 0;
  std::string request_id;
  bool watch = false;
  double poll_s = 1;
  bool dry_run = false;
};

v1::Sweep GetSweep(const Connection& connection, const std::string& id) {
  v1::GetSweepRequest request;
  request.set_sweep_id(id);
  v1::Sweep sweep;
  CallOrThrow(connection, "cannot get sweep " + id, [&](grpc::ClientContext* context) {
    return connection.stub().GetSweep(context, request, &sweep);
  });
  return sweep;
}

std::string CountsLine(const v1::Sweep& sweep) {
  const v1::SweepCounts& c = sweep.counts();
  const std::int64_t done = c.succeeded() + c.failed() + c.cancelled();
  return "sweep " + sweep.id() + ": " + std::to_string(done) + "/" +
         std::to_string(sweep.job_ids_size()) + " done (" + std::to_string(c.succeeded()) +
         " succeeded, " + std::to_string(c.failed()) + " failed, " + std::to_string(c.cancelled()) +
         " cancelled), " + std::to_string(c.running()) + " running, " + std::to_string(c.queued()) +
         " queued";
}

// The outcome of a finished sweep: any FAILED point wins over a CANCELLED one.
int SweepExitCode(const v1::Sweep& sweep) {
  if (sweep.counts().failed() > 0) return kJobFailed;
  if (sweep.counts().cancelled() > 0) return kJobCancelled;
  return kOk;
}

int WatchSweep(const Connection& connection, const std::string& id, double poll_s, bool quiet) {
  const bool terminal = StdoutIsTerminal();
  std::string last_line;
  for (;;) {
    const v1::Sweep sweep = GetSweep(connection, id);
    const std::string line = CountsLine(sweep);
    if (!quiet && line != last_line) {
      if (terminal) {
        std::cout << "\r\033[K" << line << std::flush;
      } else {
        std::cout << line << "\n" << std::flush;
      }
      last_line = line;
    }
    if (sweep.done()) {
      if (!quiet && terminal) std::cout << "\n";
      const int code = SweepExitCode(sweep);
      if (code != kOk) {
        PrintError(CountsLine(sweep) + " (gyrocomp sweep show " + id + " lists the points)");
      }
      return code;
    }
    std::this_thread::sleep_for(std::chrono::duration<double>(poll_s));
  }
}

int RunSweep(const GlobalOptions& global, const SweepOptions& options) {
  v1::SubmitSweepRequest request;
  v1::SweepSpec* spec = request.mutable_spec();
  *spec->mutable_base() = BuildJobSpec(options.base);
  if (!spec->base().has_gyratory()) {
    throw UsageError("--spec '" + options.base.spec_path +
                     "': a sweep needs a gyratory base spec, this is a free scene");
  }
  if (!options.pressures.empty()) {
    for (double v : ParseQuantityList("--pressure", options.pressures, Quantity::kPressure)) {
      spec->add_pressures_kpa(v);
    }
  }
  if (!options.speeds.empty()) {
    for (double v : ParseQuantityList("--speed", options.speeds, Quantity::kSpeed)) {
      spec->add_speeds_rpm(v);
    }
  }
  if (!options.viscosities.empty()) {
    for (double v : ParseQuantityList("--viscosity", options.viscosities, Quantity::kViscosity)) {
      spec->add_viscosities_cp(v);
    }
  }
  if (!options.seeds.empty()) {
    for (std::uint64_t seed : ParseSeedList(options.seeds)) spec->add_seeds(seed);
  }
  request.set_priority(options.priority);
  request.set_request_id(options.request_id);
  if (options.dry_run) {
    std::cout << message_json::PrintJson(*spec, {.all_fields = false});
    return kOk;
  }
  Connection connection(global.connection);
  v1::Sweep sweep;
  CallOrThrow(connection, "cannot submit the sweep", [&](grpc::ClientContext* context) {
    return connection.stub().SubmitSweep(context, request, &sweep);
  });
  if (global.quiet) {
    std::cout << sweep.id() << "\n" << std::flush;
  } else {
    std::cout << "submitted sweep " << sweep.id() << ": " << sweep.job_ids_size() << " jobs\n"
              << std::flush;
  }
  if (!options.watch) return kOk;
  return WatchSweep(connection, sweep.id(), options.poll_s, global.quiet);
}

int RunSweepShow(const GlobalOptions& global, const std::string& id, bool json) {
  Connection connection(global.connection);
  const v1::Sweep sweep = GetSweep(connection, id);
  if (json) {
    std::cout << message_json::PrintJson(sweep);
    return kOk;
  }
  std::cout << CountsLine(sweep) << (sweep.done() ? "; done" : "") << "\n";
  std::cout << "created " << FormatTime(sweep.create_time()) << ", base "
            << SceneSummary(sweep.spec().base()) << "\n";
  std::map<std::string, v1::Job> jobs;
  for (v1::Job& job : ListJobs(connection, v1::Job::STATE_UNSPECIFIED, id, 0)) {
    jobs[job.id()] = std::move(job);
  }
  Table table({"JOB", "PRESSURE [kPa]", "SPEED [rpm]", "VISCOSITY [cP]", "STATE", "PROGRESS"});
  for (const std::string& job_id : sweep.job_ids()) {
    const auto found = jobs.find(job_id);
    if (found == jobs.end()) {
      table.AddRow({job_id, "?", "?", "?", "(deleted)", "-"});
      continue;
    }
    const v1::Job& job = found->second;
    const v1::GyratoryScene& g = EffectiveGyratory(job);
    std::string state = StateName(job.state());
    if (!job.failure_reason().empty()) state += ": " + job.failure_reason();
    const auto shown = [](bool has, double v) { return has ? General(v) : std::string("?"); };
    table.AddRow({job_id, shown(g.has_pressure_kpa(), g.pressure_kpa()),
                  shown(g.has_speed_rpm(), g.speed_rpm()),
                  shown(g.has_viscosity_cp(), g.viscosity_cp()), state, ProgressSummary(job)});
  }
  std::cout << table.ToString();
  return kOk;
}

int RunSweepList(const GlobalOptions& global) {
  Connection connection(global.connection);
  v1::ListSweepsRequest request;
  request.set_page_size(200);
  std::vector<v1::Sweep> sweeps;
  for (;;) {
    v1::ListSweepsResponse response;
    CallOrThrow(connection, "cannot list sweeps", [&](grpc::ClientContext* context) {
      return connection.stub().ListSweeps(context, request, &response);
    });
    sweeps.insert(sweeps.end(), response.sweeps().begin(), response.sweeps().end());
    if (response.next_page_token().empty()) break;
    request.set_page_token(response.next_page_token());
  }
  if (global.quiet) {
    for (const v1::Sweep& s : sweeps) std::cout << s.id() << "\n";
    return kOk;
  }
  Table table({"ID", "JOBS", "DONE", "SUCCEEDED", "FAILED", "CANCELLED", "BASE", "CREATED"});
  for (const v1::Sweep& s : sweeps) {
    table.AddRow({s.id(), std::to_string(s.job_ids_size()), s.done() ? "yes" : "no",
                  std::to_string(s.counts().succeeded()), std::to_string(s.counts().failed()),
                  std::to_string(s.counts().cancelled()), SceneSummary(s.spec().base()),
                  FormatTime(s.create_time())});
  }
  std::cout << table.ToString();
  if (sweeps.empty()) std::cout << "(no sweeps)\n";
  return kOk;
}

int RunSweepCancel(const GlobalOptions& global, const std::string& id) {
  Connection connection(global.connection);
  v1::CancelSweepRequest request;
  request.set_sweep_id(id);
  v1::Sweep sweep;
  CallOrThrow(connection, "cannot cancel sweep " + id, [&](grpc::ClientContext* context) {
    return connection.stub().CancelSweep(context, request, &sweep);
  });
  if (!global.quiet) std::cout << "cancel requested: " << CountsLine(sweep) << "\n";
  return kOk;
}

}  // namespace

void AddSweepCommands(CLI::App& app, GlobalOptions& global, CommandSet& commands) {
  CLI::App* sweep = app.add_subcommand(
      "sweep", "Submit a parametric sweep (pressures x speeds x viscosities); show, list, cancel");
  sweep->require_subcommand(0, 1);
  auto options = std::make_shared<SweepOptions>();
  AddSpecFlags(sweep, &options->base, SpecFlagSet::kSweepBase);
  sweep->add_option("--pressure", options->pressures,
                    "Comma-separated plate pressures, e.g. 10kPa,100kPa,0.6MPa [" +
                        AcceptedUnits(Quantity::kPressure) + "]");
  sweep->add_option(
      "--speed", options->speeds,
      "Comma-separated gyration speeds, e.g. 3rpm,30rpm [" + AcceptedUnits(Quantity::kSpeed) + "]");
  sweep->add_option(
      "--viscosity", options->viscosities,
      "Comma-separated viscosities, e.g. 0cP,100cP [" + AcceptedUnits(Quantity::kViscosity) + "]");
  sweep->add_option("--seeds", options->seeds,
                    "Comma-separated seeds of the random fill, e.g. 1,2,3: each point on "
                    "packings of its own (the innermost axis)");
  sweep->add_option("--priority", options->priority, "Higher runs first (default 0)");
  sweep->add_option("--request-id", options->request_id, "Makes a retried submit idempotent");
  sweep->add_flag("--watch,-w", options->watch,
                  "Then show the counts of points until all are done");
  sweep->add_option("--poll", options->poll_s, "With --watch: seconds between polls")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  sweep->add_flag("--dry-run", options->dry_run,
                  "Print the SweepSpec JSON that would be submitted, and submit nothing");
  sweep->footer(
      "A list left out keeps the base's value. Points run pressure outermost, then speed,\n"
      "then viscosity, then seed. With --watch the exit code is 0 when every point SUCCEEDED, 2 if\n"
      "any FAILED, 3 if any was CANCELLED.\n"
      "Examples:\n"
      "  gyrocomp sweep --spec base.json --pressure 10kPa,100kPa,600kPa --viscosity 0cP,100cP\n"
      "  gyrocomp sweep --particles 2000 --gyrations 5 --speed 3rpm,30rpm,100rpm --watch\n"
      "  gyrocomp sweep show 9a7b...    (or: gyrocomp sweep status 9a7b...)\n"
      "  gyrocomp sweep list\n"
      "  gyrocomp sweep cancel 9a7b...");
  commands.Add(sweep, [&global, options] { return RunSweep(global, *options); });

  CLI::App* show = sweep->add_subcommand("show", "A sweep's counts and its points");
  show->alias("status");
  auto show_id = std::make_shared<std::string>();
  auto show_json = std::make_shared<bool>(false);
  show->add_option("ID", *show_id, "The sweep id")->required();
  show->add_flag("--json", *show_json, "Print the Sweep message as JSON");
  show->footer("Examples:\n  gyrocomp sweep show 9a7b...\n  gyrocomp sweep status 9a7b... --json");
  commands.Add(
      show, [&global, show_id, show_json] { return RunSweepShow(global, *show_id, *show_json); });

  CLI::App* list = sweep->add_subcommand("list", "List sweeps, oldest first");
  list->footer("Example:\n  gyrocomp sweep list");
  commands.Add(list, [&global] { return RunSweepList(global); });

  CLI::App* cancel = sweep->add_subcommand("cancel", "Cancel every unfinished point of a sweep");
  auto cancel_id = std::make_shared<std::string>();
  cancel->add_option("ID", *cancel_id, "The sweep id")->required();
  cancel->footer("Example:\n  gyrocomp sweep cancel 9a7b...");
  commands.Add(cancel, [&global, cancel_id] { return RunSweepCancel(global, *cancel_id); });
}

}  // namespace gyrocomp::cli
