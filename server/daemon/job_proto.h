// The store's plain records as API messages, and the state enum both ways.
#pragma once

#include <cstdint>
#include <optional>

#include "gyrocomp/v1/service.pb.h"
#include "store/job_store.h"

namespace gyrocomp::server::daemon {

v1::Job::State StateToProto(store::JobState state);
// STATE_UNSPECIFIED (and unknown values) -> nullopt: no filter.
std::optional<store::JobState> StateFromProto(v1::Job::State state);

// Progress is the job row's: its copy of the last sample and the fraction
// done computed when the sample was taken (progress_tracker.h).
// BASIC leaves out the spec's lists and names (BasicSpec).
v1::Job JobToProto(const store::Job& job, v1::JobView view = v1::JOB_VIEW_FULL);

// The spec less what makes it large: a free scene's materials, particles,
// walls and trajectory ids, a gyratory scene's histogram times, material
// names. What is left is a few hundred bytes.
v1::JobSpec BasicSpec(const v1::JobSpec& spec);

// The particles a spec runs with (a gyratory count from its fill height).
int ParticleCount(const v1::JobSpec& spec);

v1::Sweep SweepToProto(const store::Sweep& sweep);

void SetTimestamp(std::int64_t unix_ms, google::protobuf::Timestamp* out);

}  // namespace gyrocomp::server::daemon
