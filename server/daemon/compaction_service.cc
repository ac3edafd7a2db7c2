#include "daemon/compaction_service.h"

#include <google/protobuf/util/message_differencer.h>
#include <google/protobuf/util/time_util.h>
#include <spdlog/spdlog.h>

#include <cmath>
#include <optional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "daemon/job_proto.h"
#include "daemon/partial_result.h"
#include "daemon/service_error.h"
#include "daemon/unary_call.h"
#include "daemon/watch_reactor.h"
#include "store/bounded_text.h"

namespace gyrocomp::server::daemon {

namespace {

// A list page's byte budget for its specs (ListJobsResponse): under the 4
// MiB that gRPC clients accept by default.
constexpr std::int64_t kMaxListSpecBytes = 3 << 20;
// The longest request_id kept: it is echoed in every Job and listing.
constexpr std::size_t kMaxRequestIdChars = 128;

void RequireId(const std::string& id, const char* field) {
  if (id.empty()) throw InvalidArgumentError({{field, "\"\"", "a non-empty id"}});
}

void CheckRequestId(const std::string& request_id) {
  if (request_id.size() > kMaxRequestIdChars) {
    throw InvalidArgumentError({{"request_id", store::Quoted(request_id),
                                 "at most " + std::to_string(kMaxRequestIdChars) + " characters"}});
  }
}

bool SameSpec(const store::Bytes& stored, const v1::JobSpec& requested) {
  v1::JobSpec spec;
  return spec.ParseFromString(stored) &&
         google::protobuf::util::MessageDifferencer::Equals(spec, requested);
}

// The usual idempotency contract: a key names one request; reusing it for
// another is the caller's mistake, not a retry.
[[noreturn]] void KeyReused(const std::string& request_id, const std::string& what,
                            const std::string& id) {
  throw ConflictError("request_id " + store::Quoted(request_id) + " was already used for " + what +
                      " " + id +
                      " with a different spec or priority; a retry must repeat the request "
                      "exactly, and a new request needs a new request_id");
}

std::string Serialize(const google::protobuf::Message& message) {
  std::string bytes;
  message.SerializeToString(&bytes);
  return bytes;
}

// A WatchJob that ends at once with an error (unknown job, bad index).
class RefusedWatch : public grpc::ServerWriteReactor<v1::JobEvent> {
 public:
  explicit RefusedWatch(const grpc::Status& status) { Finish(status); }
  void OnDone() override { delete this; }
};

}  // namespace

CompactionServiceImpl::CompactionServiceImpl(store::JobStore& store, EventHub& hub,
                                             JobRunner& runner, ServiceLimits limits,
                                             ServerFacts facts, RemoteJobs* remote)
    : store_(store),
      hub_(hub),
      runner_(runner),
      limits_(limits),
      facts_(std::move(facts)),
      remote_(remote) {}

v1::Job CompactionServiceImpl::Describe(const store::Job& job, v1::JobView view) {
  v1::Job out = JobToProto(job, view);
  if (remote_) out.set_placement(remote_->Placement(job));
  return out;
}

store::Job CompactionServiceImpl::LoadJob(const std::string& job_id) {
  RequireId(job_id, "job_id");
  std::optional<store::Job> job = store_.GetJob(job_id);
  if (!job) {
    throw store::StoreError(store::StoreErrorCode::kNotFound, "no job " + store::Quoted(job_id));
  }
  return *job;
}

void CompactionServiceImpl::CheckQueueRoom(std::size_t adding) {
  const auto queued = static_cast<std::size_t>(store_.CountJobs(store::JobState::kQueued));
  if (queued + adding > static_cast<std::size_t>(limits_.max_queue)) {
    throw LimitError("the queue is full (" + std::to_string(queued) + " jobs queued, limit " +
                     std::to_string(limits_.max_queue) + "); retry later");
  }
}

grpc::ServerUnaryReactor* CompactionServiceImpl::SubmitJob(grpc::CallbackServerContext* context,
                                                           const v1::SubmitJobRequest* request,
                                                           v1::Job* response) {
  return Unary(context, [&] {
    CheckRequestId(request->request_id());
    const v1::JobSpec spec = AdmittedSpec(request->spec(), limits_.spec);
    CheckJobSpec(spec, limits_.spec);
    const auto check_same = [&](const store::Job& job) {
      // The raw spec too: a job stored before AdmittedSpec existed has it.
      const bool same_spec = SameSpec(job.spec, spec) || SameSpec(job.spec, request->spec());
      if (!same_spec || job.priority != request->priority()) {
        KeyReused(request->request_id(), "job", job.id);
      }
    };
    // A retried submit answers with the job it made, full queue or not: the
    // retry adds nothing to the queue, and refusing it would tell a client
    // whose first answer got lost that its job does not exist.
    if (std::optional<store::Job> existing = store_.FindJobByRequestId(request->request_id())) {
      check_same(*existing);
      *response = Describe(*existing);
      return;
    }
    // Check-then-create is not atomic, so concurrent submits may overshoot
    // max_queue by the number in flight; the limit is a guard, not a quota.
    CheckQueueRoom(1);
    const store::CreateJobResult created =
        store_.CreateJob(request->request_id(), Serialize(spec), request->priority());
    if (!created.created) check_same(created.job);  // a concurrent first submit won
    if (created.created) {
      spdlog::info("job {}: queued (request_id \"{}\", priority {})", created.job.id,
                   request->request_id(), request->priority());
      runner_.Wake();
    }
    *response = Describe(created.job);
  });
}

grpc::ServerUnaryReactor* CompactionServiceImpl::GetJob(grpc::CallbackServerContext* context,
                                                        const v1::GetJobRequest* request,
                                                        v1::Job* response) {
  return Unary(context, [&] { *response = Describe(LoadJob(request->job_id())); });
}

grpc::ServerUnaryReactor* CompactionServiceImpl::ListJobs(grpc::CallbackServerContext* context,
                                                          const v1::ListJobsRequest* request,
                                                          v1::ListJobsResponse* response) {
  return Unary(context, [&] {
    if (request->page_size() < 0) {
      throw InvalidArgumentError(
          {{"page_size", std::to_string(request->page_size()), ">= 0 (0: the default)"}});
    }
    if (!v1::Job::State_IsValid(request->state())) {
      throw InvalidArgumentError({{"state", std::to_string(request->state()),
                                   "one of 0 (every state), 1 QUEUED, 2 RUNNING, 3 SUCCEEDED, "
                                   "4 FAILED, 5 CANCELLED"}});
    }
    if (!v1::JobView_IsValid(request->view())) {
      throw InvalidArgumentError(
          {{"view", std::to_string(request->view()), "one of 0 (BASIC), 1 BASIC, 2 FULL"}});
    }
    store::ListJobsQuery query;
    query.page_size = request->page_size();
    query.page_token = request->page_token();
    query.state = StateFromProto(request->state());
    if (!request->sweep_id().empty()) query.sweep_id = request->sweep_id();
    query.max_spec_bytes = kMaxListSpecBytes;
    const store::JobPage page = store_.ListJobs(query);
    const v1::JobView view =
        request->view() == v1::JOB_VIEW_FULL ? v1::JOB_VIEW_FULL : v1::JOB_VIEW_BASIC;
    for (const store::Job& job : page.jobs) *response->add_jobs() = Describe(job, view);
    response->set_next_page_token(page.next_page_token);
  });
}

grpc::ServerUnaryReactor* CompactionServiceImpl::CancelJob(grpc::CallbackServerContext* context,
                                                           const v1::CancelJobRequest* request,
                                                           v1::Job* response) {
  return Unary(context, [&] {
    RequireId(request->job_id(), "job_id");
    const store::Job job = store_.RequestCancel(request->job_id());
    spdlog::info("job {}: cancel requested (now {})", job.id, store::JobStateName(job.state));
    // A queued job is final now: its watchers must hear it from us.
    hub_.Notify(job.id);
    *response = Describe(job);
  });
}

grpc::ServerUnaryReactor* CompactionServiceImpl::DeleteJob(grpc::CallbackServerContext* context,
                                                           const v1::DeleteJobRequest* request,
                                                           google::protobuf::Empty*) {
  return Unary(context, [&] {
    RequireId(request->job_id(), "job_id");
    store_.DeleteJob(request->job_id());
    spdlog::info("job {}: deleted", request->job_id());
    hub_.Notify(request->job_id());
  });
}

grpc::ServerWriteReactor<v1::JobEvent>* CompactionServiceImpl::WatchJob(
    grpc::CallbackServerContext*, const v1::WatchJobRequest* request) {
  store::Job job;
  const grpc::Status status = RunAndTranslate([&] {
    job = LoadJob(request->job_id());
    if (request->from_sample() < 0) {
      throw InvalidArgumentError({{"from_sample", std::to_string(request->from_sample()), ">= 0"}});
    }
  });
  if (!status.ok()) return new RefusedWatch(status);
  return new WatchReactor(store_, hub_, job, request->from_sample());
}

grpc::ServerUnaryReactor* CompactionServiceImpl::GetResult(grpc::CallbackServerContext* context,
                                                           const v1::GetResultRequest* request,
                                                           v1::JobResult* response) {
  return Unary(context, [&] {
    const store::Job job = LoadJob(request->job_id());
    if (job.state == store::JobState::kQueued) {
      throw store::StoreError(store::StoreErrorCode::kFailedPrecondition,
                              "job \"" + job.id + "\" is QUEUED; it has no result yet");
    }
    if (std::optional<store::Bytes> result = store_.GetResult(job.id)) {
      if (!response->ParseFromString(*result)) {
        throw std::runtime_error("the stored result of job " + job.id + " is unreadable");
      }
      if (!IsPartial(*response)) return;  // the run's final result
    }
    // Running (or ended without a final result): a partial result, status
    // unspecified, with the stage reports, samples and gyration rows so far.
    v1::JobSpec spec;
    spec.ParseFromString(job.spec);
    if (spec.has_gyratory()) {
      CompletePartial(store_, job, response->mutable_gyratory());
    } else {
      response->mutable_free_scene();
    }
  });
}

namespace {

v1::SnapshotInfo ToInfo(const store::SnapshotRecord& r) {
  v1::SnapshotInfo info;
  info.set_index(static_cast<std::int32_t>(r.index));
  info.set_stage(r.stage);
  info.set_time(r.time);
  info.set_scheduled_time(r.scheduled_time);
  info.set_particles(static_cast<std::int32_t>(r.particles));
  info.set_contacts(static_cast<std::int32_t>(r.contacts));
  info.set_stored_bytes(r.data_bytes);
  return info;
}

// What a job has, for a NOT_FOUND that says what to ask for instead.
std::string Available(const std::vector<store::SnapshotRecord>& snapshots) {
  if (snapshots.empty()) {
    return "it has none (its spec asks for them: snapshot_times, snapshot_interval, "
           "snapshot_stages; docs/snapshots.md)";
  }
  std::ostringstream text;
  text.precision(6);
  text << "it has index 0 to " << snapshots.size() - 1 << ":";
  for (const store::SnapshotRecord& r : snapshots) {
    text << " " << r.index << " (" << r.stage;
    if (r.stage == "load_and_gyrate" || r.stage == "free_scene") text << ", t = " << r.scheduled_time << " s";
    text << ")";
    if (&r - snapshots.data() >= 20 && &r != &snapshots.back()) {
      text << " ... " << snapshots.back().index << " (" << snapshots.back().stage << ", t = "
           << snapshots.back().scheduled_time << " s)";
      break;
    }
  }
  return text.str();
}

}  // namespace

grpc::ServerUnaryReactor* CompactionServiceImpl::ListSnapshots(
    grpc::CallbackServerContext* context, const v1::ListSnapshotsRequest* request,
    v1::ListSnapshotsResponse* response) {
  return Unary(context, [&] {
    for (const store::SnapshotRecord& r : store_.ListSnapshots(request->job_id())) {
      *response->add_snapshots() = ToInfo(r);
    }
  });
}

grpc::ServerUnaryReactor* CompactionServiceImpl::GetSnapshot(
    grpc::CallbackServerContext* context, const v1::GetSnapshotRequest* request,
    v1::Snapshot* response) {
  return Unary(context, [&] {
    const std::string& job_id = request->job_id();
    const std::vector<store::SnapshotRecord> snapshots = store_.ListSnapshots(job_id);
    std::optional<std::int64_t> index;
    std::string asked;
    switch (request->which_case()) {
      case v1::GetSnapshotRequest::kIndex:
        asked = "index " + std::to_string(request->index());
        for (const store::SnapshotRecord& r : snapshots) {
          if (r.index == request->index()) index = r.index;
        }
        break;
      case v1::GetSnapshotRequest::kTime: {
        const double t = request->time();
        std::ostringstream text;
        text.precision(6);
        text << "t = " << t << " s";
        asked = text.str();
        for (const store::SnapshotRecord& r : snapshots) {
          const bool timed = r.stage == "load_and_gyrate" || r.stage == "free_scene";
          if (timed && std::abs(r.scheduled_time - t) <= 1e-9 + 1e-6 * std::abs(t)) index = r.index;
        }
        break;
      }
      case v1::GetSnapshotRequest::kStage:
        asked = "stage " + request->stage();
        if (request->stage() != "fill" && request->stage() != "settle" &&
            request->stage() != "tilt") {
          throw store::StoreError(store::StoreErrorCode::kInvalidArgument,
                                  "stage = \"" + request->stage() +
                                      "\": allowed fill, settle or tilt (stage IV snapshots are "
                                      "asked for by time or index)");
        }
        for (const store::SnapshotRecord& r : snapshots) {
          if (r.stage == request->stage()) index = r.index;
        }
        break;
      case v1::GetSnapshotRequest::WHICH_NOT_SET:
        throw store::StoreError(store::StoreErrorCode::kInvalidArgument,
                                "which: allowed one of index, time or stage");
    }
    std::optional<store::SnapshotRecord> record;
    if (index) record = store_.GetSnapshot(job_id, *index);
    if (!record) {
      throw store::StoreError(store::StoreErrorCode::kNotFound,
                              "job \"" + job_id + "\" has no snapshot at " + asked + "; " +
                                  Available(snapshots));
    }
    if (!response->ParseFromString(record->data)) {
      throw std::runtime_error("the stored snapshot " + std::to_string(record->index) + " of job " +
                               job_id + " is unreadable");
    }
  });
}

grpc::ServerUnaryReactor* CompactionServiceImpl::SubmitSweep(grpc::CallbackServerContext* context,
                                                             const v1::SubmitSweepRequest* request,
                                                             v1::Sweep* response) {
  return Unary(context, [&] {
    CheckRequestId(request->request_id());
    // From the axes alone, before a single point is built: a 2.6 KB request
    // may name a million points.
    const double count = SweepPointCount(request->spec());
    if (count > limits_.max_queue) {
      throw LimitError("a sweep of " + std::to_string(static_cast<long long>(count)) + " points (" +
                       std::to_string(request->spec().pressures_kpa_size()) + " pressures x " +
                       std::to_string(request->spec().speeds_rpm_size()) + " speeds x " +
                       std::to_string(request->spec().viscosities_cp_size()) + " viscosities x " +
                       std::to_string(request->spec().seeds_size()) +
                       " seeds) exceeds this server's limit of " +
                       std::to_string(limits_.max_queue) + " queued jobs (max-queue)");
    }
    std::vector<v1::JobSpec> points = SweepPoints(request->spec());
    for (v1::JobSpec& point : points) point = AdmittedSpec(point, limits_.spec);
    // Every violation of every point at once, each named by its point.
    std::vector<core::Violation> violations;
    std::vector<store::Bytes> specs;
    for (std::size_t i = 0; i < points.size(); ++i) {
      try {
        CheckJobSpec(points[i], limits_.spec);
      } catch (const InvalidArgumentError& e) {
        for (core::Violation v : e.violations()) {
          v.field = "points[" + std::to_string(i) + "]." + v.field;
          violations.push_back(std::move(v));
        }
      }
      specs.push_back(Serialize(points[i]));
    }
    if (!violations.empty()) throw InvalidArgumentError(std::move(violations));
    // A retried sweep answers with the sweep it made, full queue or not (as SubmitJob).
    const auto check_same = [&](const store::Sweep& sweep) {
      v1::SweepSpec stored;
      bool same = stored.ParseFromString(sweep.spec) &&
                  google::protobuf::util::MessageDifferencer::Equals(stored, request->spec());
      if (same && !sweep.job_ids.empty()) {
        const std::optional<store::Job> first = store_.GetJob(sweep.job_ids.front());
        same = !first || first->priority == request->priority();
      }
      if (!same) KeyReused(request->request_id(), "sweep", sweep.id);
    };
    if (std::optional<store::Sweep> existing = store_.FindSweepByRequestId(request->request_id())) {
      check_same(*existing);
      *response = SweepToProto(*existing);
      return;
    }
    CheckQueueRoom(points.size());
    const store::CreateSweepResult created = store_.CreateSweep(
        request->request_id(), Serialize(request->spec()), specs, request->priority());
    if (!created.created) check_same(created.sweep);
    if (created.created) {
      spdlog::info("sweep {}: queued {} jobs", created.sweep.id, created.sweep.job_ids.size());
      runner_.Wake();
    }
    *response = SweepToProto(created.sweep);
  });
}

grpc::ServerUnaryReactor* CompactionServiceImpl::GetSweep(grpc::CallbackServerContext* context,
                                                          const v1::GetSweepRequest* request,
                                                          v1::Sweep* response) {
  return Unary(context, [&] {
    RequireId(request->sweep_id(), "sweep_id");
    std::optional<store::Sweep> sweep = store_.GetSweep(request->sweep_id());
    if (!sweep) {
      throw store::StoreError(store::StoreErrorCode::kNotFound,
                              "no sweep " + store::Quoted(request->sweep_id()));
    }
    *response = SweepToProto(*sweep);
  });
}

grpc::ServerUnaryReactor* CompactionServiceImpl::ListSweeps(grpc::CallbackServerContext* context,
                                                            const v1::ListSweepsRequest* request,
                                                            v1::ListSweepsResponse* response) {
  return Unary(context, [&] {
    if (request->page_size() < 0) {
      throw InvalidArgumentError(
          {{"page_size", std::to_string(request->page_size()), ">= 0 (0: the default)"}});
    }
    const store::SweepPage page = store_.ListSweeps({request->page_size(), request->page_token()});
    for (const store::Sweep& sweep : page.sweeps) *response->add_sweeps() = SweepToProto(sweep);
    response->set_next_page_token(page.next_page_token);
  });
}

grpc::ServerUnaryReactor* CompactionServiceImpl::CancelSweep(grpc::CallbackServerContext* context,
                                                             const v1::CancelSweepRequest* request,
                                                             v1::Sweep* response) {
  return Unary(context, [&] {
    RequireId(request->sweep_id(), "sweep_id");
    const store::Sweep sweep = store_.CancelSweep(request->sweep_id());
    spdlog::info("sweep {}: cancel requested", sweep.id);
    for (const std::string& id : sweep.job_ids) hub_.Notify(id);
    *response = SweepToProto(sweep);
  });
}

grpc::ServerUnaryReactor* CompactionServiceImpl::GetServerInfo(
    grpc::CallbackServerContext* context, const v1::GetServerInfoRequest* /*request*/,
    v1::ServerInfo* response) {
  return Unary(context, [&] {
    response->set_version(facts_.version);
    *response->mutable_start_time() = google::protobuf::util::TimeUtil::TimeTToTimestamp(
        std::chrono::system_clock::to_time_t(facts_.start_time));
    response->set_workers(facts_.workers);
    v1::ServerLimits* limits = response->mutable_limits();
    limits->set_max_particles(limits_.spec.max_particles);
    limits->set_max_duration_s(limits_.spec.max_duration_s);
    limits->set_max_queue(limits_.max_queue);
    limits->set_max_request_bytes(facts_.max_request_bytes);
    limits->set_max_particle_steps(limits_.spec.max_particle_steps);
    limits->set_max_result_rows(limits_.spec.max_result_rows);
    limits->set_max_ranks_per_job(limits_.spec.max_ranks_per_job);
    v1::SweepCounts* counts = response->mutable_job_counts();
    counts->set_queued(store_.CountJobs(store::JobState::kQueued));
    counts->set_running(store_.CountJobs(store::JobState::kRunning));
    counts->set_succeeded(store_.CountJobs(store::JobState::kSucceeded));
    counts->set_failed(store_.CountJobs(store::JobState::kFailed));
    counts->set_cancelled(store_.CountJobs(store::JobState::kCancelled));
  });
}

}  // namespace gyrocomp::server::daemon
