// Validation of specs before anything runs: every violation at once, each
// naming the field (as in the JSON spec), the value and the allowed range.
#pragma once

#include <string>
#include <vector>

#include "gyrocomp/core/free_scene.h"

namespace gyrocomp::core {

struct Violation {
  std::string field;    // e.g. "free_scene.particles[2].radius"
  std::string value;    // the offending value, as text
  std::string allowed;  // e.g. "> 0 and <= 1", "one of ..."
  std::string ToString() const;
};

// Field paths are prefixed with `prefix` (e.g. "free_scene").
std::vector<Violation> ValidateFreeScene(const FreeSceneSpec& spec,
                                         const std::string& prefix = "free_scene");

// One message listing all violations, one per line.
std::string FormatViolations(const std::vector<Violation>& violations);

}  // namespace gyrocomp::core
