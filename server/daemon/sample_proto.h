// A stage IV sample in both forms. The store keeps samples as serialized
// v1::CompactionSample; the runner makes them from core's struct, and
// progress (fraction done) is computed from core's struct again.
#pragma once

#include "gyrocomp/core/gyratory_scene.h"
#include "gyrocomp/v1/result.pb.h"

namespace gyrocomp::server::daemon {

v1::CompactionSample SampleToProto(const core::CompactionSample& sample);
core::CompactionSample SampleFromProto(const v1::CompactionSample& sample);

}  // namespace gyrocomp::server::daemon
