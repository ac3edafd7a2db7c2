// gyrocomp result and fit: a finished job's result (GetResult) as a summary,
// CSV or JSON, and its fitted compaction laws as a table.
#include <iostream>
#include <memory>

#include "command.h"
#include "fits_table.h"
#include "format.h"
#include "io/message_json.h"
#include "io/result_csv.h"
#include "table.h"

namespace gyrocomp::cli {
namespace {

struct ResultOptions {
  std::string id;
  bool csv = false;
  bool gyrations = false;
  bool histograms = false;
  bool json = false;
};

v1::JobResult GetResult(const Connection& connection, const std::string& id) {
  v1::GetResultRequest request;
  request.set_job_id(id);
  v1::JobResult result;
  CallOrThrow(connection, "cannot get the result of job " + id, [&](grpc::ClientContext* context) {
    return connection.stub().GetResult(context, request, &result);
  });
  return result;
}

std::string StatusName(v1::GyratoryResult::Status status) {
  return status == v1::GyratoryResult::STATUS_UNSPECIFIED ? "PARTIAL (the job is still running)"
                                                          : v1::GyratoryResult::Status_Name(status);
}

std::string DescribeTrip(const v1::GuardTrip& trip) {
  if (!trip.message().empty()) return trip.message();
  return "guard '" + trip.guard() + "' tripped at step " + std::to_string(trip.step()) +
         " (t = " + General(trip.time()) + " s): value " + General(trip.value()) + ", limit " +
         General(trip.limit());
}

void PrintSummary(const std::string& id, const v1::GyratoryResult& r, std::ostream& out) {
  out << "job " << id << ": " << StatusName(r.status());
  if (!r.stop_reason().empty()) out << ", stopped by " << r.stop_reason();
  out << "\n";
  if (r.status() == v1::GyratoryResult::FAILED)
    out << "failure: " << DescribeTrip(r.failure()) << "\n";
  out << "specimen: " << r.particle_count()
      << " particles, D = " << General(r.mold_diameter() * 1e3)
      << " mm, E = " << General(r.youngs_modulus() / 1e6) << " MPa as simulated\n";
  if (r.samples_size() > 0) {
    const v1::CompactionSample& first = r.samples(0);
    const v1::CompactionSample& last = r.samples(r.samples_size() - 1);
    out << "final: t = " << General(last.t()) << " s (t_tilde " << General(last.t_tilde()) << "), "
        << Fixed(last.gyrations(), 3) << " gyrations, phi " << Fixed(last.solid_fraction(), 4);
    if (last.has_visco_plastic_solid_fraction()) {
      out << " (visco-plastic " << Fixed(last.visco_plastic_solid_fraction(), 4) << ")";
    }
    out << ", from phi " << Fixed(first.solid_fraction(), 4) << " at t = 0\n";
    if (last.has_core_solid_fraction() && first.has_core_solid_fraction()) {
      out << "       core region (core_margin_d from the mold and plates): phi "
          << Fixed(last.core_solid_fraction(), 4) << ", from "
          << Fixed(first.core_solid_fraction(), 4) << " at t = 0\n";
    }
    out << "       plate pressure " << General(last.pressure() / 1e3) << " kPa (rms "
        << General(last.pressure_rms() / 1e3, 3) << "), coordination "
        << Fixed(last.coordination(), 2) << ", max overlap / R "
        << General(last.max_overlap_ratio(), 3) << "\n";
  }
  out << "data: " << r.samples_size() << " samples, " << r.gyrations_size()
      << " per-gyration rows, " << r.histograms_size() << " force histograms\n";
  const v1::TimeScales& ts = r.time_scales();
  out << "time scales: shear rate " << General(ts.shear_rate()) << " 1/s, tau_s "
      << General(ts.shear_time()) << " s, tau_v " << General(ts.viscous_time()) << " s, tau_i "
      << General(ts.inertial_time()) << " s; I_v " << General(ts.viscous_number()) << ", I "
      << General(ts.inertial_number()) << "\n";
  if (r.has_elastic()) {
    const v1::ElasticCorrection& e = r.elastic();
    out << "elastic correction: delta_n / r " << General(e.overlap_ratio()) << ", delta_phi_e "
        << General(e.delta_phi()) << " (Monte Carlo " << General(e.monte_carlo_delta_phi())
        << " +- " << General(e.monte_carlo_standard_error(), 2) << ")\n";
  }
  if (r.has_fits()) {
    out << "best fit: " << (r.fits().best().empty() ? "none identifiable" : r.fits().best())
        << " (t >= " << General(r.fits().fit_start()) << " s; `gyrocomp fit " << id
        << "` for all laws)\n";
    out << CreepLine(r.fits());
  }
  if (r.stages_size() > 0) {
    Table stages({"STAGE", "END CLOCK [s]", "PHI", "KINETIC [J]", "WALL [s]", "NOTE"});
    for (const v1::StageReport& s : r.stages()) {
      stages.AddRow({s.name(), General(s.end_time()), Fixed(s.solid_fraction(), 4),
                     General(s.kinetic_energy(), 3), Fixed(s.wall_seconds(), 2), s.note()});
    }
    out << stages.ToString();
  }
  const v1::RunStatistics& st = r.statistics();
  out << "run: " << st.steps() << " steps of " << General(st.time_step().time_step(), 3) << " s ("
      << (st.time_step().binding().empty() ? "?" : st.time_step().binding()) << "), "
      << General(st.simulated_time()) << " s simulated in " << Fixed(st.wall_seconds(), 2)
      << " s wall, " << General(st.ns_per_particle_step(), 3) << " ns/particle-step, "
      << st.neighbor_builds() << " neighbour builds\n";
}

void PrintFreeSummary(const std::string& id, const v1::FreeSceneResult& r, std::ostream& out) {
  out << "job " << id << ": free scene, "
      << (r.status() == v1::FreeSceneResult::STATUS_UNSPECIFIED
              ? std::string("PARTIAL")
              : v1::FreeSceneResult::Status_Name(r.status()))
      << "\n";
  if (r.status() == v1::FreeSceneResult::FAILED)
    out << "failure: " << DescribeTrip(r.failure()) << "\n";
  out << "contacts: " << r.contacts().particle_contacts() << " pairs, coordination "
      << Fixed(r.contacts().coordination(), 2) << "\n";
  out << "run: " << r.statistics().steps() << " steps, " << General(r.statistics().simulated_time())
      << " s simulated in " << Fixed(r.statistics().wall_seconds(), 2) << " s wall\n";
  out << "(use --json for the whole result)\n";
}

bool Failed(const v1::JobResult& result) {
  return (result.has_gyratory() && result.gyratory().status() == v1::GyratoryResult::FAILED) ||
         (result.has_free_scene() && result.free_scene().status() == v1::FreeSceneResult::FAILED);
}
bool Cancelled(const v1::JobResult& result) {
  return (result.has_gyratory() && result.gyratory().status() == v1::GyratoryResult::CANCELLED) ||
         (result.has_free_scene() &&
          result.free_scene().status() == v1::FreeSceneResult::CANCELLED);
}

int RunResult(const GlobalOptions& global, const ResultOptions& options) {
  const int formats = options.csv + options.gyrations + options.histograms + options.json;
  if (formats > 1) throw UsageError("choose one of --csv, --gyrations, --histograms, --json");
  Connection connection(global.connection);
  const v1::JobResult result = GetResult(connection, options.id);
  const std::string& id = options.id;
  const bool failed = Failed(result);
  if (options.json) {
    std::cout << message_json::PrintJson(result);
    if (failed) PrintError("job " + id + " FAILED; the result is partial");
    return failed ? kJobFailed : kOk;
  }
  if (options.csv || options.gyrations || options.histograms) {
    if (!result.has_gyratory()) {
      throw UsageError("--csv, --gyrations and --histograms need a gyratory job; " + id +
                       " is a free scene (use --json)");
    }
    if (failed) {
      // As gyrocomp-sim: a failed run writes no CSV that could pass for its curve.
      throw CliError(kJobFailed, "job " + id + " FAILED, no CSV written: " +
                                     DescribeTrip(result.gyratory().failure()));
    }
    const v1::GyratoryResult& g = result.gyratory();
    std::cout << (options.csv         ? result_csv::CurveCsv(g)
                  : options.gyrations ? result_csv::GyrationsCsv(g)
                                      : result_csv::HistogramsCsv(g));
    return kOk;
  }
  if (result.has_gyratory()) {
    PrintSummary(id, result.gyratory(), std::cout);
  } else {
    PrintFreeSummary(id, result.free_scene(), std::cout);
  }
  if (failed) return kJobFailed;
  return Cancelled(result) ? kJobCancelled : kOk;
}

int RunFit(const GlobalOptions& global, const std::string& id, bool json) {
  Connection connection(global.connection);
  const v1::JobResult result = GetResult(connection, id);
  if (!result.has_gyratory()) throw UsageError("job " + id + " is a free scene: it has no fits");
  const v1::GyratoryResult& g = result.gyratory();
  if (!g.has_fits()) {
    if (g.status() == v1::GyratoryResult::FAILED) {
      throw CliError(kJobFailed,
                     "job " + id + " FAILED, so it was not analysed: " + DescribeTrip(g.failure()));
    }
    throw CliError(kRefused, "job " + id + " has no fits yet (" + StatusName(g.status()) + ")");
  }
  if (json) {
    std::cout << message_json::PrintJson(g.fits());
    return kOk;
  }
  std::cout << "fits of phi, t >= " << General(g.fits().fit_start()) << " s; * best (lowest AIC "
            << "among the identifiable): " << (g.fits().best().empty() ? "none" : g.fits().best())
            << "\n";
  std::cout << FitsTable(g.fits());
  std::cout << CreepLine(g.fits());
  return kOk;
}

}  // namespace

void AddResultCommands(CLI::App& app, GlobalOptions& global, CommandSet& commands) {
  CLI::App* result = app.add_subcommand("result", "A job's result: summary, curve CSV or JSON");
  auto options = std::make_shared<ResultOptions>();
  result->add_option("ID", options->id, "The job id")->required();
  result->add_flag("--csv", options->csv,
                   "The curve as CSV: one row per sample (t_s, t_hat, t_tilde, gyrations, "
                   "height_mm, solid_fraction, ...)");
  result->add_flag("--gyrations", options->gyrations,
                   "The per-gyration table as CSV (gyration, t_s, height_mm, solid_fraction, "
                   "air_voids_percent)");
  result->add_flag("--histograms", options->histograms,
                   "The contact-force histograms as CSV, one row per bin");
  result->add_flag("--json", options->json, "The whole JobResult as JSON");
  result->footer(
      "Without a format flag: a summary (final phi, time scales, fits, stages, run stats).\n"
      "A running job gives its partial result; a queued one is refused (exit 5). A FAILED\n"
      "job exits 2: --json and the summary still print the partial result, CSV is not written.\n"
      "Examples:\n"
      "  gyrocomp result 6f1c0e2a\n"
      "  gyrocomp result 6f1c0e2a --csv > curve.csv\n"
      "  gyrocomp result 6f1c0e2a --gyrations > gyrations.csv\n"
      "  gyrocomp result 6f1c0e2a --json | jq .gyratory.fits.best");
  commands.Add(result, [&global, options] { return RunResult(global, *options); });

  CLI::App* fit = app.add_subcommand("fit", "The compaction laws fitted to a job's curve");
  auto fit_id = std::make_shared<std::string>();
  auto fit_json = std::make_shared<bool>(false);
  fit->add_option("ID", *fit_id, "The job id")->required();
  fit->add_flag("--json", *fit_json, "Print the CompactionFits message as JSON");
  fit->footer(
      "One row per law (mehta, knight, stretched_exponential, log_linear against t, and\n"
      "log_linear against log10 N per gyration): parameters with standard errors, RMSE,\n"
      "R^2, AIC, points and the window fitted; CONVERGED says NO (with why) for a flagged fit.\n"
      "Examples:\n  gyrocomp fit 6f1c0e2a\n  gyrocomp fit 6f1c0e2a --json");
  commands.Add(fit, [&global, fit_id, fit_json] { return RunFit(global, *fit_id, *fit_json); });
}

}  // namespace gyrocomp::cli
