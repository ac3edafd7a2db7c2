// A run's snapshot as the store keeps it: the serialized gyrocomp.v1.Snapshot
// and the columns it is listed and found by. The local pool makes it from
// core's snapshot, the daemon from a remote worker's report.
#pragma once

#include <string>

#include "gyrocomp/core/snapshot.h"
#include "gyrocomp/v1/snapshot.pb.h"
#include "store/records.h"

namespace gyrocomp::server::daemon {

store::SnapshotRecord SnapshotRecordOf(const v1::Snapshot& snapshot);
store::SnapshotRecord SnapshotRecordOf(const core::Snapshot& snapshot);

// A worker's report: the bytes must be a gyrocomp.v1.Snapshot (else
// INVALID_ARGUMENT naming the field).
store::SnapshotRecord SnapshotRecordFromReport(const std::string& bytes);

}  // namespace gyrocomp::server::daemon
