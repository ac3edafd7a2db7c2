#include "daemon/snapshot_record.h"

#include "daemon/service_error.h"
#include "snapshot_proto.h"

namespace gyrocomp::server::daemon {

store::SnapshotRecord SnapshotRecordOf(const v1::Snapshot& snapshot) {
  store::SnapshotRecord record;
  record.index = snapshot.index();
  record.stage = snapshot.stage();
  record.time = snapshot.time();
  record.scheduled_time = snapshot.scheduled_time();
  record.particles = snapshot.ids_size();
  record.contacts = snapshot.contact_first_size();
  snapshot.SerializeToString(&record.data);
  return record;
}

store::SnapshotRecord SnapshotRecordOf(const core::Snapshot& snapshot) {
  return SnapshotRecordOf(ToProto(snapshot));
}

store::SnapshotRecord SnapshotRecordFromReport(const std::string& bytes) {
  v1::Snapshot snapshot;
  if (!snapshot.ParseFromString(bytes) || snapshot.index() < 0) {
    throw InvalidArgumentError(
        {{"snapshot", std::to_string(bytes.size()) + " bytes", "a serialized gyrocomp.v1.Snapshot"}});
  }
  store::SnapshotRecord record = SnapshotRecordOf(snapshot);
  record.data = bytes;  // stored as sent
  return record;
}

}  // namespace gyrocomp::server::daemon
