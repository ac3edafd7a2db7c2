// Snapshot files for the viewers people already use (docs/snapshots.md):
//   VTK XML PolyData (.vtp) and its .pvd time series, for ParaView: the
//   particles as points with their arrays, the contact network as lines
//   with their normal force, the mold and plates as polygons;
//   the LAMMPS text dump, for OVITO: one frame per snapshot, and the
//   contacts as a "dump local" file (OVITO loads them as bonds).
// Written by hand (plain ASCII, both formats are simple); the tests read
// them back with VTK's own reader, meshio and ASE.
// Works on the API's message alone, so the CLI (which sees only the API)
// and gyrocomp-sim write the same files.
#pragma once

#include <string>
#include <vector>

#include "gyrocomp/v1/snapshot.pb.h"

namespace gyrocomp::snapshot_files {

// The text of each file.
std::string VtkParticles(const v1::Snapshot& snapshot, double time);
std::string VtkContacts(const v1::Snapshot& snapshot, double time);
std::string VtkWalls(const v1::Snapshot& snapshot, double time);
// One frame of each; frames append.
std::string LammpsAtoms(const v1::Snapshot& snapshot);
std::string LammpsContacts(const v1::Snapshot& snapshot);

// "dir/out.vtp" with suffix "_contacts" -> "dir/out_contacts.vtp".
std::string SiblingPath(const std::string& path, const std::string& suffix);

// The times a series shows: stage IV's t, and for the stage snapshots
// (fill, settle, tilt) their engine clock shifted so that loading is at 0
// (negative times), when the series has a stage IV snapshot to shift by.
std::vector<double> SeriesTimes(const std::vector<v1::Snapshot>& snapshots);

// Write files (each whole or not at all: a temporary file, then a rename)
// and return the paths written; std::runtime_error names a path that failed.
// One snapshot: `path` (.vtp) and its _contacts.vtp and _walls.vtp.
std::vector<std::string> WriteVtk(const v1::Snapshot& snapshot, const std::string& path);
// A series: `pvd_path` (.pvd) and, beside it, <stem>_<index>.vtp with its
// _contacts and _walls files per snapshot, as the .pvd's three parts.
std::vector<std::string> WriteVtkSeries(const std::vector<v1::Snapshot>& snapshots,
                                        const std::string& pvd_path);
// `path` (one frame per snapshot) and its _contacts file (dump local).
std::vector<std::string> WriteLammps(const std::vector<v1::Snapshot>& snapshots,
                                     const std::string& path);

}  // namespace gyrocomp::snapshot_files
