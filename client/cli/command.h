// What every command shares: the global options, the registry that maps a
// parsed (sub)command to the function that runs it, and the unary-call helper.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "connection.h"
#include "errors.h"
#include "progress_bar.h"

namespace gyrocomp::cli {

struct GlobalOptions {
  ConnectionOptions connection;
  bool quiet = false;  // print only what a script needs (ids), no progress
};

class CommandSet {
 public:
  // Register a parent before its subcommands: the last parsed one runs.
  void Add(CLI::App* command, std::function<int()> run) {
    commands_.emplace_back(command, std::move(run));
  }
  // The command the command line chose; nullptr if none.
  const std::function<int()>* Parsed() const {
    const std::function<int()>* chosen = nullptr;
    for (const auto& [command, run] : commands_) {
      if (command->parsed()) chosen = &run;
    }
    return chosen;
  }

 private:
  std::vector<std::pair<CLI::App*, std::function<int()>>> commands_;
};

// One unary call with the token and the deadline; a failed status becomes a
// CliError "<what>: <CODE>: <message>". `call` is (grpc::ClientContext*) -> grpc::Status.
template <typename Call>
void CallOrThrow(const Connection& connection, const std::string& what, Call&& call) {
  grpc::ClientContext context;
  connection.Prepare(&context);
  const grpc::Status status = call(&context);
  if (status.ok()) return;
  CliError error = RpcError(what, status);
  if (status.error_code() == grpc::StatusCode::UNAVAILABLE ||
      status.error_code() == grpc::StatusCode::DEADLINE_EXCEEDED) {
    throw CliError(error.code(), std::string(error.what()) + " (is gyrocompd running at " +
                                     connection.address() + "?)");
  }
  throw error;
}

// The commands, one file per group.
void AddSubmitCommand(CLI::App& app, GlobalOptions& global, CommandSet& commands);
void AddWatchCommand(CLI::App& app, GlobalOptions& global, CommandSet& commands);
void AddJobCommands(CLI::App& app, GlobalOptions& global,
                    CommandSet& commands);  // list show cancel delete
void AddResultCommands(CLI::App& app, GlobalOptions& global, CommandSet& commands);  // result fit
void AddSweepCommands(CLI::App& app, GlobalOptions& global, CommandSet& commands);
void AddServerInfoCommand(CLI::App& app, GlobalOptions& global, CommandSet& commands);
void AddSnapshotCommands(CLI::App& app, GlobalOptions& global, CommandSet& commands);

}  // namespace gyrocomp::cli
