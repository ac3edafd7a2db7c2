// The API's side of the gyratory spec's scalar fields (GyratoryScene in
// spec.proto), one row each: the proto field, the unit it is written in,
// the factor to SI and the core field it sets. The rows drive FromProto for
// these fields, the names and units of validation's messages
// (GyratoryFieldDisplays) and the effective spec (EffectiveGyratory).
//
// What each fact's one home is: the proto names and units here (they are
// the API's); the allowed ranges in core's rules (gyrocomp/core/
// gyratory_fields.h), joined to these rows by the core name; the defaults
// in core::GyratorySpec's initializers and core's kDefault...D constants,
// read from there. Nested messages (material, guards) keep their own
// conversion in spec_conversion.cc.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <variant>

#include "gyrocomp/core/gyratory_scene.h"

namespace gyrocomp::server {

// Where a row's value lives in core's spec.
using CoreFieldRef = std::variant<double*, int*, std::uint64_t*, bool*, std::optional<double>*>;

// to_si of a field written in multiples of the mean particle diameter d.
inline constexpr double kPerMeanDiameter = 0.0;

struct GyratoryProtoField {
  const char* proto;  // the GyratoryScene field: "pressure_kpa"
  const char* core;   // the core field (its rule's name, if it has one): "pressure"
  const char* unit;   // as the API writes it: "kPa", "d", "" (a number or a flag)
  double to_si;       // SI = value x to_si; kPerMeanDiameter: x d (converted first)
  CoreFieldRef (*ref)(core::GyratorySpec&);
  // > 0: core's 0 means this many d (core's kDefault...D), which the
  // effective spec states.
  double zero_means_d = 0.0;
  // Converted as a pair, not one by one (the lubrication cut-offs: one set,
  // the other takes its default, since core checks the two together).
  bool pair = false;
};

// Every row, mean_diameter_mm before the fields that are multiples of it.
std::span<const GyratoryProtoField> GyratoryProtoFields();
// The row of that proto field, or nullptr.
const GyratoryProtoField* FindGyratoryProtoField(const char* proto);

}  // namespace gyrocomp::server
