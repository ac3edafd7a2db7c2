// The end of a run in the store, the same for a job run by the local pool
// and one reported by a remote worker: the result first, then the final
// state (a crash between the two reruns the job).
#pragma once

#include <string>

#include "gyrocomp/v1/result.pb.h"
#include "store/job_store.h"

namespace gyrocomp::server::daemon {

// FAILED if `failure` is non-empty, else CANCELLED if `cancelled`, else
// SUCCEEDED. The job must be RUNNING (store::StoreError otherwise).
void RecordJobEnd(store::JobStore& store, const std::string& job_id, const v1::JobResult& result,
                  const std::string& failure, bool cancelled);

}  // namespace gyrocomp::server::daemon
