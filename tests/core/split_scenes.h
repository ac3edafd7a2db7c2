// Scenes that the tests run on one rank and on several: in this process
// (domain_test.cc) and under mpirun (tests/mpi); Tiny() is the gyratory
// tests' own run (gyratory_scene_test.cc).
#pragma once

#include <memory>
#include <string>

#include "gyrocomp/core/byte_stream.h"
#include "gyrocomp/core/gyratory_scene.h"
#include "gyrocomp/core/random.h"
#include "gyrocomp/core/simulation.h"

namespace gyrocomp::core::testing {

struct Column {
  bool wet = false;
  int steps = 1500;
  double lid_pressure = 2e4;  // Pa on the servo lid
  Vec3 drift;                 // added to every velocity (carries pairs across the cuts)
  int threads = 1;            // per rank; the team runs for any list length
};

// A tall column of spheres in a box on a jittered lattice, falling onto a
// frictional floor under a servo lid: many layers of cells, rebuilds,
// particles crossing the cuts, walls on every rank.
inline std::unique_ptr<Simulation> MakeColumn(const Column& c, Communicator* comm) {
  Material m{"m", 5e7, 0.25, 2650.0, 0.4, 0.6};
  EngineConfig config;
  config.time_step = 2e-6;
  config.gravity = {0, 0, -9.81};
  config.communicator = comm;
  config.threads = c.threads;
  config.min_pairs_per_thread = 0;
  if (c.wet) {
    config.lubrication.viscosity = 0.1;
    config.lubrication.cutoff_min = 1e-5;
    config.lubrication.cutoff_max = 1e-3;
  }
  auto sim = std::make_unique<Simulation>(std::vector<Material>{m}, config);
  Random random(7);
  const double r = 1e-3, spacing = 2.2e-3;
  const int nx = 6, ny = 6, nz = 28;
  std::int64_t id = 0;
  for (int k = 0; k < nz; ++k) {
    for (int j = 0; j < ny; ++j) {
      for (int i = 0; i < nx; ++i) {
        const Vec3 x{(i + 0.5) * spacing + 1e-4 * random.Uniform(-1, 1),
                     (j + 0.5) * spacing + 1e-4 * random.Uniform(-1, 1),
                     (k + 0.5) * spacing + 1e-4 * random.Uniform(-1, 1)};
        const Vec3 v{0.05 * random.Uniform(-1, 1), 0.05 * random.Uniform(-1, 1),
                     0.05 * random.Uniform(-1, 1)};
        sim->AddParticle(id++, r * (0.9 + 0.2 * random.Uniform(0, 1)), 0, x, v + c.drift);
      }
    }
  }
  const double L = nx * spacing;
  sim->AddWall(MakePlane({0, 0, 0}, {0, 0, 1}, 0, 0.4));
  sim->AddWall(MakePlane({0, 0, 0}, {1, 0, 0}, 0, 0.4));
  sim->AddWall(MakePlane({L, 0, 0}, {-1, 0, 0}, 0, 0.4));
  sim->AddWall(MakePlane({0, 0, 0}, {0, 1, 0}, 0, 0.4));
  sim->AddWall(MakePlane({0, L, 0}, {0, -1, 0}, 0, 0.4));
  Wall lid = MakePlane({0, 0, nz * spacing + 1e-3}, {0, 0, -1}, 0, 0.4);
  ServoControl servo;
  servo.target_pressure = c.lid_pressure;
  servo.area = L * L;
  servo.mass = 0.01;
  lid.servo = servo;
  sim->AddWall(lid);
  sim->Initialize();
  return sim;
}

// The engine's state without the bytes of its settings' structs, which
// are written whole, padding and all (the padding is not the state's).
inline std::string StateOf(const Simulation& sim) {
  ByteWriter out;
  sim.SaveState(out);
  std::string state = out.Take();
  const std::size_t settings = 4 * sizeof(double);
  state.erase(settings, sizeof(GuardConfig) + sizeof(LubricationParams));
  return state;
}

// The gyratory protocol's tiny run (gyratory_scene_test.cc's): 200
// spheres, 0.06 s.
inline GyratorySpec Tiny() {
  GyratorySpec s;
  s.particle_count = 200;
  s.mold_diameter = 16e-3;
  s.stiffness_scale = 0.005;
  s.pressure = 1e4;
  s.gyration_speed = 100.0 / 60.0;
  s.tilt = 1.25 * kDegree;
  s.duration = 0.06;
  s.sample_interval = 0.002;
  s.settle_energy_ratio = 1e-4;
  s.load_time = 0.005;
  s.histogram_times = {0.03};
  return s;
}

}  // namespace gyrocomp::core::testing
