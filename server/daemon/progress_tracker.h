// Progress computed once per sample, by whatever takes a run's samples in:
// the local pool's reporter as the run takes them, RemoteJobs as a worker
// reports them. The spec is converted once, here. Readers of a job (GetJob,
// ListJobs, WatchJob) take the fraction done that the store and the
// EventHub keep with each sample: they read no other sample and convert no
// spec.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "gyrocomp/core/gyratory_scene.h"
#include "gyrocomp/v1/spec.pb.h"
#include "store/job_store.h"

namespace gyrocomp::server::daemon {

class ProgressTracker {
 public:
  // `initial_solid_fraction`: phi at the run's sample 0, where a
  // solid-fraction target counts from; nullopt: sample 0 is yet to come.
  ProgressTracker(const v1::JobSpec& spec, std::optional<double> initial_solid_fraction);

  // The sample at `index` (a serialized v1::CompactionSample) with its
  // fraction done (FractionDone in gyratory_output.h; 0 for a free scene).
  store::Sample Track(std::int64_t index, std::string sample);

 private:
  std::optional<core::GyratorySpec> spec_;  // nullopt: not a gyratory job
  double initial_solid_fraction_ = 0.0;
};

// The tracker for a run of `job` whose first sample has index
// `first_index`: a resumed run's sample 0 is read from the store, once.
ProgressTracker TrackerForRun(store::JobStore& store, const std::string& job_id,
                              const v1::JobSpec& spec, std::int64_t first_index);

// At daemon start: the fraction done of samples stored before schema
// version 5, computed as a run would have (JobStore::FillProgress).
// Returns the jobs filled in; a job whose spec is unreadable is left (it
// reads as 0 done) and logged.
int FillUnknownProgress(store::JobStore& store);

}  // namespace gyrocomp::server::daemon
