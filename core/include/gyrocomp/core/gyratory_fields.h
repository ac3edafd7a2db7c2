// The gyratory spec's scalar fields as data, one row each: the name
// validation reports, the SI unit, the allowed range and what 0 or unset
// means. ValidateGyratory checks every row; the server's proto table
// (server/gyratory_proto_fields.h) joins each row, by name, to the API's field,
// unit and factor; docs/spec.md's GyratoryScene table is checked against
// both (tests/server/spec_table_test.cc).
//
// Defaults are not in the rows: they are GyratorySpec's own initializers,
// read through `value` from a default-constructed spec, so each is written
// once. The table lives in core, free of any proto, because core validates
// specs that C++ builds directly (tests, benchmarks, the default job) as
// well as those converted from the API.
#pragma once

#include <span>

#include "gyrocomp/core/gyratory_scene.h"

namespace gyrocomp::core {

struct GyratoryFieldRule {
  const char* name;  // as in ValidateGyratory's messages: "pressure", "lubrication.viscosity"
  const char* unit;  // SI: "Pa", "m", "" (a number)
  double lo;         // allowed: lo <= v (lo < v when open_low) and v <= hi
  double hi;
  bool open_low;
  const char* note;  // what 0 or unset means, e.g. "0: dry"; "" for nothing
  double (*value)(const GyratorySpec&);
  // Optional: the row is checked only when `applies` holds, and bounds that
  // depend on other fields replace lo or hi.
  bool (*applies)(const GyratorySpec&) = nullptr;
  double (*lo_of)(const GyratorySpec&) = nullptr;
  double (*hi_of)(const GyratorySpec&) = nullptr;
};

// Every row, in the order ValidateGyratory reports them.
std::span<const GyratoryFieldRule> GyratoryFieldRules();
// The row of that name, or nullptr.
const GyratoryFieldRule* FindGyratoryFieldRule(const char* name);

}  // namespace gyrocomp::core
