// gyrocomp submit: a JobSpec from --spec and/or flags with units; prints the
// new job's id; with --watch, follows it to the end.
#include <fstream>
#include <iostream>
#include <memory>

#include "command.h"
#include "format.h"
#include "io/message_json.h"
#include "spec_flags.h"
#include "watch.h"

namespace gyrocomp::cli {
namespace {

struct SubmitOptions {
  SpecFlags spec;
  int priority = 0;
  std::string request_id;
  bool watch = false;
  bool dry_run = false;
  std::string id_file;  // the new job's id is written here (for scripts that also watch)
  WatchOptions watch_options;
};

int RunSubmit(const GlobalOptions& global, const SubmitOptions& options) {
  v1::SubmitJobRequest request;
  *request.mutable_spec() = BuildJobSpec(options.spec);
  request.set_priority(options.priority);
  request.set_request_id(options.request_id);
  if (options.dry_run) {
    std::cout << message_json::PrintJson(request.spec(), {.all_fields = false});
    return kOk;
  }
  Connection connection(global.connection);
  v1::Job job;
  CallOrThrow(connection, "cannot submit the job", [&](grpc::ClientContext* context) {
    return connection.stub().SubmitJob(context, request, &job);
  });
  if (!options.id_file.empty()) {
    std::ofstream out(options.id_file, std::ios::trunc);
    out << job.id() << "\n";
    if (!out.flush()) {
      std::cerr << "gyrocomp: error: cannot write the job id to " << options.id_file << " (job "
                << job.id() << " was submitted)\n";
      return kError;
    }
  }
  if (global.quiet) {
    std::cout << job.id() << "\n" << std::flush;
  } else {
    std::cout << "submitted job " << job.id() << " (" << SceneSummary(job)
              << "): " << StateName(job.state()) << "\n"
              << std::flush;
  }
  if (!options.watch) return kOk;
  WatchOptions watch = options.watch_options;
  watch.quiet = global.quiet;
  return WatchJob(connection, job.id(), watch);
}

}  // namespace

void AddSubmitCommand(CLI::App& app, GlobalOptions& global, CommandSet& commands) {
  CLI::App* submit = app.add_subcommand(
      "submit", "Queue a gyratory compaction job (from --spec and/or flags); print its id");
  auto options = std::make_shared<SubmitOptions>();
  AddSpecFlags(submit, &options->spec);
  submit->add_option("--priority", options->priority, "Higher runs first (default 0)");
  submit->add_option("--request-id", options->request_id,
                     "Makes a retried submit idempotent: the same id returns the same job");
  submit->add_flag("--watch,-w", options->watch, "Then follow the job as `watch` does");
  submit
      ->add_option("--reconnect-timeout", options->watch_options.reconnect_timeout_s,
                   "With --watch: seconds to keep reconnecting to a restarting daemon")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  submit->add_option("--id-file", options->id_file,
                     "Also write the new job's id to this file (e.g. with --watch in a script)");
  submit->add_flag("--dry-run", options->dry_run,
                   "Print the JobSpec JSON that would be submitted, and submit nothing");
  submit->footer(
      "Units: pressure Pa, kPa, MPa; speed rpm, rad/s, Hz (rev/s); viscosity cP, mPa.s,\n"
      "Pa.s; angle deg, rad; times s, ms; lengths um, mm, cm, m. A value needs its unit.\n"
      "The flags override the --spec file's gyratory fields; --duration, --gyrations and\n"
      "--target-phi together replace the file's stop criteria (the first reached stops).\n"
      "Without --spec, unset fields take the server's defaults (docs/spec.md).\n"
      "Examples:\n"
      "  gyrocomp submit --spec docs/examples/default.json\n"
      "  gyrocomp submit --pressure 100kPa --speed 30rpm --viscosity 100cP --angle 0.25deg \\\n"
      "      --particles 2000 --gyrations 5 --stiffness-scale 0.05 --watch\n"
      "  id=$(gyrocomp --quiet submit --spec base.json --pressure 0.6MPa)\n"
      "Exit codes: 0 submitted (with --watch: SUCCEEDED), 2 FAILED, 3 CANCELLED,\n"
      "5 refused (the message names the field and its range), 64 bad flags, 69 no daemon.");
  commands.Add(submit, [&global, options] { return RunSubmit(global, *options); });
}

}  // namespace gyrocomp::cli
