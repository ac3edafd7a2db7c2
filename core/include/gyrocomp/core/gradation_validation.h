// Validation of a gyratory spec's gradation (gradation.h): each violation
// names the field as the caller's spec does (through FieldDisplays entries
// "gradation.cut", "gradation.sieves.size" and "mold_diameter"), with the
// value and the allowed range.
#pragma once

#include <string>
#include <vector>

#include "gyrocomp/core/gyratory_scene.h"
#include "gyrocomp/core/validation.h"

namespace gyrocomp::core {

// The sieves, the cut and the mold's fit around the top size; appends to
// `out`. `prefix` is the gyratory spec's (e.g. "gyratory").
void AppendGradationViolations(const GyratorySpec& spec, const std::string& prefix,
                               const FieldDisplays& display, std::vector<Violation>& out);

// The violations of the gradation alone (none: SimulatedSizes may run on it).
std::vector<Violation> ValidateGradation(const Gradation& gradation,
                                         const std::string& prefix = "gyratory.gradation",
                                         const FieldDisplays& display = {});

// Limits, for the messages and the docs.
inline constexpr std::size_t kMinSieves = 2;
inline constexpr std::size_t kMaxSieves = 40;
inline constexpr double kMaxSieveSize = 0.1;  // m (100 mm), as mean_diameter's bound
inline constexpr double kMoldOverTopSize = 4.0;
inline constexpr double kMaxGradedParticles = 2e6;  // as particle_count's bound

}  // namespace gyrocomp::core
