// Small free scenes shared by the determinism and guard tests.
#pragma once

#include "gyrocomp/core/free_scene.h"

namespace gyrocomp::core::testing {

// A random fill settling in a box under gravity onto a frictional floor,
// with a servo lid: exercises insertion, walls, servo, rebuilds, rotation.
inline FreeSceneSpec SettlingBox(std::uint64_t seed) {
  FreeSceneSpec s;
  s.materials = {Material{"soft", 1e8, 0.25, 2650.0, 0.3, 0.5}};
  RandomFillSpec fill;
  fill.count = 80;
  fill.radius_min = 0.8e-3;
  fill.radius_max = 1.2e-3;
  fill.box_min = {0, 0, 0};
  fill.box_max = {0.01, 0.01, 0.02};
  s.random_fill = fill;
  const double L = 0.01;
  for (const auto& [point, normal] : std::vector<std::pair<Vec3, Vec3>>{
           {{0, 0, 0}, {0, 0, 1}}, {{0, 0, 0}, {1, 0, 0}}, {{L, 0, 0}, {-1, 0, 0}},
           {{0, 0, 0}, {0, 1, 0}}, {{0, L, 0}, {0, -1, 0}}}) {
    PlaneSpec p;
    p.point = point;
    p.normal = normal;
    s.planes.push_back(p);
  }
  PlaneSpec lid;
  lid.point = {0, 0, 0.021};
  lid.normal = {0, 0, -1};
  lid.target_pressure = 500.0;
  lid.area = L * L;
  lid.mass = 0.01;
  s.planes.push_back(lid);
  s.gravity = {0, 0, -9.81};
  s.duration = 0.03;
  s.seed = seed;
  s.output.trajectory_particles = {0, 5, 40};
  s.output.trajectory_interval = 0.005;
  s.output.final_state = true;
  return s;
}

// Two spheres colliding head-on.
inline FreeSceneSpec TwoSpheres(double speed) {
  FreeSceneSpec s;
  s.materials = {Material{}};
  ParticleSpec a, b;
  a.radius = b.radius = 1e-3;
  a.position = {-1.05e-3, 0, 0};
  b.position = {1.05e-3, 0, 0};
  a.velocity = {speed, 0, 0};
  b.velocity = {-speed, 0, 0};
  s.particles = {a, b};
  s.duration = 3e-4;  // they meet after 0.1 mm / (2 speed)
  s.output.trajectory_particles = {0, 1};
  return s;
}

}  // namespace gyrocomp::core::testing
