// core's Snapshot as the API's message (gyrocomp.v1.Snapshot): what the
// daemon stores and serves and what gyrocomp-sim writes files from.
#pragma once

#include "gyrocomp/core/snapshot.h"
#include "gyrocomp/v1/snapshot.pb.h"

namespace gyrocomp::server {

// Single precision for the particle and contact arrays (snapshot.proto).
v1::Snapshot ToProto(const core::Snapshot& snapshot);

}  // namespace gyrocomp::server
