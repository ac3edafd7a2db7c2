#include "daemon/remote_jobs.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <utility>

#include "daemon/job_end.h"
#include "daemon/partial_result.h"
#include "daemon/progress_tracker.h"
#include "daemon/snapshot_record.h"
#include "spec_conversion.h"

namespace gyrocomp::server::daemon {

namespace {

using SteadyClock = std::chrono::steady_clock;

std::string Describe(const v1::WorkerIdentity& worker) {
  std::string text = "worker " + worker.worker_id();
  if (!worker.slurm_job_id().empty()) text += " (Slurm job " + worker.slurm_job_id() + ")";
  return text;
}

}  // namespace

const char* const kOwnWorker = "gyrocompd's local pool";

RemoteJobs::RemoteJobs(store::JobStore& store, EventHub& hub, RemoteJobsOptions options)
    : store_(store), hub_(hub), options_(options) {}

RemoteJobs::~RemoteJobs() { Stop(); }

void RemoteJobs::Start() {
  reaper_ = std::thread([this] { ReapLoop(); });
}

void RemoteJobs::Stop() {
  stopping_ = true;
  wake_.notify_all();
  if (reaper_.joinable()) reaper_.join();
  // The workers' next calls will be refused: their jobs wait in the queue
  // for the next start, with their checkpoints.
  std::lock_guard lock(mutex_);
  std::vector<LeaseInfo> held;
  for (const auto& [id, lease] : leases_) held.push_back(lease);
  for (const LeaseInfo& lease : held) Requeue(lease, "gyrocompd stopped");
}

v1::LeaseJobResponse RemoteJobs::Lease(const v1::WorkerIdentity& worker,
                                       const std::string& granted_lease_id) {
  std::lock_guard lock(mutex_);
  if (!granted_lease_id.empty()) {
    const auto granted = granted_.find(granted_lease_id);
    if (granted == granted_.end() || !leases_.count(granted_lease_id)) {
      throw store::StoreError(store::StoreErrorCode::kFailedPrecondition,
                              "lease '" + granted_lease_id.substr(0, 64) +
                                  "' was not granted by this daemon, or was taken already");
    }
    v1::LeaseJobResponse response = std::move(granted->second);
    granted_.erase(granted);
    LeaseInfo& lease = leases_.at(granted_lease_id);
    // Where it runs, as Grant said, and which process is its rank 0.
    const std::string where = lease.worker.worker_id();
    lease.worker = worker;
    lease.worker.set_worker_id(where + ", rank 0 " + worker.worker_id());
    lease.deadline = SteadyClock::now() + std::chrono::duration_cast<SteadyClock::duration>(
                                              std::chrono::duration<double>(options_.lease_ttl_s));
    spdlog::info("job {}: taken by {} (lease {})", lease.job_id, Describe(worker),
                 granted_lease_id);
    return response;
  }
  v1::LeaseJobResponse response;
  if (stopping_) return response;
  const int ranks = std::max(1, worker.ranks());
  const auto fits = [ranks](const store::Job& queued) {
    v1::JobSpec spec;
    spec.ParseFromString(queued.spec);
    return std::max(1, spec.has_ranks() ? spec.ranks() : 1) == ranks;
  };
  store::Job job;
  for (;;) {
    std::optional<store::Job> next = store_.NextQueued(fits);
    if (!next) return response;
    try {
      job = store_.TransitionJob(next->id, store::JobState::kQueued, store::JobState::kRunning);
      break;
    } catch (const store::StoreError&) {
      // Claimed by the local pool, or cancelled, since NextQueued: look again.
    }
  }
  return StartLease(job, worker);
}

std::string RemoteJobs::Grant(const store::Job& job, const v1::WorkerIdentity& worker) {
  std::lock_guard lock(mutex_);
  v1::LeaseJobResponse response = StartLease(job, worker);
  const std::string id = response.lease_id();
  granted_.emplace(id, std::move(response));
  return id;
}

bool RemoteJobs::Holds(const std::string& lease_id) {
  std::lock_guard lock(mutex_);
  return leases_.count(lease_id) > 0;
}

bool RemoteJobs::Taken(const std::string& lease_id) {
  std::lock_guard lock(mutex_);
  return granted_.count(lease_id) == 0;
}

bool RemoteJobs::EndLease(const std::string& lease_id, const std::string& why,
                          const std::string& failure) {
  std::lock_guard lock(mutex_);
  const auto found = leases_.find(lease_id);
  granted_.erase(lease_id);
  if (found == leases_.end()) return false;
  const LeaseInfo lease = found->second;
  if (failure.empty()) {
    Requeue(lease, why);
    return true;
  }
  leases_.erase(lease_id);
  trackers_.erase(lease.job_id);
  try {
    store_.TransitionJob(lease.job_id, store::JobState::kRunning, store::JobState::kFailed,
                         failure);
    spdlog::error("job {}: failed: {}", lease.job_id, failure);
  } catch (const std::exception& e) {
    spdlog::error("job {}: cannot record its failure ({}): {}", lease.job_id, failure, e.what());
  }
  hub_.End(lease.job_id);
  return true;
}

v1::LeaseJobResponse RemoteJobs::StartLease(const store::Job& job,
                                            const v1::WorkerIdentity& worker) {
  v1::LeaseJobResponse response;
  v1::JobSpec& spec = *response.mutable_spec();
  spec.ParseFromString(job.spec);
  std::int64_t first_index = 0;
  if (spec.has_gyratory()) {
    // As the local pool: the run re-emits what follows its checkpoint.
    if (std::optional<store::Checkpoint> checkpoint = store_.GetCheckpoint(job.id)) {
      first_index = checkpoint->samples_count;
      response.set_checkpoint(std::move(checkpoint->state));
    }
    store_.TruncateSamples(job.id, first_index);
    hub_.Begin(job.id, first_index);
    trackers_.insert_or_assign(job.id, TrackerForRun(store_, job.id, spec, first_index));
  }
  LeaseInfo lease{store::RandomIdGenerator()(), job.id, worker,
                  SteadyClock::now() + std::chrono::duration_cast<SteadyClock::duration>(
                                           std::chrono::duration<double>(options_.lease_ttl_s))};
  response.set_lease_id(lease.lease_id);
  response.set_job_id(job.id);
  response.set_first_sample_index(first_index);
  response.set_lease_ttl_s(options_.lease_ttl_s);
  response.set_checkpoint_interval_s(options_.checkpoint_interval_s);
  spdlog::info("job {}: leased to {} (lease {}){}", job.id, Describe(worker), lease.lease_id,
               first_index > 0
                   ? ", resuming from its checkpoint at " + std::to_string(first_index) + " samples"
                   : "");
  notes_.erase(job.id);
  leases_.emplace(lease.lease_id, std::move(lease));
  return response;
}

LeaseInfo& RemoteJobs::Held(const v1::LeaseRef& ref) {
  const auto found = leases_.find(ref.lease_id());
  if (found == leases_.end() || found->second.job_id != ref.job_id()) {
    throw store::StoreError(store::StoreErrorCode::kFailedPrecondition,
                            "lease '" + ref.lease_id().substr(0, 64) + "' on job '" +
                                ref.job_id().substr(0, 64) +
                                "' is not held (it expired, the job was cancelled, or the "
                                "daemon restarted since it was granted): drop the job");
  }
  found->second.deadline =
      SteadyClock::now() + std::chrono::duration_cast<SteadyClock::duration>(
                               std::chrono::duration<double>(options_.lease_ttl_s));
  return found->second;
}

v1::LeaseStatus RemoteJobs::Status(const std::string& job_id) {
  v1::LeaseStatus status;
  const std::optional<store::Job> job = store_.GetJob(job_id);
  status.set_cancel_requested(!job || job->cancel_requested);
  status.set_lease_ttl_s(options_.lease_ttl_s);
  return status;
}

v1::LeaseStatus RemoteJobs::Heartbeat(const v1::LeaseRef& lease) {
  std::lock_guard lock(mutex_);
  return Status(Held(lease).job_id);
}

v1::LeaseStatus RemoteJobs::Samples(const v1::LeaseRef& lease, std::int64_t first_index,
                                    const std::vector<std::string>& samples) {
  std::lock_guard lock(mutex_);
  const std::string job_id = Held(lease).job_id;
  // A worker's samples get their fraction done here, once, as the local
  // pool's do when its run takes them (progress_tracker.h).
  const auto tracker = trackers_.find(job_id);
  std::vector<store::Sample> tracked;
  tracked.reserve(samples.size());
  std::int64_t index = first_index;
  for (const std::string& sample : samples) {
    tracked.push_back(tracker != trackers_.end() ? tracker->second.Track(index, sample)
                                                 : store::Sample{sample, std::nullopt});
    ++index;
  }
  store_.AppendSamplesWithProgress(job_id, first_index, tracked);
  for (store::Sample& sample : tracked) hub_.Publish(job_id, std::move(sample));
  return Status(job_id);
}

v1::LeaseStatus RemoteJobs::Stage(const v1::LeaseRef& lease, const v1::StageReport& stage) {
  std::lock_guard lock(mutex_);
  const LeaseInfo& held = Held(lease);
  spdlog::info("job {}: stage {} done in {:.2f} s on {} (phi {:.4f}) {}", held.job_id, stage.name(),
               stage.wall_seconds(), Describe(held.worker), stage.solid_fraction(), stage.note());
  RecordStage(store_, held.job_id, FromProto(stage));
  return Status(held.job_id);
}

v1::LeaseStatus RemoteJobs::Snapshot(const v1::LeaseRef& lease, const std::string& snapshot) {
  const store::SnapshotRecord record = SnapshotRecordFromReport(snapshot);  // before the lock
  std::lock_guard lock(mutex_);
  const std::string job_id = Held(lease).job_id;
  store_.PutSnapshot(job_id, record);
  spdlog::debug("job {}: snapshot {} ({}, t = {} s, {} bytes) from {}", job_id, record.index,
                record.stage, record.time, record.data.size(), lease.lease_id());
  return Status(job_id);
}

v1::LeaseStatus RemoteJobs::Checkpoint(const v1::LeaseRef& lease, const std::string& state,
                                       std::int64_t samples_count) {
  std::lock_guard lock(mutex_);
  const std::string job_id = Held(lease).job_id;
  store_.PutCheckpoint(job_id, state, samples_count);
  spdlog::info("job {}: checkpoint at {} samples ({} bytes) from {}", job_id, samples_count,
               state.size(), lease.lease_id());
  return Status(job_id);
}

void RemoteJobs::Finish(const v1::FinishJobRequest& request) {
  std::lock_guard lock(mutex_);
  const LeaseInfo held = Held(request.lease());
  switch (request.outcome()) {
    case v1::FinishJobRequest::RELEASED:
      Requeue(held, "released by " + Describe(held.worker) + ", which was stopping");
      break;
    case v1::FinishJobRequest::SUCCEEDED:
    case v1::FinishJobRequest::FAILED:
    case v1::FinishJobRequest::CANCELLED: {
      const bool failed = request.outcome() == v1::FinishJobRequest::FAILED;
      if (failed && request.failure_reason().empty()) {
        throw store::StoreError(store::StoreErrorCode::kInvalidArgument,
                                "failure_reason: \"\" (a FAILED outcome needs a reason)");
      }
      RecordJobEnd(store_, held.job_id, request.result(), failed ? request.failure_reason() : "",
                   request.outcome() == v1::FinishJobRequest::CANCELLED);
      leases_.erase(held.lease_id);
      trackers_.erase(held.job_id);
      hub_.End(held.job_id);
      break;
    }
    default:
      throw store::StoreError(store::StoreErrorCode::kInvalidArgument,
                              "outcome: " + std::to_string(request.outcome()) +
                                  " (allowed: SUCCEEDED, FAILED, CANCELLED, RELEASED)");
  }
}

void RemoteJobs::Requeue(const LeaseInfo& lease, const std::string& why) {
  leases_.erase(lease.lease_id);
  granted_.erase(lease.lease_id);
  trackers_.erase(lease.job_id);
  try {
    const std::optional<store::Job> job = store_.GetJob(lease.job_id);
    if (job && job->state == store::JobState::kRunning) {
      if (job->cancel_requested) {
        store_.TransitionJob(job->id, store::JobState::kRunning, store::JobState::kCancelled,
                             "cancelled by request");
        spdlog::info("job {}: cancelled ({})", job->id, why);
      } else {
        store_.TransitionJob(job->id, store::JobState::kRunning, store::JobState::kQueued);
        const std::optional<store::Checkpoint> checkpoint = store_.GetCheckpoint(job->id);
        const std::string from =
            checkpoint
                ? "its checkpoint at " + std::to_string(checkpoint->samples_count) + " samples"
                : "the start (no checkpoint yet)";
        notes_[job->id] = "queued again: " + why + "; resumes from " + from;
        if (!lease.worker.slurm_job_id().empty()) {
          handed_back_[lease.worker.slurm_job_id()] = {job->id, from};
        }
        spdlog::warn("job {}: {}; queued to resume from {}", job->id, why, from);
      }
    }
  } catch (const std::exception& e) {
    // The store refused (a full disk): the job stays RUNNING, and the next
    // daemon start requeues it (RecoverAfterCrash).
    spdlog::error("job {}: cannot requeue it after its lease ended ({}): {}", lease.job_id, why,
                  e.what());
  }
  hub_.End(lease.job_id);
}

void RemoteJobs::EndLeasesOfSlurmJob(const std::string& slurm_job_id, const std::string& state) {
  std::lock_guard lock(mutex_);
  std::vector<LeaseInfo> ended;
  for (const auto& [id, lease] : leases_) {
    if (lease.worker.slurm_job_id() == slurm_job_id) ended.push_back(lease);
  }
  for (const LeaseInfo& lease : ended) {
    Requeue(lease, "its worker's Slurm job " + slurm_job_id + " ended " + state);
  }
  // A worker stopped by Slurm (the time limit, preemption) usually hands
  // its job back before its Slurm job ends: say how that Slurm job ended.
  const auto handed = handed_back_.find(slurm_job_id);
  if (ended.empty() && handed != handed_back_.end()) {
    const auto note = notes_.find(handed->second.first);
    if (note != notes_.end()) {
      note->second = "queued again: its worker's Slurm job " + slurm_job_id + " ended " + state +
                     " (the worker handed the job back first); resumes from " +
                     handed->second.second;
    }
  }
  if (handed != handed_back_.end()) handed_back_.erase(handed);
}

void RemoteJobs::OnCancelled(std::function<void(const LeaseInfo&)> callback) {
  std::lock_guard lock(mutex_);
  on_cancelled_ = std::move(callback);
}

std::vector<LeaseInfo> RemoteJobs::Leases() {
  std::lock_guard lock(mutex_);
  std::vector<LeaseInfo> out;
  for (const auto& [id, lease] : leases_) out.push_back(lease);
  return out;
}

std::string RemoteJobs::Placement(const store::Job& job) {
  std::lock_guard lock(mutex_);
  if (job.state == store::JobState::kRunning) {
    for (const auto& [id, lease] : leases_) {
      if (lease.job_id != job.id) continue;
      // A worker this daemon started itself names itself ("gyrocompd's local pool (mpirun ...").
      const bool own = lease.worker.worker_id().rfind(kOwnWorker, 0) == 0;
      std::string text = (own ? "" : "worker ") + lease.worker.worker_id();
      const std::string& slurm = lease.worker.slurm_job_id();
      if (!slurm.empty()) {
        const auto state = slurm_states_.find(slurm);
        text += " (Slurm job " + slurm +
                (state != slurm_states_.end() ? ", " + state->second : std::string()) + ")";
      }
      return text;
    }
    return "gyrocompd's local pool";
  }
  if (job.state == store::JobState::kQueued) {
    const auto note = notes_.find(job.id);
    if (note != notes_.end()) {
      return queue_note_.empty() ? note->second : note->second + "; " + queue_note_;
    }
    return queue_note_;
  }
  return "";
}

void RemoteJobs::SetQueueNote(std::string note) {
  std::lock_guard lock(mutex_);
  queue_note_ = std::move(note);
}

void RemoteJobs::SetSlurmStates(std::map<std::string, std::string> states) {
  std::lock_guard lock(mutex_);
  slurm_states_ = std::move(states);
}

void RemoteJobs::ReapLoop() {
  std::unique_lock lock(mutex_);
  while (!stopping_) {
    wake_.wait_for(lock, std::chrono::duration<double>(options_.reap_interval_s));
    if (stopping_) break;
    const SteadyClock::time_point now = SteadyClock::now();
    std::vector<LeaseInfo> expired;
    std::vector<LeaseInfo> cancelled;
    for (const auto& [id, lease] : leases_) {
      if (lease.deadline < now) {
        expired.push_back(lease);
        continue;
      }
      try {
        const std::optional<store::Job> job = store_.GetJob(lease.job_id);
        if (!job || job->cancel_requested) cancelled.push_back(lease);
      } catch (const std::exception& e) {
        spdlog::error("job {}: cannot read its cancel flag: {}", lease.job_id, e.what());
      }
    }
    for (const LeaseInfo& lease : expired) {
      Requeue(lease, "the lease of " + Describe(lease.worker) + " expired (no word for " +
                         std::to_string(static_cast<int>(options_.lease_ttl_s + 0.5)) + " s)");
    }
    // The cancel takes effect now, whatever the worker does: its next call
    // is refused, and a Slurm worker's job is cancelled (on_cancelled_).
    for (const LeaseInfo& lease : cancelled)
      Requeue(lease, "cancelled on " + Describe(lease.worker));
    if (!cancelled.empty() && on_cancelled_) {
      const std::function<void(const LeaseInfo&)> callback = on_cancelled_;
      lock.unlock();
      for (const LeaseInfo& lease : cancelled) callback(lease);
      lock.lock();
    }
  }
}

}  // namespace gyrocomp::server::daemon
