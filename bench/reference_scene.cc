// gyrocomp-bench-scene: the whole-scene reference benchmark, the same scene
// the peer decks build (bench/peers/decks/lig_stiff.in for LIGGGHTS,
// lmp_time.in for LAMMPS): a dense, loaded bed of spheres read from a LAMMPS
// granular data file, in a 40 mm vertical cylinder (axis x = y = 0) on a flat
// bottom at z = 0, under a top plate at --plate-z that is either fixed (as in
// the LAMMPS deck) or under stress control at 100 kPa (as in the LIGGGHTS
// deck). Each repeat rebuilds the scene from the file, runs the warm-up
// untimed from rest and times --steps steps, as each peer run does.
//
// Output: lines starting with '#' describe the scene; then one line per
// repeat and one median line, each `key=value` tokens after a record name:
//   repeat index=1 n=5000 steps=5000 wall_s=... cpu_use=... ns_per_particle_step=... ...
//   median n=5000 steps=5000 repeats=3 ns_per_particle_step=... ...
// ns per particle-step = wall time of the timed steps / (N x steps).
//
// Exit codes: 0 ok, 1 error (bad data file, guard trip), 2 usage.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <memory>
#include <numbers>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <sys/resource.h>

#include "gyrocomp/core/communicator.h"
#include "gyrocomp/core/material.h"
#include "gyrocomp/core/observables.h"
#include "gyrocomp/core/simulation.h"
#include "gyrocomp/core/timestep.h"
#include "gyrocomp/core/walls.h"

namespace gyrocomp::bench {
namespace {

namespace core = gyrocomp::core;

// ---------------------------------------------------------------------------
// The LAMMPS data file (atom style granular / sphere):
//   id type diameter density x y z [ix iy iz]
// ---------------------------------------------------------------------------

struct BedParticle {
  std::int64_t id = 0;
  int type = 0;
  double diameter = 0.0;  // m
  double density = 0.0;   // kg/m^3
  core::Vec3 position;    // m
};

struct Bed {
  std::vector<BedParticle> particles;  // in file order
};

[[noreturn]] void DataError(const std::string& path, std::size_t line, const std::string& what) {
  std::ostringstream m;
  m << path;
  if (line > 0) m << ":" << line;
  m << ": " << what;
  throw std::runtime_error(m.str());
}

std::string StripComment(const std::string& line) {
  const auto hash = line.find('#');
  std::string s = hash == std::string::npos ? line : line.substr(0, hash);
  const auto first = s.find_first_not_of(" \t\r");
  if (first == std::string::npos) return {};
  const auto last = s.find_last_not_of(" \t\r");
  return s.substr(first, last - first + 1);
}

std::vector<std::string> Split(const std::string& s) {
  std::istringstream in(s);
  std::vector<std::string> out;
  for (std::string w; in >> w;) out.push_back(w);
  return out;
}

// Whole-token numeric parses: "1.5x" or "" are errors, not 1.5 or 0.
bool ParseDouble(const std::string& s, double& out) {
  try {
    std::size_t used = 0;
    out = std::stod(s, &used);
    return used == s.size() && std::isfinite(out);
  } catch (const std::exception&) {
    return false;
  }
}

bool ParseInt(const std::string& s, std::int64_t& out) {
  try {
    std::size_t used = 0;
    out = std::stoll(s, &used);
    return used == s.size();
  } catch (const std::exception&) {
    return false;
  }
}

// Section keywords of a LAMMPS data file that may follow the Atoms section.
bool IsSectionKeyword(const std::string& word) {
  static const std::set<std::string> kSections = {
      "Atoms",     "Velocities", "Masses",    "Ellipsoids", "Lines",    "Triangles",
      "Bodies",    "Bonds",      "Angles",    "Dihedrals",  "Impropers", "Pair",
      "PairIJ",    "Bond",       "Angle",     "Dihedral",   "Improper"};
  return kSections.count(word) > 0;
}

Bed ReadGranularData(const std::string& path) {
  std::ifstream in(path);
  if (!in) DataError(path, 0, "cannot open the data file");
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  if (lines.empty()) DataError(path, 0, "empty data file");

  // Header: line 1 is a title; then "N atoms", "K atom types", box bounds,
  // until the first section keyword.
  std::int64_t declared_atoms = -1;
  std::int64_t declared_types = -1;
  std::size_t k = 1;
  for (; k < lines.size(); ++k) {
    const std::vector<std::string> w = Split(StripComment(lines[k]));
    if (w.empty()) continue;
    if (IsSectionKeyword(w[0])) break;
    if (w.size() == 2 && w[1] == "atoms") {
      if (!ParseInt(w[0], declared_atoms) || declared_atoms <= 0) {
        DataError(path, k + 1, "bad atom count '" + w[0] + "'");
      }
    } else if (w.size() == 3 && w[1] == "atom" && w[2] == "types") {
      if (!ParseInt(w[0], declared_types) || declared_types <= 0) {
        DataError(path, k + 1, "bad atom type count '" + w[0] + "'");
      }
    }
    // Box bounds and other header keywords are not needed: the container is
    // the cylinder, not the box.
  }
  if (declared_atoms < 0) DataError(path, 0, "no 'N atoms' line in the header");
  if (k >= lines.size()) DataError(path, 0, "no Atoms section");

  Bed bed;
  std::set<std::int64_t> ids;
  bool seen_atoms = false;
  while (k < lines.size()) {
    const std::vector<std::string> header = Split(StripComment(lines[k]));
    if (header.empty()) {
      ++k;
      continue;
    }
    if (!IsSectionKeyword(header[0])) {
      DataError(path, k + 1, "expected a section keyword, found '" + header[0] + "'");
    }
    const bool atoms = header[0] == "Atoms";
    if (atoms && seen_atoms) DataError(path, k + 1, "a second Atoms section");
    seen_atoms |= atoms;
    ++k;
    // A section's body runs until the next section keyword (or the end).
    for (; k < lines.size(); ++k) {
      const std::vector<std::string> w = Split(StripComment(lines[k]));
      if (w.empty()) continue;
      if (IsSectionKeyword(w[0])) break;
      if (!atoms) continue;  // e.g. Velocities: the bed starts from rest anyway
      if (w.size() != 7 && w.size() != 10) {
        DataError(path, k + 1,
                  "expected 'id type diameter density x y z [ix iy iz]' (7 or 10 columns), found " +
                      std::to_string(w.size()) + " columns");
      }
      BedParticle p;
      std::int64_t type = 0;
      double v[5];
      if (!ParseInt(w[0], p.id) || p.id <= 0) DataError(path, k + 1, "bad atom id '" + w[0] + "'");
      if (!ParseInt(w[1], type) || type < 1 || (declared_types > 0 && type > declared_types)) {
        DataError(path, k + 1, "bad atom type '" + w[1] + "'");
      }
      for (int c = 0; c < 5; ++c) {
        if (!ParseDouble(w[static_cast<std::size_t>(c + 2)], v[c])) {
          DataError(path, k + 1, "not a finite number: '" + w[static_cast<std::size_t>(c + 2)] + "'");
        }
      }
      for (std::size_t c = 7; c < w.size(); ++c) {
        std::int64_t image = 0;
        if (!ParseInt(w[c], image)) DataError(path, k + 1, "bad image flag '" + w[c] + "'");
      }
      p.type = static_cast<int>(type);
      p.diameter = v[0];
      p.density = v[1];
      p.position = {v[2], v[3], v[4]};
      if (!(p.diameter > 0.0)) DataError(path, k + 1, "diameter must be > 0 (point particles are not supported)");
      if (!(p.density > 0.0)) DataError(path, k + 1, "density must be > 0");
      if (!ids.insert(p.id).second) DataError(path, k + 1, "duplicate atom id " + w[0]);
      bed.particles.push_back(p);
    }
  }
  if (!seen_atoms) DataError(path, 0, "no Atoms section");
  if (static_cast<std::int64_t>(bed.particles.size()) != declared_atoms) {
    DataError(path, 0,
              "the header declares " + std::to_string(declared_atoms) + " atoms, the Atoms section has " +
                  std::to_string(bed.particles.size()));
  }
  return bed;
}

// ---------------------------------------------------------------------------
// The scene
// ---------------------------------------------------------------------------

// Every tunable of the benchmark, with its default (those of the peer decks).
struct SceneOptions {
  std::string data_path;
  double plate_z = 0.0;            // m, top plate height (data/dense_N.plate)
  int warmup_steps = 1000;         // untimed, from rest (the decks' neq)
  int steps = 5000;                // timed (run_timing.sh: 20000 at N=1000, 5000 at N=5000)
  int repeats = 3;
  double time_step = 1e-7;         // s (timestep 1.0e-7)
  double skin = 2e-4;              // m (neighbor 0.0002 bin); 0: the engine's default
  bool servo = false;              // stress-controlled plate (LIGGGHTS) vs fixed (LAMMPS)
  double pressure = 1e5;           // Pa, servo target (F = 1e5 pi 0.02^2 = 125.66 N)
  double plate_mass = 0.0;         // kg; 0: the total particle mass (the deck states none)
  double servo_damping_ratio = 0.5;
  // Gyration (implies --servo): the mold gyrates at gyrate_speed_rpm about
  // the bed's mid-height, its tilt ramping from 0 at the rate of the
  // gyratory scene (tilt_deg over tilt_time_s) from the start of the warm-up.
  bool gyrate = false;
  double gyrate_tilt_deg = 0.25;
  double gyrate_speed_rpm = 30.0;
  double gyrate_tilt_time_s = 0.02;
  // The bed stacked this many times along z (each copy on the one below,
  // the plate on top): larger N from the same packing, for the N scan.
  int stack = 1;
  // The ranks under mpirun (docs/parallel.md); null: this process alone.
  core::Communicator* ranks = nullptr;
  int threads = 1;
  long long min_pairs_per_thread = -1;  // -1: the engine's default
  bool scalar_kernel = false;  // the scalar pair loop instead of the vector one
  int lanes = 0;               // the vector loop's lanes: 0 widest, 4 AVX2, 8 AVX-512
  double viscosity = 0.0;  // Pa s; > 0: lubrication with cut-offs 1 and 0.1 mean diameters
  bool lubrication_single = false;  // the pair lubrication law in float (a knob)
  // Geometry of the decks: zcylinder 0.020 0. 0. and zplane 0.0.
  double mold_radius = 0.020;  // m
  // Material of the decks, particles and walls alike.
  double youngs_modulus = 30e9;  // Pa
  double poisson_ratio = 0.2;
  double restitution = 0.5;
  double friction = 0.2;
  double rolling_friction = 0.0;  // mu_r (0: no rolling resistance)
  double gravity = 9.81;  // m/s^2, along -z
};

constexpr std::size_t kCylinderWall = 0;
constexpr std::size_t kBottomWall = 1;
constexpr std::size_t kPlateWall = 2;

double MoldArea(const SceneOptions& o) { return std::numbers::pi * o.mold_radius * o.mold_radius; }

// One material per distinct density in the file (all else equal).
std::vector<core::Material> MaterialsFor(const Bed& bed, const SceneOptions& o,
                                         std::map<double, int>& material_of_density) {
  std::vector<core::Material> materials;
  for (const BedParticle& p : bed.particles) {
    if (material_of_density.count(p.density)) continue;
    core::Material m;
    m.name = "bed_" + std::to_string(materials.size());
    m.youngs_modulus = o.youngs_modulus;
    m.poisson_ratio = o.poisson_ratio;
    m.density = p.density;
    m.friction = o.friction;
    m.rolling_friction = o.rolling_friction;
    m.restitution = o.restitution;
    material_of_density[p.density] = static_cast<int>(materials.size());
    materials.push_back(m);
    if (materials.size() > 64) {
      throw std::runtime_error(o.data_path + ": more than 64 distinct densities; not a bed of one material");
    }
  }
  return materials;
}

double TotalMass(const Bed& bed) {
  double mass = 0.0;
  for (const BedParticle& p : bed.particles) {
    mass += p.density * std::numbers::pi / 6.0 * p.diameter * p.diameter * p.diameter;
  }
  return mass;
}

double PlateMass(const Bed& bed, const SceneOptions& o) {
  return o.plate_mass > 0.0 ? o.plate_mass : TotalMass(bed);
}

std::unique_ptr<core::Simulation> BuildScene(const Bed& bed, const SceneOptions& o) {
  std::map<double, int> material_of_density;
  std::vector<core::Material> materials = MaterialsFor(bed, o, material_of_density);
  core::EngineConfig config;
  config.time_step = o.time_step;
  config.gravity = {0.0, 0.0, -o.gravity};
  config.skin = o.skin;
  config.threads = o.threads;
  config.communicator = o.ranks;
  if (o.min_pairs_per_thread >= 0) {
    config.min_pairs_per_thread = static_cast<std::size_t>(o.min_pairs_per_thread);
  }
  config.vector_kernel = !o.scalar_kernel;
  config.vector_lanes = o.lanes;
  if (o.viscosity > 0.0) {
    // The reference bed's mean diameter is 2 mm.
    config.lubrication = {o.viscosity, 2e-3, 2e-4, false, o.lubrication_single};
  }
  auto sim = std::make_unique<core::Simulation>(std::move(materials), config);
  for (const BedParticle& p : bed.particles) {
    sim->AddParticle(p.id, 0.5 * p.diameter, material_of_density.at(p.density), p.position);
  }
  // Walls take material 0: same E and nu as every bed material.
  core::Wall mold = core::MakeCylinder({0.0, 0.0, 0.5 * o.plate_z}, {0.0, 0.0, 1.0}, o.mold_radius, 0,
                                       o.friction);
  if (o.gyrate) {
    const double tilt = o.gyrate_tilt_deg * std::numbers::pi / 180.0;
    core::Gyration g;
    g.tilt = tilt;
    g.speed = o.gyrate_speed_rpm / 60.0;
    g.tilt_rate = tilt / o.gyrate_tilt_time_s;
    mold.gyration = g;
  }
  sim->AddWall(mold);
  sim->AddWall(core::MakePlane({0.0, 0.0, 0.0}, {0.0, 0.0, 1.0}, 0, o.friction));
  core::Wall plate = core::MakePlane({0.0, 0.0, o.plate_z}, {0.0, 0.0, -1.0}, 0, o.friction);
  if (o.servo || o.gyrate) {
    plate.servo = core::ServoControl{o.pressure, MoldArea(o), PlateMass(bed, o), o.servo_damping_ratio};
  }
  sim->AddWall(plate);
  sim->Initialize();
  return sim;
}

// The bed must sit inside the container; a slight overlap with a wall is the
// load, a centre outside it is a wrong geometry (or a wrong --plate-z).
struct GeometryCheck {
  double max_overlap_ratio[3] = {0.0, 0.0, 0.0};  // per wall, overlap / R
  int contacts[3] = {0, 0, 0};
  double bed_top = 0.0;  // max(z + r), m
  double min_radius = std::numeric_limits<double>::max();
  double max_radius = 0.0;
};

GeometryCheck CheckGeometry(const Bed& bed, const SceneOptions& o) {
  GeometryCheck g;
  for (const BedParticle& p : bed.particles) {
    const double r = 0.5 * p.diameter;
    g.min_radius = std::min(g.min_radius, r);
    g.max_radius = std::max(g.max_radius, r);
    g.bed_top = std::max(g.bed_top, p.position.z + r);
    const double rho = std::hypot(p.position.x, p.position.y);
    const double overlap[3] = {rho + r - o.mold_radius, r - p.position.z,
                               p.position.z + r - o.plate_z};
    const bool outside = rho > o.mold_radius || p.position.z < 0.0 || p.position.z > o.plate_z;
    if (outside) {
      std::ostringstream m;
      m << o.data_path << ": particle " << p.id << " at (" << p.position.x << ", " << p.position.y
        << ", " << p.position.z << ") has its centre outside the container (cylinder R = "
        << o.mold_radius << " m about x = y = 0, bottom z = 0, plate z = " << o.plate_z << ")";
      throw std::runtime_error(m.str());
    }
    for (int w = 0; w < 3; ++w) {
      if (overlap[w] > 0.0) {
        ++g.contacts[w];
        g.max_overlap_ratio[w] = std::max(g.max_overlap_ratio[w], overlap[w] / r);
      }
    }
  }
  return g;
}

struct RepeatResult {
  double wall_seconds = 0.0;
  double cpu_seconds = 0.0;  // process CPU time of the timed steps (< wall: descheduled)
  std::int64_t steps = 0;
  double ns_per_particle_step = 0.0;
  std::uint64_t neighbor_builds = 0;  // during the timed steps
  std::uint64_t warmup_neighbor_builds = 0;
  core::ContactSummary contacts;      // after the timed steps
  int wall_contacts[3] = {0, 0, 0};
  double plate_z = 0.0;
  double plate_load = 0.0;  // N, normal load of the particles on the plate
  // Each thread's share of the pair work in the timed steps ("-" on one
  // thread): the threads claim blocks as they go, so this shows how fast
  // each one's core ran.
  std::string member_work = "-";
  // Split over ranks: the ghosts over the particles, the largest rank's
  // exchange times per timed step, us, in all and as ghosts/agree/sums/
  // rebuilds (waits for the other ranks included), and each rank's force
  // pass per step ("ranks=1" alone: one rank).
  std::string split = "ranks=1";
  // Each thread's waits per timed step, us, at the barriers + between or at
  // the end of the team's runs (thread_team.h's TeamWaits; "-" on one thread).
  std::string waits = "-";
};

// The members' waits between two snapshots, per step, as "b+r/b+r" in us.
std::string WaitsPerStep(const std::vector<core::TeamWaits>& before,
                         const std::vector<core::TeamWaits>& after, std::int64_t steps) {
  if (after.empty() || before.size() != after.size() || steps <= 0) return "-";
  std::string out;
  for (std::size_t m = 0; m < after.size(); ++m) {
    const double per_step = 1e-3 / static_cast<double>(steps);
    char member[48];
    std::snprintf(member, sizeof member, "%s%.2f+%.2f", m > 0 ? "/" : "",
                  per_step * static_cast<double>(after[m].barrier_ns - before[m].barrier_ns),
                  per_step * static_cast<double>(after[m].run_ns - before[m].run_ns));
    out += member;
  }
  return out;
}

// Runs `steps` steps through RunUntil (guards on); a trip is an error.
std::int64_t RunSteps(core::Simulation& sim, int steps, const char* phase) {
  const std::int64_t before = sim.step_count();
  const double end = sim.time() + static_cast<double>(steps) * sim.time_step();
  if (auto trip = sim.RunUntil(end)) {
    throw std::runtime_error(std::string(phase) + ": " + trip->message);
  }
  const std::int64_t done = sim.step_count() - before;
  if (done != steps) {
    throw std::runtime_error(std::string(phase) + ": ran " + std::to_string(done) + " steps, asked for " +
                             std::to_string(steps));
  }
  return done;
}

// The split run's ghost fraction and each kind of exchange's time per step,
// the largest over the ranks (collective).
std::string SplitPerStep(core::Communicator& ranks, const core::SplitStatistics& before,
                         const core::Simulation& sim, std::int64_t steps) {
  const core::SplitStatistics now = sim.split_statistics();
  const double per_step = 1e6 / static_cast<double>(std::max<std::int64_t>(steps, 1));
  double mine[6] = {static_cast<double>(now.ghosts),
                    (now.ghost_seconds - before.ghost_seconds) * per_step,
                    (now.agree_seconds - before.agree_seconds) * per_step,
                    (now.sums_seconds - before.sums_seconds) * per_step,
                    (now.rebuild_seconds - before.rebuild_seconds) * per_step,
                    (now.force_seconds - before.force_seconds) * per_step};
  double ghosts = 0.0, worst[4] = {0, 0, 0, 0};
  std::string force;
  for (const std::string& part : ranks.AllGather(std::string(reinterpret_cast<const char*>(mine), sizeof mine))) {
    double theirs[6];
    std::memcpy(theirs, part.data(), sizeof theirs);
    ghosts += theirs[0];
    for (int k = 0; k < 4; ++k) worst[k] = std::max(worst[k], theirs[k + 1]);
    char one[32];
    std::snprintf(one, sizeof one, "%s%.1f", force.empty() ? "" : "/", theirs[5]);
    force += one;
  }
  char out[256];
  std::snprintf(out, sizeof out,
                "ranks=%d ghost_fraction=%.3f comm_us_per_step=%.1f "
                "exchange_us_per_step=%.1f/%.1f/%.1f/%.1f force_us_per_step=%s",
                ranks.size(), ghosts / static_cast<double>(sim.Whole().particles().size()),
                worst[0] + worst[1] + worst[2] + worst[3], worst[0], worst[1], worst[2], worst[3],
                force.c_str());
  return out;
}

RepeatResult RunRepeat(const Bed& bed, const SceneOptions& o) {
  std::unique_ptr<core::Simulation> sim = BuildScene(bed, o);
  RepeatResult r;
  const std::uint64_t builds0 = sim->neighbor_list().build_count();
  if (o.warmup_steps > 0) RunSteps(*sim, o.warmup_steps, "warm-up");
  const std::uint64_t builds1 = sim->neighbor_list().build_count();
  const std::vector<double> work0 = sim->pair_work_by_member();
  const std::vector<core::TeamWaits> waits0 = sim->team_waits();
  const core::SplitStatistics split0 = sim->split_statistics();

  const std::clock_t cpu_start = std::clock();
  const auto start = std::chrono::steady_clock::now();
  r.steps = RunSteps(*sim, o.steps, "timed run");
  const auto stop = std::chrono::steady_clock::now();
  const std::clock_t cpu_stop = std::clock();
  r.waits = WaitsPerStep(waits0, sim->team_waits(), r.steps);
  if (o.ranks != nullptr && o.ranks->size() > 1) r.split = SplitPerStep(*o.ranks, split0, *sim, r.steps);

  r.wall_seconds = std::chrono::duration<double>(stop - start).count();
  r.cpu_seconds = static_cast<double>(cpu_stop - cpu_start) / CLOCKS_PER_SEC;
  const double n = static_cast<double>(sim->Whole().particles().size());
  r.ns_per_particle_step = 1e9 * r.wall_seconds / (n * static_cast<double>(r.steps));
  r.warmup_neighbor_builds = builds1 - builds0;
  r.neighbor_builds = sim->neighbor_list().build_count() - builds1;
  r.contacts = core::SummarizeContacts(sim->Whole());
  for (std::size_t w = 0; w < 3; ++w) r.wall_contacts[w] = sim->walls()[w].contacts;
  r.plate_z = sim->walls()[kPlateWall].point.z;
  r.plate_load = sim->walls()[kPlateWall].normal_load;
  const std::vector<double>& work1 = sim->pair_work_by_member();
  double total = 0.0;
  for (std::size_t m = 0; m < work1.size(); ++m)
    total += work1[m] - (m < work0.size() ? work0[m] : 0.0);
  if (total > 0.0) {
    r.member_work.clear();
    for (std::size_t m = 0; m < work1.size(); ++m) {
      const double done = work1[m] - (m < work0.size() ? work0[m] : 0.0);
      char share[16];
      std::snprintf(share, sizeof share, "%s%.2f", m > 0 ? "/" : "", done / total);
      r.member_work += share;
    }
  }
  return r;
}

// `copies` of the bed, copy k raised by k x height (its bottom layer rests
// where the plate held the copy below), with fresh ids.
Bed StackBed(const Bed& bed, int copies, double height) {
  Bed out;
  std::int64_t max_id = 0;
  for (const BedParticle& p : bed.particles) max_id = std::max(max_id, p.id);
  for (int k = 0; k < copies; ++k) {
    for (BedParticle p : bed.particles) {
      p.id += k * max_id;
      p.position.z += k * height;
      out.particles.push_back(p);
    }
  }
  return out;
}

// Peak resident memory of this process so far, MB.
double PeakResidentMegabytes() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024.0;  // ru_maxrss is in KiB on Linux
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

void PrintHeader(const Bed& bed, const SceneOptions& o, const GeometryCheck& g) {
  core::Material smallest;
  smallest.youngs_modulus = o.youngs_modulus;
  smallest.poisson_ratio = o.poisson_ratio;
  double min_density = std::numeric_limits<double>::max();
  for (const BedParticle& p : bed.particles) min_density = std::min(min_density, p.density);
  smallest.density = min_density;
  const double rayleigh = core::RayleighTime(g.min_radius, smallest);
  std::printf("# gyrocomp-bench-scene: %s, N = %zu, diameters %.4g..%.4g mm, bed top %.6g m\n",
              o.data_path.c_str(), bed.particles.size(), 2e3 * g.min_radius, 2e3 * g.max_radius,
              g.bed_top);
  std::printf("# material: E %.3g Pa, nu %.3g, e %.3g, mu %.3g (particles and walls), g %.3g m/s^2 down\n",
              o.youngs_modulus, o.poisson_ratio, o.restitution, o.friction, o.gravity);
  std::printf("# walls: cylinder R %.4g m about x = y = 0; bottom plane z = 0; top plate z = %.9g m, %s\n",
              o.mold_radius, o.plate_z, o.servo ? "servo" : "fixed");
  if (o.gyrate) {
    std::printf("# mold gyrating: %.3g rpm about z = %.6g m, tilt ramping to %.3g deg over %.3g s from t = 0\n",
                o.gyrate_speed_rpm, 0.5 * o.plate_z, o.gyrate_tilt_deg, o.gyrate_tilt_time_s);
  }
  if (o.stack > 1) std::printf("# bed stacked %d times along z\n", o.stack);
  if (o.servo) {
    std::printf("# servo: %.6g Pa x %.6g m^2 = %.5g N, plate mass %.6g kg (%s), damping ratio %.3g\n",
                o.pressure, MoldArea(o), o.pressure * MoldArea(o), PlateMass(bed, o),
                o.plate_mass > 0.0 ? "--plate-mass" : "total particle mass", o.servo_damping_ratio);
  }
  std::printf("# dt %.4g s = %.3f x Rayleigh time of the smallest sphere (%.4g s); skin %.4g m%s\n",
              o.time_step, o.time_step / rayleigh, rayleigh, o.skin > 0.0 ? o.skin : 0.2 * g.max_radius,
              o.skin > 0.0 ? "" : " (engine default)");
  std::printf("# initial wall contacts (cylinder/bottom/plate): %d/%d/%d, max overlap/R %.3g/%.3g/%.3g\n",
              g.contacts[0], g.contacts[1], g.contacts[2], g.max_overlap_ratio[0],
              g.max_overlap_ratio[1], g.max_overlap_ratio[2]);
  const bool vector = !o.scalar_kernel && gyrocomp::core::Simulation::VectorKernelAvailable();
  const int widest = gyrocomp::core::Simulation::WidestVectorLanes();
  const int lanes = o.lanes == 0 ? widest : std::min(o.lanes, widest);
  std::printf(
      "# warm-up %d steps untimed, then %d timed steps, %d repeat(s), %d thread(s)%s, %s pair "
      "loop\n",
      o.warmup_steps, o.steps, o.repeats, o.threads, o.viscosity > 0.0 ? (o.lubrication_single ? ", lubrication on (single precision)" : ", lubrication on") : "",
      !vector      ? "scalar"
      : lanes == 8 ? "AVX-512 (8 lanes)"
                   : "AVX2 (4 lanes)");
  std::fflush(stdout);
}

int Run(SceneOptions o) {
  Bed bed = ReadGranularData(o.data_path);
  if (o.stack > 1) {
    bed = StackBed(bed, o.stack, o.plate_z);
    o.plate_z *= o.stack;
  }
  o.servo = o.servo || o.gyrate;
  const GeometryCheck g = CheckGeometry(bed, o);
  PrintHeader(bed, o, g);
  std::vector<double> ns;
  std::vector<double> walls;
  for (int k = 1; k <= o.repeats; ++k) {
    const RepeatResult r = RunRepeat(bed, o);
    ns.push_back(r.ns_per_particle_step);
    walls.push_back(r.wall_seconds);
    std::printf(
        "repeat index=%d n=%zu steps=%lld wall_s=%.6f cpu_use=%.3f ns_per_particle_step=%.2f "
        "neighbor_builds=%llu warmup_neighbor_builds=%llu contacts_per_particle=%.4f "
        "particle_contacts=%lld wall_contacts=%d/%d/%d sliding=%lld max_overlap_ratio=%.4g "
        "plate_z=%.9g plate_load_n=%.6g member_work=%s waits_us_per_step=%s %s\n",
        k, bed.particles.size(), static_cast<long long>(r.steps), r.wall_seconds,
        r.cpu_seconds / r.wall_seconds, r.ns_per_particle_step,
        static_cast<unsigned long long>(r.neighbor_builds),
        static_cast<unsigned long long>(r.warmup_neighbor_builds), r.contacts.coordination,
        static_cast<long long>(r.contacts.particle_contacts), r.wall_contacts[kCylinderWall],
        r.wall_contacts[kBottomWall], r.wall_contacts[kPlateWall],
        static_cast<long long>(r.contacts.sliding_contacts), r.contacts.max_overlap_ratio,
        r.plate_z, r.plate_load, r.member_work.c_str(), r.waits.c_str(), r.split.c_str());
    std::fflush(stdout);
  }
  std::printf("median n=%zu steps=%d repeats=%d wall_s=%.6f ns_per_particle_step=%.2f "
              "min_ns_per_particle_step=%.2f peak_rss_mb=%.1f\n",
              bed.particles.size(), o.steps, o.repeats, Median(walls), Median(ns),
              *std::min_element(ns.begin(), ns.end()), PeakResidentMegabytes());
  return 0;
}

}  // namespace
}  // namespace gyrocomp::bench

#ifdef GYROCOMP_HAVE_MPI
#include "mpi_communicator.h"
#endif

int main(int argc, char** argv) {
  namespace bench = gyrocomp::bench;
  bench::SceneOptions o;
#ifdef GYROCOMP_HAVE_MPI
  // Under mpirun the ranks split the scene; rank 0 alone prints.
  std::unique_ptr<gyrocomp::mpi::MpiSession> session;
  std::unique_ptr<gyrocomp::mpi::MpiCommunicator> ranks;
  if (gyrocomp::mpi::MpiSession::Launched()) {
    session = std::make_unique<gyrocomp::mpi::MpiSession>(&argc, &argv);
    ranks = std::make_unique<gyrocomp::mpi::MpiCommunicator>();
    o.ranks = ranks.get();
    if (ranks->rank() != 0 && std::freopen("/dev/null", "w", stdout) == nullptr) return 1;
  }
#endif
  CLI::App app{"Times the reference scene (bench/peers) in gyrocomp: a dense bed in a 40 mm "
               "cylinder under a fixed or servo plate."};
  app.add_option("--data", o.data_path, "LAMMPS granular data file (id type diameter density x y z)")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--plate-z", o.plate_z, "Top plate height, m (data/dense_N.plate)")->required();
  app.add_option("--warmup", o.warmup_steps, "Untimed steps from rest")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app.add_option("--steps", o.steps, "Timed steps per repeat")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--repeats", o.repeats, "Repeats (each rebuilds the scene)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--dt", o.time_step, "Time step, s")->capture_default_str()->check(CLI::PositiveNumber);
  app.add_option("--skin", o.skin, "Neighbour-list skin, m (0: engine default, 0.1 x largest diameter)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app.add_flag("--servo", o.servo, "Top plate under stress control (as LIGGGHTS); default: fixed (as LAMMPS)");
  app.add_option("--pressure", o.pressure, "Servo target pressure, Pa")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--plate-mass", o.plate_mass, "Servo plate mass, kg (0: total particle mass)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app.add_option("--threads", o.threads, "Threads for the force pass")
      ->capture_default_str()
      ->check(CLI::Range(1, 64));
  app.add_option("--min-pairs-per-thread", o.min_pairs_per_thread,
                 "Neighbour-list entries per thread below which a step runs on one thread "
                 "(default: the engine's; 0: always the threads)")
      ->check(CLI::NonNegativeNumber);
  app.add_flag("--scalar-kernel", o.scalar_kernel,
               "The scalar pair loop (same bits) instead of the vector one, to measure its saving");
  app.add_option("--lanes", o.lanes,
                 "The vector pair loop's lanes (same bits): 0 the widest the CPU runs, 4 AVX2, "
                 "8 AVX-512 (4 where the CPU lacks it)")
      ->capture_default_str()
      ->check(CLI::IsMember({0, 4, 8}));
  app.add_flag("--lubrication-single", o.lubrication_single,
               "The pair lubrication law in single precision (lubrication_single.h; a knob)");
  app.add_option("--viscosity", o.viscosity, "Interstitial fluid viscosity, Pa s (0: dry)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app.add_option("--servo-damping", o.servo_damping_ratio, "Servo damping ratio")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app.add_option("--friction", o.friction, "Friction coefficient, particles and walls (0: frictionless)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app.add_option("--rolling-friction", o.rolling_friction,
                 "Rolling resistance coefficient mu_r, particles and walls (0: none; docs/physics.md 2b)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  app.add_flag("--gyrate", o.gyrate,
               "Gyrate the mold (implies --servo): tilt ramping to --tilt-deg, at --speed-rpm");
  app.add_option("--tilt-deg", o.gyrate_tilt_deg, "Gyration tilt, degrees")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 5.0));
  app.add_option("--speed-rpm", o.gyrate_speed_rpm, "Gyration speed, rpm")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1000.0));
  app.add_option("--stack", o.stack, "Stack the bed this many times along z (N x stack particles)")
      ->capture_default_str()
      ->check(CLI::Range(1, 100));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  if (!(o.plate_z > 0.0)) {
    std::cerr << "gyrocomp-bench-scene: --plate-z must be > 0 (the bottom is at z = 0)\n";
    return 2;
  }
  try {
    return bench::Run(o);
  } catch (const std::exception& e) {
    std::fflush(stdout);
    std::cerr << "gyrocomp-bench-scene: error: " << e.what() << "\n";
    return 1;
  }
}
