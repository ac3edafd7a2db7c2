// gyrocomp server-info: GetServerInfo — version, workers, limits, job counts.
#include <iostream>
#include <memory>

#include "command.h"
#include "format.h"
#include "io/message_json.h"

namespace gyrocomp::cli {
namespace {

int RunServerInfo(const GlobalOptions& global, bool json) {
  Connection connection(global.connection);
  v1::ServerInfo info;
  CallOrThrow(connection, "cannot get the server info", [&](grpc::ClientContext* context) {
    return connection.stub().GetServerInfo(context, v1::GetServerInfoRequest(), &info);
  });
  if (json) {
    std::cout << message_json::PrintJson(info);
    return kOk;
  }
  const v1::ServerLimits& l = info.limits();
  const v1::SweepCounts& c = info.job_counts();
  std::cout << "server      gyrocompd " << info.version() << " at " << connection.address() << "\n"
            << "started     " << FormatTime(info.start_time()) << "\n"
            << "workers     " << info.workers() << "\n"
            << "limits      " << l.max_particles() << " particles, " << General(l.max_duration_s())
            << " s simulated, " << l.max_queue() << " queued jobs, " << l.max_request_bytes()
            << " bytes per request,\n"
            << "            " << General(l.max_particle_steps()) << " particle-steps, "
            << l.max_result_rows() << " result rows, " << l.max_ranks_per_job()
            << " MPI ranks per job\n"
            << "jobs        " << c.queued() << " queued, " << c.running() << " running, "
            << c.succeeded() << " succeeded, " << c.failed() << " failed, " << c.cancelled()
            << " cancelled\n";
  return kOk;
}

}  // namespace

void AddServerInfoCommand(CLI::App& app, GlobalOptions& global, CommandSet& commands) {
  CLI::App* info =
      app.add_subcommand("server-info", "The daemon's version, workers, limits and job counts");
  auto json = std::make_shared<bool>(false);
  info->add_flag("--json", *json, "Print the ServerInfo message as JSON");
  info->footer(
      "Also a quick check that the daemon is up (exit 0) or not (exit 69).\n"
      "Examples:\n  gyrocomp server-info\n  gyrocomp --address lab-server:50051 --tls-ca ca.pem "
      "server-info --json");
  commands.Add(info, [&global, json] { return RunServerInfo(global, *json); });
}

}  // namespace gyrocomp::cli
