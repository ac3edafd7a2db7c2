// gyrocomp: the command-line client of gyrocompd.
// It depends on the API (proto/gyrocomp/v1) only.
#include <CLI/CLI.hpp>
#include <exception>
#include <iostream>

#include "command.h"
#include "errors.h"
#include "exit_codes.h"

namespace gyrocomp::cli {
namespace {

constexpr const char* kExamples =
    "Examples:\n"
    "  gyrocomp submit --pressure 100kPa --speed 30rpm --viscosity 100cP --particles 2000 \\\n"
    "      --gyrations 5 --stiffness-scale 0.05 --watch\n"
    "  gyrocomp submit --spec docs/examples/default.json\n"
    "  gyrocomp watch ID\n"
    "  gyrocomp list --state running\n"
    "  gyrocomp result ID --csv > curve.csv\n"
    "  gyrocomp fit ID\n"
    "  gyrocomp snapshot ID --at 0.1s --vtk out.vtp\n"
    "  gyrocomp sweep --spec base.json --pressure 10kPa,100kPa,600kPa --viscosity 0cP,100cP\n"
    "  gyrocomp --address lab:50051 --tls-ca ca.pem --token \"$TOKEN\" server-info\n"
    "Run `gyrocomp COMMAND --help` for a command's flags.\n\n";

int Main(int argc, char** argv) {
  CLI::App app{"gyrocomp: submit, watch and fetch DEM gyratory-compaction jobs on a gyrocompd."};
  app.require_subcommand(1);
  app.fallthrough();  // global flags are accepted after the command too
  GlobalOptions global;
  AddConnectionFlags(&app, &global.connection);
  app.add_flag("--quiet,-q", global.quiet, "Print only what scripts need (ids), no progress lines");
  app.footer(std::string(kExamples) + kExitCodesHelp);

  CommandSet commands;
  AddSubmitCommand(app, global, commands);
  AddWatchCommand(app, global, commands);
  AddJobCommands(app, global, commands);
  AddResultCommands(app, global, commands);
  AddSweepCommands(app, global, commands);
  AddServerInfoCommand(app, global, commands);
  AddSnapshotCommands(app, global, commands);
  for (CLI::App* command : app.get_subcommands({})) {
    if (command->get_footer().find("Exit codes") == std::string::npos) {
      command->footer(command->get_footer() + "\nExit codes: see `gyrocomp --help`.");
    }
  }

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) {  // --help
      app.exit(e);
      return kOk;
    }
    const std::vector<std::string> extra = app.remaining();
    if (dynamic_cast<const CLI::RequiredError*>(&e) != nullptr && !extra.empty() &&
        app.get_subcommands().empty()) {
      PrintError("unknown command '" + extra.front() +
                 "'; commands: submit, watch, list, show, cancel, delete, result, fit, sweep, "
                 "snapshot, server-info");
    } else {
      PrintError(e.what());
    }
    std::cerr << "Run with --help for more information.\n";
    return kUsage;
  }
  const std::function<int()>* run = commands.Parsed();
  if (run == nullptr) {
    PrintError("no command given");
    return kUsage;
  }
  try {
    return (*run)();
  } catch (const CliError& e) {
    PrintError(e.what());
    return e.code();
  } catch (const std::exception& e) {
    PrintError(e.what());
    return kError;
  }
}

}  // namespace
}  // namespace gyrocomp::cli

int main(int argc, char** argv) { return gyrocomp::cli::Main(argc, argv); }
