// gyrocomp snapshot: a job's snapshots (ListSnapshots, GetSnapshot) listed,
// or written for ParaView (VTK XML .vtp, a .pvd series) and OVITO (LAMMPS dump).
#include <filesystem>
#include <iostream>
#include <memory>

#include "command.h"
#include "format.h"
#include "io/snapshot_files.h"
#include "table.h"
#include "units.h"

namespace gyrocomp::cli {
namespace {

struct SnapshotOptions {
  std::string id;
  std::string at;  // a duration with its unit
  int index = -1;
  std::string stage;
  bool all = false;
  std::string vtk;
  std::string lammps;
};

std::vector<v1::SnapshotInfo> List(const Connection& connection, const std::string& id) {
  v1::ListSnapshotsRequest request;
  request.set_job_id(id);
  v1::ListSnapshotsResponse response;
  CallOrThrow(connection, "cannot list the snapshots of job " + id,
              [&](grpc::ClientContext* context) {
                return connection.stub().ListSnapshots(context, request, &response);
              });
  return {response.snapshots().begin(), response.snapshots().end()};
}

v1::Snapshot Get(const Connection& connection, const v1::GetSnapshotRequest& request) {
  v1::Snapshot snapshot;
  CallOrThrow(connection, "cannot get the snapshot of job " + request.job_id(),
              [&](grpc::ClientContext* context) {
                return connection.stub().GetSnapshot(context, request, &snapshot);
              });
  return snapshot;
}

void PrintList(const std::vector<v1::SnapshotInfo>& snapshots) {
  Table table({"INDEX", "STAGE", "T_S", "PARTICLES", "CONTACTS", "STORED_KB"});
  for (const v1::SnapshotInfo& s : snapshots) {
    table.AddRow({std::to_string(s.index()), s.stage(), General(s.scheduled_time()),
                  std::to_string(s.particles()), std::to_string(s.contacts()),
                  Fixed(static_cast<double>(s.stored_bytes()) / 1024.0, 1)});
  }
  std::cout << table.ToString();
}

int RunSnapshot(const GlobalOptions& global, const SnapshotOptions& o) {
  const int chosen = (!o.at.empty()) + (o.index >= 0) + (!o.stage.empty()) + o.all;
  if (chosen > 1) throw UsageError("give one of --at, --index, --stage and --all");
  const bool write = !o.vtk.empty() || !o.lammps.empty();
  const std::filesystem::path vtk(o.vtk);
  if (!o.vtk.empty() && vtk.extension() != ".vtp" && vtk.extension() != ".pvd") {
    throw UsageError("--vtk " + o.vtk + ": allowed a .vtp file (one snapshot) or a .pvd file (a series)");
  }
  if (vtk.extension() == ".pvd" && chosen == 1 && !o.all) {
    throw UsageError("--vtk " + o.vtk + ": a .pvd series takes --all (or no selection); give a .vtp "
                     "path for one snapshot");
  }
  if (vtk.extension() == ".vtp" && (o.all || chosen == 0)) {
    throw UsageError("--vtk " + o.vtk + ": a .vtp file holds one snapshot: choose it with --at, "
                     "--index or --stage, or give a .pvd path for the series");
  }
  double at = 0.0;
  if (!o.at.empty()) at = ParseQuantity("--at", o.at, Quantity::kDuration);

  Connection connection(global.connection);
  const std::vector<v1::SnapshotInfo> infos = List(connection, o.id);
  if (!write) {
    if (chosen == 0 || o.all) {
      if (infos.empty() && !global.quiet) {
        std::cerr << "job " << o.id << " has no snapshots (its spec asks for them: snapshot_times, "
                     "snapshot_interval, snapshot_stages; docs/snapshots.md)\n";
      }
      PrintList(infos);
      return kOk;
    }
    throw UsageError("say what to write: --vtk PATH.vtp and/or --lammps PATH.dump");
  }

  std::vector<v1::Snapshot> snapshots;
  if (chosen == 0 || o.all) {
    if (infos.empty()) {
      throw CliError(kNotFound, "job " + o.id + " has no snapshots (its spec asks for them: "
                                "snapshot_times, snapshot_interval, snapshot_stages; "
                                "docs/snapshots.md)");
    }
    for (const v1::SnapshotInfo& info : infos) {
      v1::GetSnapshotRequest request;
      request.set_job_id(o.id);
      request.set_index(info.index());
      snapshots.push_back(Get(connection, request));
    }
  } else {
    v1::GetSnapshotRequest request;
    request.set_job_id(o.id);
    if (!o.at.empty()) request.set_time(at);
    if (o.index >= 0) request.set_index(o.index);
    if (!o.stage.empty()) request.set_stage(o.stage);
    snapshots.push_back(Get(connection, request));
  }

  std::vector<std::string> written;
  try {
    if (!o.vtk.empty()) {
      const std::vector<std::string> files =
          vtk.extension() == ".pvd" ? snapshot_files::WriteVtkSeries(snapshots, o.vtk)
                                    : snapshot_files::WriteVtk(snapshots.front(), o.vtk);
      written.insert(written.end(), files.begin(), files.end());
    }
    if (!o.lammps.empty()) {
      const std::vector<std::string> files = snapshot_files::WriteLammps(snapshots, o.lammps);
      written.insert(written.end(), files.begin(), files.end());
    }
  } catch (const std::runtime_error& e) {
    throw CliError(kError, e.what());
  }
  if (!global.quiet) {
    std::cerr << snapshots.size() << (snapshots.size() == 1 ? " snapshot" : " snapshots") << " ("
              << snapshots.front().ids_size() << " particles, "
              << snapshots.front().contact_first_size() << " contacts in the first) written to:\n";
  }
  for (const std::string& path : written) std::cout << path << "\n";
  return kOk;
}

}  // namespace

void AddSnapshotCommands(CLI::App& app, GlobalOptions& global, CommandSet& commands) {
  CLI::App* snapshot = app.add_subcommand(
      "snapshot", "A job's snapshots: list them, or write them for ParaView (VTK) and OVITO (LAMMPS)");
  auto options = std::make_shared<SnapshotOptions>();
  snapshot->add_option("ID", options->id, "The job id")->required();
  snapshot->add_option("--at", options->at,
                       "The stage IV snapshot asked for at this time, with its unit (0.1s, 5ms)");
  snapshot->add_option("--index", options->index, "The snapshot of this index (see the list)");
  snapshot->add_option("--stage", options->stage,
                       "The snapshot at the end of this stage: fill, settle or tilt");
  snapshot->add_flag("--all", options->all, "Every snapshot (the default when writing a .pvd or dump)");
  snapshot->add_option("--vtk", options->vtk,
                       "Write VTK XML for ParaView: PATH.vtp for one snapshot (the particles, with "
                       "PATH_contacts.vtp and PATH_walls.vtp beside it), PATH.pvd for the series");
  snapshot->add_option("--lammps", options->lammps,
                       "Write a LAMMPS text dump for OVITO, one frame per snapshot (the contacts as "
                       "a dump local in PATH_contacts)");
  snapshot->footer(
      "Without --vtk or --lammps: the list of the job's snapshots (index, stage, time, size).\n"
      "A job takes the snapshots its spec asks for (snapshot_times, snapshot_interval,\n"
      "snapshot_stages; docs/snapshots.md). No such snapshot: exit 4, listing those there are.\n"
      "Examples:\n"
      "  gyrocomp snapshot 6f1c0e2a\n"
      "  gyrocomp snapshot 6f1c0e2a --at 0.1s --vtk out.vtp\n"
      "  gyrocomp snapshot 6f1c0e2a --stage settle --lammps settled.dump\n"
      "  gyrocomp snapshot 6f1c0e2a --vtk series.pvd --lammps series.dump");
  commands.Add(snapshot, [&global, options] { return RunSnapshot(global, *options); });
}

}  // namespace gyrocomp::cli
