// Random insertion of spheres without overlap (random sequential addition)
// in a box or a vertical cylinder, reproducible for a seed.
#pragma once

#include <string>
#include <vector>

#include "gyrocomp/core/random.h"
#include "gyrocomp/core/vec3.h"

namespace gyrocomp::core {

struct InsertionRegion {
  enum class Kind { kBox, kCylinder } kind = Kind::kBox;
  Vec3 min;              // box corner (kBox)
  Vec3 max;              // box corner (kBox)
  Vec3 base_center;      // centre of the bottom disc (kCylinder), axis +z
  double radius = 0.0;   // kCylinder
  double height = 0.0;   // kCylinder
};

struct InsertedSphere {
  Vec3 position;
  double radius = 0.0;
};

struct InsertionResult {
  std::vector<InsertedSphere> spheres;
  bool complete = false;  // all requested spheres placed
  std::string message;    // why not, when incomplete
};

// Places `count` spheres with radii uniform in [radius_min, radius_max] wholly
// inside the region, none overlapping each other or `existing`. Gives up
// after max_attempts_per_sphere failed draws for one sphere.
InsertionResult InsertRandomSpheres(int count, double radius_min, double radius_max,
                                    const InsertionRegion& region, Random& rng,
                                    const std::vector<InsertedSphere>& existing = {},
                                    int max_attempts_per_sphere = 10000);

// The same with the radii given, placed in their order (a polydisperse fill
// places its largest spheres first, while there is room for them).
InsertionResult InsertRandomSpheres(const std::vector<double>& radii, const InsertionRegion& region,
                                    Random& rng, const std::vector<InsertedSphere>& existing = {},
                                    int max_attempts_per_sphere = 10000);

}  // namespace gyrocomp::core
