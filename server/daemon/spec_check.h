// What a spec must pass before it is queued: core's validation (every
// violation, named as the JSON names it) and the daemon's size limits.
#pragma once

#include <vector>

#include "gyrocomp/v1/service.pb.h"

namespace gyrocomp::server::daemon {

struct SpecLimits {
  int max_particles = 20000;      // particles per job (gyratory count, or free scene total)
  double max_duration_s = 600.0;  // simulated seconds per job (stage IV or free scene)
};

// Throws InvalidArgumentError with every violation, or LimitError for a
// valid spec that exceeds `limits`.
void CheckJobSpec(const v1::JobSpec& spec, const SpecLimits& limits);

// The sweep's points: a copy of the base per combination, pressure
// outermost, then speed, then viscosity. Throws InvalidArgumentError if the
// base is not a gyratory scene; each point is then checked by CheckJobSpec.
std::vector<v1::JobSpec> SweepPoints(const v1::SweepSpec& sweep);

}  // namespace gyrocomp::server::daemon
