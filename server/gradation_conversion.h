// The gyratory spec's gradation at the edge (proto <-> core), kept apart
// from spec_conversion.cc's scalar fields: mm -> m, the derived length
// scale d, the checks only the message can make (which fields are set), and
// the fines' fractions in the result.
#pragma once

#include <vector>

#include "gyrocomp/core/gyratory_scene.h"
#include "gyrocomp/core/validation.h"
#include "gyrocomp/v1/result.pb.h"
#include "gyrocomp/v1/spec.pb.h"

namespace gyrocomp::server {

// With a gradation in `scene`: sets spec.gradation (in m) and, when the
// gradation is valid, mean_diameter to its Sauter mean d32 (the d that the
// `_d` fields multiply) and size_spread to 0 (unused). Call it before the
// fields in multiples of d are converted. Without one: leaves spec as is.
void GradationFromProto(const v1::GyratoryScene& scene, core::GyratorySpec& spec);

// How GyratoryScene names the gradation's lengths, for core's messages.
void AddGradationFieldDisplays(core::FieldDisplays& displays);

// What only the message can tell: a gradation together with
// mean_diameter_mm or size_spread (the gradation sets the sizes).
std::vector<core::Violation> GradationSceneViolations(const v1::GyratoryScene& scene);

// result.fines from the run (nothing without a gradation).
void FinesToProto(const core::GyratoryResult& result, v1::GyratoryResult* out);

}  // namespace gyrocomp::server
