// gyrocomp list, show, cancel, delete: the job resource.
#include <iostream>
#include <memory>

#include "command.h"
#include "format.h"
#include "job_list.h"
#include "io/message_json.h"
#include "table.h"

namespace gyrocomp::cli {
namespace {

struct ListOptions {
  std::string state;
  std::string sweep;
  int limit = 100;
  bool json = false;
};

int RunList(const GlobalOptions& global, const ListOptions& options) {
  std::optional<v1::Job::State> state;
  if (!options.state.empty()) {
    state = ParseState(options.state);
    if (!state) {
      throw UsageError("--state '" + options.state +
                       "': expected one of queued, running, succeeded, failed, cancelled");
    }
  }
  Connection connection(global.connection);
  const std::vector<v1::Job> jobs = ListJobs(connection, state.value_or(v1::Job::STATE_UNSPECIFIED),
                                             options.sweep, options.limit);
  if (options.json) {
    v1::ListJobsResponse all;
    for (const v1::Job& job : jobs) *all.add_jobs() = job;
    std::cout << message_json::PrintJson(all);
    return kOk;
  }
  if (global.quiet) {
    for (const v1::Job& job : jobs) std::cout << job.id() << "\n";
    return kOk;
  }
  Table table({"ID", "STATE", "SCENE", "PROGRESS", "CREATED"});
  for (const v1::Job& job : jobs) {
    std::string state_text = StateName(job.state());
    if (job.cancel_requested() && !IsFinal(job.state())) state_text += " (cancelling)";
    table.AddRow({job.id(), state_text, SceneSummary(job), ProgressSummary(job),
                  FormatTime(job.create_time())});
  }
  std::cout << table.ToString();
  if (jobs.empty()) std::cout << "(no jobs)\n";
  return kOk;
}

v1::Job GetJob(const Connection& connection, const std::string& id) {
  v1::GetJobRequest request;
  request.set_job_id(id);
  v1::Job job;
  CallOrThrow(connection, "cannot get job " + id, [&](grpc::ClientContext* context) {
    return connection.stub().GetJob(context, request, &job);
  });
  return job;
}

// `g` is the effective scene (the server fills in every default); a field
// a server left unset shows as "?": the client restates no default.
void PrintGyratorySpec(const v1::GyratoryScene& g, std::ostream& out) {
  const auto value = [](bool has, double v) { return has ? General(v) : std::string("?"); };
  out << "scene       gyratory compaction\n";
  out << "particles   "
      << (g.fill_height_mm() > 0
              ? "to fill " + General(g.fill_height_mm()) + " mm"
              : (g.has_particle_count() ? std::to_string(g.particle_count()) : "?"))
      << ", d = " << value(g.has_mean_diameter_mm(), g.mean_diameter_mm()) << " mm +- "
      << value(g.has_size_spread(), g.size_spread()) << " (spread)\n";
  out << "mold        D = "
      << (g.mold_diameter_mm() > 0 ? General(g.mold_diameter_mm()) + " mm" : "?") << ", tilt "
      << value(g.has_tilt_deg(), g.tilt_deg()) << " deg\n";
  out << "load        " << value(g.has_pressure_kpa(), g.pressure_kpa()) << " kPa at "
      << value(g.has_speed_rpm(), g.speed_rpm()) << " rpm\n";
  out << "fluid       " << value(g.has_viscosity_cp(), g.viscosity_cp()) << " cP\n";
  out << "stiffness   x " << value(g.has_stiffness_scale(), g.stiffness_scale()) << " (E = "
      << value(g.material().has_youngs_modulus(), g.material().youngs_modulus() / 1e9)
      << " GPa before scaling)\n";
  out << "stop at     " << StopSummary(g) << "\n";
  out << "seed        " << (g.has_seed() ? std::to_string(g.seed()) : "?") << ", threads "
      << (g.has_threads() ? std::to_string(g.threads()) : "?") << "\n";
}

int RunShow(const GlobalOptions& global, const std::string& id, bool json) {
  Connection connection(global.connection);
  const v1::Job job = GetJob(connection, id);
  if (json) {
    std::cout << message_json::PrintJson(job);
    return kOk;
  }
  std::ostream& out = std::cout;
  out << "job         " << job.id() << "\n";
  out << "state       " << StateName(job.state())
      << (job.cancel_requested() && !IsFinal(job.state()) ? " (cancel requested)" : "") << "\n";
  if (!job.failure_reason().empty()) out << "reason      " << job.failure_reason() << "\n";
  // Where it runs (the local pool, a worker and its Slurm job) or what it waits for.
  if (!job.placement().empty()) out << "placement   " << job.placement() << "\n";
  if (!job.sweep_id().empty()) out << "sweep       " << job.sweep_id() << "\n";
  if (!job.request_id().empty()) out << "request id  " << job.request_id() << "\n";
  out << "priority    " << job.priority() << "\n";
  out << "created     " << FormatTime(job.create_time()) << "\n";
  out << "started     " << FormatTime(job.start_time()) << "\n";
  out << "finished    " << FormatTime(job.finish_time()) << "\n";
  const v1::JobProgress& p = job.progress();
  out << "progress    " << Fixed(100 * p.fraction_done(), 1) << "%, " << p.samples() << " samples";
  if (p.samples() > 0) {
    out << ", t = " << General(p.last_sample_t()) << " s, " << Fixed(p.gyrations(), 3)
        << " gyrations, phi " << Fixed(p.solid_fraction(), 4);
  }
  out << "\n";
  if (job.spec().has_gyratory()) {
    PrintGyratorySpec(EffectiveGyratory(job), out);
    const v1::JobSpec& effective = job.has_effective_spec() ? job.effective_spec() : job.spec();
    out << "ranks       " << (effective.has_ranks() ? effective.ranks() : 1) << " (MPI)\n";
  } else {
    out << "scene       " << SceneSummary(job.spec()) << "\n";
    // A free scene has no effective spec: its ranks are the spec's.
    out << "ranks       " << (job.spec().has_ranks() ? job.spec().ranks() : 1) << " (MPI)\n";
  }
  return kOk;
}

int RunCancel(const GlobalOptions& global, const std::string& id) {
  Connection connection(global.connection);
  v1::CancelJobRequest request;
  request.set_job_id(id);
  v1::Job job;
  CallOrThrow(connection, "cannot cancel job " + id, [&](grpc::ClientContext* context) {
    return connection.stub().CancelJob(context, request, &job);
  });
  if (global.quiet) return kOk;
  if (job.state() == v1::Job::CANCELLED) {
    std::cout << "job " << id << " CANCELLED\n";
  } else if (IsFinal(job.state())) {
    std::cout << "job " << id << " had already finished: " << StateName(job.state()) << "\n";
  } else {
    std::cout << "job " << id << " cancel requested (" << StateName(job.state())
              << "; it stops within about a second)\n";
  }
  return kOk;
}

int RunDelete(const GlobalOptions& global, const std::string& id) {
  Connection connection(global.connection);
  v1::DeleteJobRequest request;
  request.set_job_id(id);
  google::protobuf::Empty empty;
  CallOrThrow(connection, "cannot delete job " + id, [&](grpc::ClientContext* context) {
    return connection.stub().DeleteJob(context, request, &empty);
  });
  if (!global.quiet) std::cout << "deleted job " << id << "\n";
  return kOk;
}

}  // namespace

void AddJobCommands(CLI::App& app, GlobalOptions& global, CommandSet& commands) {
  CLI::App* list = app.add_subcommand("list", "List jobs, oldest first");
  auto list_options = std::make_shared<ListOptions>();
  list->add_option("--state", list_options->state,
                   "Only jobs in this state: queued, running, succeeded, failed, cancelled");
  list->add_option("--sweep", list_options->sweep, "Only the points of this sweep");
  list->add_option("--limit", list_options->limit, "At most this many jobs; 0: all")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  list->add_flag("--json", list_options->json, "Print {\"jobs\": [...]} as JSON");
  list->footer(
      "With --quiet only the ids, one per line.\n"
      "Examples:\n"
      "  gyrocomp list\n"
      "  gyrocomp list --state running\n"
      "  gyrocomp --quiet list --state failed | xargs -n1 gyrocomp delete");
  commands.Add(list, [&global, list_options] { return RunList(global, *list_options); });

  CLI::App* show = app.add_subcommand("show", "Show a job: state, progress, times and its spec");
  auto show_id = std::make_shared<std::string>();
  auto show_json = std::make_shared<bool>(false);
  show->add_option("ID", *show_id, "The job id")->required();
  show->add_flag("--json", *show_json, "Print the Job message as JSON (with its full spec)");
  show->footer("Examples:\n  gyrocomp show 6f1c0e2a\n  gyrocomp show 6f1c0e2a --json");
  commands.Add(show,
               [&global, show_id, show_json] { return RunShow(global, *show_id, *show_json); });

  CLI::App* cancel = app.add_subcommand("cancel", "Cancel a queued or running job");
  auto cancel_id = std::make_shared<std::string>();
  cancel->add_option("ID", *cancel_id, "The job id")->required();
  cancel->footer(
      "A queued job is cancelled at once, a running one within about a second; a\n"
      "finished job is left as it is.\nExample:\n  gyrocomp cancel 6f1c0e2a");
  commands.Add(cancel, [&global, cancel_id] { return RunCancel(global, *cancel_id); });

  CLI::App* remove = app.add_subcommand("delete", "Delete a finished job with its result");
  auto delete_id = std::make_shared<std::string>();
  remove->add_option("ID", *delete_id, "The job id")->required();
  remove->footer(
      "A queued or running job is refused (exit 5): cancel it first.\n"
      "Example:\n  gyrocomp delete 6f1c0e2a");
  commands.Add(remove, [&global, delete_id] { return RunDelete(global, *delete_id); });
}

}  // namespace gyrocomp::cli
