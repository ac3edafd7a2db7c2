// The default job: the letter's baseline gyratory compaction (docs/physics.md
// sections 4-7) at a size that runs in minutes on a laptop. `gyrocomp-sim
// --default` runs it; docs/examples/default.json is the same spec as JSON
// (tests/server/default_job_test.cc keeps the two equal).
#pragma once

#include "gyrocomp/v1/spec.pb.h"

namespace gyrocomp::server {

// Every value of the default job is set here and only here.
v1::JobSpec DefaultJobSpec();

}  // namespace gyrocomp::server
