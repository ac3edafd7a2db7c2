// Stability guards (docs/physics.md section 8): checked every few hundred steps;
// a tripped guard stops the run with a precise reason.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "gyrocomp/core/vec3.h"

namespace gyrocomp::core {

struct GuardConfig {
  int check_interval = 200;        // steps between checks
  double max_overlap_ratio = 0.05; // largest overlap / R of the smaller sphere
  bool domain_check = false;       // particles must stay inside [domain_min, domain_max]
  Vec3 domain_min;
  Vec3 domain_max;
  // Total energy (kinetic + gravitational + elastic) may not grow by more than
  // this fraction of the starting energy scale in a scene with no drive.
  double energy_growth_fraction = 0.5;
  // Absolute cap on kinetic energy for driven scenes, J (0: off).
  double kinetic_energy_limit = 0.0;
};

struct GuardTrip {
  std::string guard;     // "non_finite", "overlap", "particle_lost", "energy_growth", "kinetic_energy"
  std::int64_t step = 0;
  double time = 0.0;
  double value = 0.0;    // the offending value
  double limit = 0.0;    // the limit it broke
  std::int64_t particle = -1;  // stable id, where one particle is to blame
  std::string message;   // one line for a person
};

}  // namespace gyrocomp::core
