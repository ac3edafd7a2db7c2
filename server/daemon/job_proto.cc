#include "daemon/job_proto.h"

#include "gyrocomp/core/gyratory_scene.h"
#include "spec_conversion.h"

namespace gyrocomp::server::daemon {

v1::Job::State StateToProto(store::JobState state) {
  switch (state) {
    case store::JobState::kQueued:
      return v1::Job::QUEUED;
    case store::JobState::kRunning:
      return v1::Job::RUNNING;
    case store::JobState::kSucceeded:
      return v1::Job::SUCCEEDED;
    case store::JobState::kFailed:
      return v1::Job::FAILED;
    case store::JobState::kCancelled:
      break;
  }
  return v1::Job::CANCELLED;
}

std::optional<store::JobState> StateFromProto(v1::Job::State state) {
  switch (state) {
    case v1::Job::QUEUED:
      return store::JobState::kQueued;
    case v1::Job::RUNNING:
      return store::JobState::kRunning;
    case v1::Job::SUCCEEDED:
      return store::JobState::kSucceeded;
    case v1::Job::FAILED:
      return store::JobState::kFailed;
    case v1::Job::CANCELLED:
      return store::JobState::kCancelled;
    default:
      return std::nullopt;
  }
}

void SetTimestamp(std::int64_t unix_ms, google::protobuf::Timestamp* out) {
  out->set_seconds(unix_ms / 1000);
  out->set_nanos(static_cast<std::int32_t>((unix_ms % 1000) * 1000000));
}

v1::JobSpec BasicSpec(const v1::JobSpec& spec) {
  v1::JobSpec basic = spec;
  if (basic.has_free_scene()) {
    v1::FreeScene* f = basic.mutable_free_scene();
    f->clear_materials();
    f->clear_particles();
    f->clear_planes();
    f->clear_cylinders();
    f->mutable_output()->clear_trajectory_particles();
  }
  if (basic.has_gyratory()) {
    v1::GyratoryScene* g = basic.mutable_gyratory();
    g->clear_histogram_times();
    if (g->has_material()) g->mutable_material()->clear_name();
  }
  return basic;
}

int ParticleCount(const v1::JobSpec& spec) {
  if (spec.has_gyratory()) return core::GyratoryParticleCount(FromProto(spec.gyratory()));
  if (spec.has_free_scene()) {
    return spec.free_scene().particles_size() + spec.free_scene().random_fill().count();
  }
  return 0;
}

v1::Job JobToProto(const store::Job& job, v1::JobView view) {
  v1::Job out;
  out.set_id(job.id);
  out.set_request_id(job.request_id);
  if (job.sweep_id) out.set_sweep_id(*job.sweep_id);
  out.set_state(StateToProto(job.state));
  out.set_priority(job.priority);
  out.mutable_spec()->ParseFromString(job.spec);
  if (out.spec().has_gyratory()) {
    // One conversion serves the particle count and the effective spec.
    const core::GyratorySpec converted = FromProto(out.spec().gyratory());
    out.set_particle_count(core::GyratoryParticleCount(converted));
    *out.mutable_effective_spec()->mutable_gyratory() =
        EffectiveGyratory(out.spec().gyratory(), converted);
    out.mutable_effective_spec()->set_ranks(out.spec().has_ranks() ? out.spec().ranks() : 1);
  } else {
    out.set_particle_count(ParticleCount(out.spec()));
  }
  if (view == v1::JOB_VIEW_BASIC) {
    *out.mutable_spec() = BasicSpec(out.spec());
    *out.mutable_effective_spec() = BasicSpec(out.effective_spec());
  }
  out.set_failure_reason(job.failure_reason);
  out.set_cancel_requested(job.cancel_requested);
  SetTimestamp(job.created_ms, out.mutable_create_time());
  if (job.started_ms) SetTimestamp(*job.started_ms, out.mutable_start_time());
  if (job.finished_ms) SetTimestamp(*job.finished_ms, out.mutable_finish_time());

  // The store's copy of the last sample and the fraction done its runner
  // computed (progress_tracker.h): no sample read, no spec conversion.
  v1::JobProgress* progress = out.mutable_progress();
  progress->set_samples(job.samples_count);
  v1::CompactionSample last_sample;
  if (job.samples_count > 0 && last_sample.ParseFromString(job.last_sample)) {
    progress->set_last_sample_t(last_sample.t());
    progress->set_gyrations(last_sample.gyrations());
    progress->set_solid_fraction(last_sample.solid_fraction());
    progress->set_fraction_done(job.fraction_done.value_or(0.0));
  }
  if (job.state == store::JobState::kSucceeded) progress->set_fraction_done(1.0);
  return out;
}

v1::Sweep SweepToProto(const store::Sweep& sweep) {
  v1::Sweep out;
  out.set_id(sweep.id);
  out.set_request_id(sweep.request_id);
  out.mutable_spec()->ParseFromString(sweep.spec);
  SetTimestamp(sweep.created_ms, out.mutable_create_time());
  for (const std::string& id : sweep.job_ids) out.add_job_ids(id);
  v1::SweepCounts* counts = out.mutable_counts();
  counts->set_queued(sweep.counts.queued);
  counts->set_running(sweep.counts.running);
  counts->set_succeeded(sweep.counts.succeeded);
  counts->set_failed(sweep.counts.failed);
  counts->set_cancelled(sweep.counts.cancelled);
  out.set_done(sweep.finished());
  return out;
}

}  // namespace gyrocomp::server::daemon
