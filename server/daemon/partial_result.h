// GetResult for a job still running: what it has produced so far. Core's
// hooks report samples and finished stages but not gyration rows, so the
// runner stores the stage reports as they come (a partial result in the
// store, replaced by the final one), and the rows are derived here from the
// samples: one per completed gyration, from the first sample at or past it.
#pragma once

#include <string>

#include "gyrocomp/core/gyratory_scene.h"
#include "gyrocomp/v1/result.pb.h"
#include "store/job_store.h"

namespace gyrocomp::server::daemon {

// The runner's side: records a finished stage in the job's stored partial
// result. A stage that reports again (a rerun after a shutdown before stage
// IV starts over from "fill") replaces its earlier report and the later ones.
void RecordStage(store::JobStore& store, const std::string& job_id, const core::StageReport& stage);

// Whether a stored gyratory result is a partial one (RecordStage's), not a
// run's final result, which always has a status.
bool IsPartial(const v1::JobResult& result);

// Adds the stored samples and the gyration rows derived from them to a
// partial gyratory result (which may hold stage reports already).
void CompletePartial(store::JobStore& store, const store::Job& job, v1::GyratoryResult* partial);

}  // namespace gyrocomp::server::daemon
