#include "daemon/progress_tracker.h"

#include <spdlog/spdlog.h>

#include <utility>
#include <vector>

#include "daemon/sample_proto.h"
#include "gyratory_output.h"
#include "gyrocomp/v1/result.pb.h"
#include "spec_conversion.h"

namespace gyrocomp::server::daemon {

namespace {

// Samples per store read while filling in.
constexpr std::int64_t kFillBatch = 1024;

}  // namespace

ProgressTracker::ProgressTracker(const v1::JobSpec& spec,
                                 std::optional<double> initial_solid_fraction)
    : initial_solid_fraction_(initial_solid_fraction.value_or(0.0)) {
  if (spec.has_gyratory()) spec_ = FromProto(spec.gyratory());
}

store::Sample ProgressTracker::Track(std::int64_t index, std::string sample) {
  store::Sample out{std::move(sample), 0.0};
  if (!spec_) return out;
  v1::CompactionSample parsed;
  if (!parsed.ParseFromString(out.data)) return out;
  // Sample 0 is phi at t = 0; a resent batch that holds it sets the same value.
  if (index == 0) initial_solid_fraction_ = parsed.solid_fraction();
  out.fraction_done = FractionDone(*spec_, SampleFromProto(parsed), initial_solid_fraction_);
  return out;
}

ProgressTracker TrackerForRun(store::JobStore& store, const std::string& job_id,
                              const v1::JobSpec& spec, std::int64_t first_index) {
  std::optional<double> initial;
  if (first_index > 0 && spec.has_gyratory()) {
    v1::CompactionSample first;
    const std::vector<store::Bytes> stored = store.ReadSamples(job_id, 0, 1);
    if (!stored.empty() && first.ParseFromString(stored[0])) initial = first.solid_fraction();
  }
  return ProgressTracker(spec, initial);
}

int FillUnknownProgress(store::JobStore& store) {
  int filled = 0;
  for (const std::string& id : store.JobsWithUnknownProgress()) {
    const std::optional<store::Job> job = store.GetJob(id);
    v1::JobSpec spec;
    if (!job || !spec.ParseFromString(job->spec)) {
      spdlog::warn("job {}: its spec is unreadable; its progress reads as 0", id);
      continue;
    }
    ProgressTracker tracker(spec, std::nullopt);
    for (std::int64_t from = 0; from < job->samples_count; from += kFillBatch) {
      std::vector<double> fraction_done;
      std::int64_t index = from;
      for (store::Bytes& bytes : store.ReadSamples(id, from, kFillBatch)) {
        fraction_done.push_back(tracker.Track(index++, std::move(bytes)).fraction_done.value());
      }
      store.FillProgress(id, from, fraction_done);
    }
    ++filled;
  }
  return filled;
}

}  // namespace gyrocomp::server::daemon
