// Validation of specs before anything runs: every violation at once, each
// naming the field (as in the JSON spec), the value and the allowed range.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "gyrocomp/core/free_scene.h"
#include "gyrocomp/core/gyratory_scene.h"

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

// How the caller's spec names and scales a field whose unit is not SI there
// (e.g. "tilt" shown as "tilt_deg" = tilt x 180 / pi), so that messages
// speak the caller's language. Keys are core field names after the prefix
// ("tilt", "lubrication.viscosity").
struct FieldDisplay {
  std::string name;   // e.g. "tilt_deg"
  double scale = 1;   // shown value = SI value x scale
  std::string unit;   // e.g. "deg"
};
using FieldDisplays = std::map<std::string, FieldDisplay>;

std::vector<Violation> ValidateGyratory(const GyratorySpec& spec,
                                       const std::string& prefix = "gyratory",
                                       const FieldDisplays& display = {});

// One message listing all violations, one per line.
std::string FormatViolations(const std::vector<Violation>& violations);

// A value as the messages show it: six significant digits.
std::string ViolationNumber(double value);

}  // namespace gyrocomp::core
