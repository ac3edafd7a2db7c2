#include "store/job_store.h"

#include <algorithm>
#include <chrono>
#include <limits>
#include <memory>
#include <mutex>
#include <random>
#include <utility>

#include "store/bounded_text.h"
#include "store/page_token.h"
#include "store/schema.h"

namespace gyrocomp::server::store {
namespace {

constexpr const char* kJobColumns =
    "id, request_id, sweep_id, state, priority, spec, failure_reason, created_ms, started_ms, "
    "finished_ms, cancel_requested, samples_count, sequence, last_sample, fraction_done";

std::string SelectJobsWhere(std::string_view condition) {
  return std::string("SELECT ") + kJobColumns + " FROM jobs WHERE " + std::string(condition);
}

Job ReadJob(const Statement& row) {
  Job job;
  job.id = row.ColumnText(0);
  job.request_id = row.ColumnText(1);  // NULL reads as empty
  if (!row.ColumnIsNull(2)) job.sweep_id = row.ColumnText(2);
  const std::string state = row.ColumnText(3);
  const std::optional<JobState> parsed = ParseJobState(state);
  // The CHECK constraint makes this unreachable short of a corrupt file.
  if (!parsed) throw std::runtime_error("job " + job.id + " has unknown state '" + state + "'");
  job.state = *parsed;
  job.priority = static_cast<int>(row.ColumnInt64(4));
  job.spec = row.ColumnBlob(5);
  job.failure_reason = row.ColumnText(6);
  job.created_ms = row.ColumnInt64(7);
  if (!row.ColumnIsNull(8)) job.started_ms = row.ColumnInt64(8);
  if (!row.ColumnIsNull(9)) job.finished_ms = row.ColumnInt64(9);
  job.cancel_requested = row.ColumnInt64(10) != 0;
  job.samples_count = row.ColumnInt64(11);
  job.sequence = row.ColumnInt64(12);
  job.last_sample = row.ColumnBlob(13);  // NULL reads as empty
  if (!row.ColumnIsNull(14)) job.fraction_done = row.ColumnDouble(14);
  return job;
}

void BindOptionalDouble(Statement& statement, const char* name,
                        const std::optional<double>& value) {
  if (value) {
    statement.BindDouble(name, *value);
  } else {
    statement.BindNull(name);
  }
}

void BindOptionalText(Statement& statement, const char* name,
                      const std::optional<std::string>& value) {
  if (value) {
    statement.BindText(name, *value);
  } else {
    statement.BindNull(name);
  }
}

void BindOptionalInt64(Statement& statement, const char* name,
                       const std::optional<std::int64_t>& value) {
  if (value) {
    statement.BindInt64(name, *value);
  } else {
    statement.BindNull(name);
  }
}

[[noreturn]] void JobNotFound(std::string_view id) {
  throw StoreError(StoreErrorCode::kNotFound, "no job " + Quoted(id));
}

[[noreturn]] void SweepNotFound(std::string_view id) {
  throw StoreError(StoreErrorCode::kNotFound, "no sweep " + Quoted(id));
}

std::string AllowedFrom(JobState from) {
  std::string allowed;
  for (int i = 0; i < kJobStateCount; ++i) {
    const auto to = static_cast<JobState>(i);
    if (!IsAllowedTransition(from, to)) continue;
    if (!allowed.empty()) allowed += ", ";
    allowed += JobStateName(to);
  }
  return allowed.empty() ? "none, it is final" : allowed;
}

std::string Name(JobState state) { return std::string(JobStateName(state)); }

void RequireRunning(const Job& job, std::string_view what) {
  if (job.state != JobState::kRunning) {
    throw StoreError(StoreErrorCode::kFailedPrecondition,
                     "job " + Quoted(job.id) + " is " + Name(job.state) + "; " + std::string(what) +
                         " only while it is RUNNING");
  }
}

PageCursor CursorFromToken(std::string_view scope, std::string_view token) {
  if (token.empty()) return PageCursor{std::numeric_limits<std::int64_t>::min(), ""};
  return DecodePageToken(scope, token);
}

}  // namespace

std::int64_t SystemClockMs() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

std::function<std::string()> RandomIdGenerator() {
  // Shared by copies of the returned function, hence the mutex.
  struct State {
    std::mutex mutex;
    std::mt19937_64 engine;
  };
  auto state = std::make_shared<State>();
  std::random_device device;
  std::seed_seq seed{device(), device(), device(), device(),
                     device(), device(), device(), device()};
  state->engine.seed(seed);
  return [state] {
    constexpr std::string_view kHex = "0123456789abcdef";
    std::string id;
    std::lock_guard lock(state->mutex);
    for (int word = 0; word < 2; ++word) {
      const std::uint64_t bits = state->engine();
      for (int shift = 60; shift >= 0; shift -= 4) id += kHex[(bits >> shift) & 0xf];
    }
    return id;
  };
}

JobStore::JobStore(const std::string& path, JobStoreOptions options)
    : options_(std::move(options)), db_(std::make_unique<Database>(path, options_.database)) {
  Migrate(*db_);
}

JobStore::JobStore(const std::string& path) : JobStore(path, JobStoreOptions()) {}

JobStore::~JobStore() = default;

// Private helpers: the caller holds mutex_ (and, where it writes, a transaction).

std::optional<Job> JobStore::LoadJob(std::string_view id) {
  auto select = db_->Prepare(SelectJobsWhere("id = :id"));
  select->BindText(":id", id);
  if (!select->Step()) return std::nullopt;
  return ReadJob(*select);
}

Job JobStore::LoadJobOrThrow(std::string_view id) {
  std::optional<Job> job = LoadJob(id);
  if (!job) JobNotFound(id);
  return *std::move(job);
}

void JobStore::SaveJobState(const Job& job) {
  auto update = db_->Prepare(
      "UPDATE jobs SET state = :state, started_ms = :started_ms, finished_ms = :finished_ms, "
      "failure_reason = :failure_reason, cancel_requested = :cancel_requested WHERE id = :id");
  update->BindText(":state", JobStateName(job.state));
  BindOptionalInt64(*update, ":started_ms", job.started_ms);
  BindOptionalInt64(*update, ":finished_ms", job.finished_ms);
  update->BindText(":failure_reason", job.failure_reason);
  update->BindInt64(":cancel_requested", job.cancel_requested ? 1 : 0);
  update->BindText(":id", job.id);
  update->Run();
}

void JobStore::SaveSamplesCount(std::string_view job_id, std::int64_t samples_count) {
  // The last sample's bytes and fraction done go into the row with the
  // count, so GetJob and ListJobs report progress without reading samples.
  auto update = db_->Prepare(
      "UPDATE jobs SET samples_count = :samples_count, "
      "last_sample = (SELECT data FROM samples WHERE job_id = :id AND sample_index = "
      ":samples_count - 1), "
      "fraction_done = (SELECT fraction_done FROM samples WHERE job_id = :id AND sample_index = "
      ":samples_count - 1) "
      "WHERE id = :id");
  update->BindInt64(":samples_count", samples_count);
  update->BindText(":id", job_id);
  update->Run();
}

std::int64_t JobStore::NextSequence(std::string_view name) {
  // Inside the caller's write transaction, so numbers are handed out in
  // commit order and a rolled-back insert gives its number back.
  {
    auto update = db_->Prepare("UPDATE sequences SET value = value + 1 WHERE name = :name");
    update->BindText(":name", name);
    update->Run();
  }
  auto select = db_->Prepare("SELECT value FROM sequences WHERE name = :name");
  select->BindText(":name", name);
  if (!select->Step()) throw std::runtime_error("sequence '" + std::string(name) + "' is missing");
  return select->ColumnInt64(0);
}

void JobStore::InsertJob(Job& job, std::optional<std::int64_t> sweep_index) {
  job.sequence = NextSequence("jobs");
  auto insert = db_->Prepare(
      "INSERT INTO jobs (id, request_id, sweep_id, sweep_index, state, priority, spec, "
      "created_ms, sequence) VALUES (:id, :request_id, :sweep_id, :sweep_index, :state, "
      ":priority, :spec, :created_ms, :sequence)");
  insert->BindText(":id", job.id);
  if (job.request_id.empty()) {
    insert->BindNull(":request_id");  // no idempotency key; UNIQUE ignores NULLs
  } else {
    insert->BindText(":request_id", job.request_id);
  }
  BindOptionalText(*insert, ":sweep_id", job.sweep_id);
  BindOptionalInt64(*insert, ":sweep_index", sweep_index);
  insert->BindText(":state", JobStateName(job.state));
  insert->BindInt64(":priority", job.priority);
  insert->BindBlob(":spec", job.spec);
  insert->BindInt64(":created_ms", job.created_ms);
  insert->BindInt64(":sequence", job.sequence);
  insert->Run();
}

void JobStore::CancelLoaded(Job& job, std::int64_t now) {
  if (IsFinished(job.state)) return;
  if (job.state == JobState::kQueued) {
    // Nobody runs it yet, so there is no one to ask: cancel it now.
    job.state = JobState::kCancelled;
    job.finished_ms = now;
  } else if (job.cancel_requested) {
    return;  // already asked
  }
  job.cancel_requested = true;
  SaveJobState(job);
}

std::optional<Sweep> JobStore::LoadSweep(std::string_view id) {
  Sweep sweep;
  {
    auto select = db_->Prepare(
        "SELECT id, request_id, spec, created_ms, sequence FROM sweeps WHERE id = :id");
    select->BindText(":id", id);
    if (!select->Step()) return std::nullopt;
    sweep.id = select->ColumnText(0);
    sweep.request_id = select->ColumnText(1);
    sweep.spec = select->ColumnBlob(2);
    sweep.created_ms = select->ColumnInt64(3);
    sweep.sequence = select->ColumnInt64(4);
  }
  {
    auto select =
        db_->Prepare("SELECT id FROM jobs WHERE sweep_id = :sweep_id ORDER BY sweep_index");
    select->BindText(":sweep_id", id);
    while (select->Step()) sweep.job_ids.push_back(select->ColumnText(0));
  }
  {
    auto select =
        db_->Prepare("SELECT state, count(*) FROM jobs WHERE sweep_id = :sweep_id GROUP BY state");
    select->BindText(":sweep_id", id);
    while (select->Step()) {
      const std::optional<JobState> state = ParseJobState(select->ColumnText(0));
      if (state) sweep.counts[*state] = select->ColumnInt64(1);
    }
  }
  return sweep;
}

int JobStore::PageSize(int requested) const {
  if (requested < 0) {
    throw StoreError(StoreErrorCode::kInvalidArgument,
                     "page_size must not be negative (got " + std::to_string(requested) + ")");
  }
  if (requested == 0) return options_.default_page_size;
  return std::min(requested, options_.max_page_size);
}

// Jobs -------------------------------------------------------------------------

CreateJobResult JobStore::CreateJob(std::string_view request_id, std::string_view spec,
                                    int priority, const std::optional<std::string>& sweep_id) {
  std::lock_guard lock(mutex_);
  Transaction transaction(*db_);
  if (!request_id.empty()) {
    auto select = db_->Prepare(SelectJobsWhere("request_id = :request_id"));
    select->BindText(":request_id", request_id);
    // Seen before: return it as it is now; the rollback writes nothing.
    if (select->Step()) return CreateJobResult{ReadJob(*select), false};
  }
  std::optional<std::int64_t> sweep_index;
  if (sweep_id) {
    auto select = db_->Prepare(
        "SELECT (SELECT count(*) FROM sweeps WHERE id = :sweep_id), "
        "(SELECT coalesce(max(sweep_index) + 1, 0) FROM jobs WHERE sweep_id = :sweep_id)");
    select->BindText(":sweep_id", *sweep_id);
    select->Step();
    if (select->ColumnInt64(0) == 0) SweepNotFound(*sweep_id);
    sweep_index = select->ColumnInt64(1);
  }
  Job job;
  job.id = options_.new_id();
  job.request_id = std::string(request_id);
  job.sweep_id = sweep_id;
  job.priority = priority;
  job.spec = std::string(spec);
  job.created_ms = options_.clock();
  InsertJob(job, sweep_index);
  transaction.Commit();
  return CreateJobResult{std::move(job), true};
}

std::optional<Job> JobStore::GetJob(std::string_view id) {
  std::lock_guard lock(mutex_);
  return LoadJob(id);
}

std::optional<Job> JobStore::FindJobByRequestId(std::string_view request_id) {
  if (request_id.empty()) return std::nullopt;  // an empty request_id is stored as NULL
  std::lock_guard lock(mutex_);
  auto select = db_->Prepare(SelectJobsWhere("request_id = :request_id"));
  select->BindText(":request_id", request_id);
  if (!select->Step()) return std::nullopt;
  return ReadJob(*select);
}

std::int64_t JobStore::CountJobs(std::optional<JobState> state) {
  std::lock_guard lock(mutex_);
  auto select = db_->Prepare("SELECT count(*) FROM jobs WHERE :state IS NULL OR state = :state");
  if (state) {
    select->BindText(":state", JobStateName(*state));
  } else {
    select->BindNull(":state");
  }
  select->Step();
  return select->ColumnInt64(0);
}

JobPage JobStore::ListJobs(const ListJobsQuery& query) {
  const int page_size = PageSize(query.page_size);
  // The filter is part of the token's scope: a token only continues the
  // listing it came from.
  std::string scope = "jobs?state=";
  if (query.state) scope += JobStateName(*query.state);
  scope += query.sweep_id ? "&sweep=" + *query.sweep_id : "&all";
  const PageCursor after = CursorFromToken(scope, query.page_token);

  std::lock_guard lock(mutex_);
  JobPage page;
  auto select = db_->Prepare(SelectJobsWhere(
      "(sequence, id) > (:after_sequence, :after_id) "
      "AND (:state IS NULL OR state = :state) AND (:sweep_id IS NULL OR sweep_id = :sweep_id) "
      "ORDER BY sequence, id LIMIT :limit"));
  select->BindInt64(":after_sequence", after.sequence);
  select->BindText(":after_id", after.id);
  if (query.state) {
    select->BindText(":state", JobStateName(*query.state));
  } else {
    select->BindNull(":state");
  }
  BindOptionalText(*select, ":sweep_id", query.sweep_id);
  // One row more than asked says whether another page follows.
  select->BindInt64(":limit", std::int64_t{page_size} + 1);
  std::int64_t spec_bytes = 0;
  bool more = false;
  while (select->Step()) {
    // A row past the page, or one whose spec would pass the byte budget:
    // another page follows.
    if (page.jobs.size() == static_cast<std::size_t>(page_size)) {
      more = true;
      break;
    }
    Job job = ReadJob(*select);
    const auto size = static_cast<std::int64_t>(job.spec.size());
    if (!page.jobs.empty() && query.max_spec_bytes > 0 &&
        spec_bytes + size > query.max_spec_bytes) {
      more = true;
      break;
    }
    spec_bytes += size;
    page.jobs.push_back(std::move(job));
  }
  if (more) {
    const Job& last = page.jobs.back();
    page.next_page_token = EncodePageToken(scope, PageCursor{last.sequence, last.id});
  }
  return page;
}

Job JobStore::TransitionJob(std::string_view id, JobState from, JobState to,
                            std::string_view reason) {
  if (!IsAllowedTransition(from, to)) {
    throw StoreError(StoreErrorCode::kFailedPrecondition,
                     "job state transition " + Name(from) + " -> " + Name(to) +
                         " is not allowed (from " + Name(from) + ": " + AllowedFrom(from) + ")");
  }
  if (to == JobState::kFailed && reason.empty()) {
    throw StoreError(StoreErrorCode::kInvalidArgument, "a FAILED job needs a reason");
  }
  std::lock_guard lock(mutex_);
  Transaction transaction(*db_);
  Job job = LoadJobOrThrow(id);
  // Compare-and-set: the check and the write share one write transaction.
  if (job.state != from) {
    throw StoreError(StoreErrorCode::kFailedPrecondition,
                     "job " + Quoted(id) + " is " + Name(job.state) + ", not " + Name(from) +
                         "; cannot move it to " + Name(to));
  }
  const std::int64_t now = options_.clock();
  job.state = to;
  if (to == JobState::kRunning && !job.started_ms) job.started_ms = now;
  if (IsFinished(to)) job.finished_ms = now;
  if (to == JobState::kFailed || to == JobState::kCancelled) job.failure_reason = reason;
  SaveJobState(job);
  transaction.Commit();
  return job;
}

Job JobStore::RequestCancel(std::string_view id) {
  std::lock_guard lock(mutex_);
  Transaction transaction(*db_);
  Job job = LoadJobOrThrow(id);
  CancelLoaded(job, options_.clock());
  transaction.Commit();
  return job;
}

void JobStore::DeleteJob(std::string_view id) {
  std::lock_guard lock(mutex_);
  Transaction transaction(*db_);
  const Job job = LoadJobOrThrow(id);
  if (!IsFinished(job.state)) {
    throw StoreError(StoreErrorCode::kFailedPrecondition,
                     "job " + Quoted(id) + " is " + Name(job.state) +
                         "; only a finished job can be deleted (cancel it first)");
  }
  // Samples, result and checkpoint go with it (ON DELETE CASCADE).
  auto remove = db_->Prepare("DELETE FROM jobs WHERE id = :id");
  remove->BindText(":id", id);
  remove->Run();
  transaction.Commit();
}

std::optional<Job> JobStore::NextQueued() {
  std::lock_guard lock(mutex_);
  // The literal 'QUEUED' lets SQLite use the partial index jobs_queue_by_sequence.
  auto select = db_->Prepare(SelectJobsWhere(
      "state = 'QUEUED' AND cancel_requested = 0 ORDER BY priority DESC, sequence LIMIT 1"));
  if (!select->Step()) return std::nullopt;
  return ReadJob(*select);
}

std::optional<Job> JobStore::NextQueued(const std::function<bool(const Job&)>& accept) {
  std::lock_guard lock(mutex_);
  auto select = db_->Prepare(SelectJobsWhere(
      "state = 'QUEUED' AND cancel_requested = 0 ORDER BY priority DESC, sequence"));
  while (select->Step()) {
    Job job = ReadJob(*select);
    if (accept(job)) return job;
  }
  return std::nullopt;
}

std::vector<std::string> JobStore::RecoverAfterCrash() {
  std::lock_guard lock(mutex_);
  Transaction transaction(*db_);
  std::vector<Job> running;
  {
    auto select = db_->Prepare(SelectJobsWhere("state = 'RUNNING' ORDER BY sequence"));
    while (select->Step()) running.push_back(ReadJob(*select));
  }
  const std::int64_t now = options_.clock();
  std::vector<std::string> requeued;
  for (Job& job : running) {
    if (job.cancel_requested) {
      job.state = JobState::kCancelled;
      job.finished_ms = now;
      job.failure_reason = "cancel requested before gyrocompd restarted";
    } else {
      job.state = JobState::kQueued;  // started_ms and the checkpoint stay
      requeued.push_back(job.id);
    }
    SaveJobState(job);
  }
  transaction.Commit();
  return requeued;
}

// Samples ----------------------------------------------------------------------

std::int64_t JobStore::AppendSamples(std::string_view job_id, std::int64_t first_index,
                                     const std::vector<Bytes>& samples) {
  std::vector<Sample> unknown;
  unknown.reserve(samples.size());
  for (const Bytes& data : samples) unknown.push_back(Sample{data, std::nullopt});
  return AppendSamplesWithProgress(job_id, first_index, unknown);
}

std::int64_t JobStore::AppendSamplesWithProgress(std::string_view job_id,
                                                 std::int64_t first_index,
                                                 const std::vector<Sample>& samples) {
  std::lock_guard lock(mutex_);
  Transaction transaction(*db_);
  Job job = LoadJobOrThrow(job_id);
  RequireRunning(job, "samples are appended");
  if (first_index != job.samples_count) {
    throw StoreError(StoreErrorCode::kFailedPrecondition,
                     "sample batch for job " + Quoted(job_id) + " starts at index " +
                         std::to_string(first_index) + " but the job has " +
                         std::to_string(job.samples_count) + " samples (" +
                         (first_index > job.samples_count ? "a gap" : "a duplicate") +
                         "); the next index is " + std::to_string(job.samples_count));
  }
  if (samples.empty()) return job.samples_count;
  {
    auto insert = db_->Prepare(
        "INSERT INTO samples (job_id, sample_index, data, fraction_done) "
        "VALUES (:job_id, :sample_index, :data, :fraction_done)");
    for (const Sample& sample : samples) {
      insert->BindText(":job_id", job_id);
      insert->BindInt64(":sample_index", job.samples_count++);
      insert->BindBlob(":data", sample.data);
      BindOptionalDouble(*insert, ":fraction_done", sample.fraction_done);
      insert->Run();
      insert->Reset();
    }
  }
  SaveSamplesCount(job_id, job.samples_count);
  transaction.Commit();
  return job.samples_count;
}

std::vector<Bytes> JobStore::ReadSamples(std::string_view job_id, std::int64_t from_index,
                                         std::int64_t limit) {
  std::vector<Bytes> data;
  for (Sample& sample : ReadSamplesWithProgress(job_id, from_index, limit)) {
    data.push_back(std::move(sample.data));
  }
  return data;
}

std::vector<Sample> JobStore::ReadSamplesWithProgress(std::string_view job_id,
                                                      std::int64_t from_index,
                                                      std::int64_t limit) {
  if (from_index < 0 || limit <= 0) {
    throw StoreError(StoreErrorCode::kInvalidArgument,
                     "ReadSamples needs from_index >= 0 and limit > 0 (got " +
                         std::to_string(from_index) + ", " + std::to_string(limit) + ")");
  }
  std::lock_guard lock(mutex_);
  // One snapshot for the existence check and the read.
  Transaction transaction(*db_, Transaction::Mode::kDeferred);
  if (!LoadJob(job_id)) JobNotFound(job_id);
  std::vector<Sample> samples;
  {
    auto select = db_->Prepare(
        "SELECT data, fraction_done FROM samples WHERE job_id = :job_id AND sample_index >= "
        ":from_index ORDER BY sample_index LIMIT :limit");
    select->BindText(":job_id", job_id);
    select->BindInt64(":from_index", from_index);
    select->BindInt64(":limit", limit);
    while (select->Step()) {
      Sample sample{select->ColumnBlob(0), std::nullopt};
      if (!select->ColumnIsNull(1)) sample.fraction_done = select->ColumnDouble(1);
      samples.push_back(std::move(sample));
    }
  }
  transaction.Commit();
  return samples;
}

void JobStore::TruncateSamples(std::string_view job_id, std::int64_t count) {
  if (count < 0) {
    throw StoreError(StoreErrorCode::kInvalidArgument, "cannot truncate to a negative count");
  }
  std::lock_guard lock(mutex_);
  Transaction transaction(*db_);
  const Job job = LoadJobOrThrow(job_id);
  if (IsFinished(job.state)) {
    throw StoreError(
        StoreErrorCode::kFailedPrecondition,
        "job " + Quoted(job_id) + " is " + Name(job.state) + "; its samples are final");
  }
  if (count > job.samples_count) {
    throw StoreError(StoreErrorCode::kInvalidArgument,
                     "cannot truncate job " + Quoted(job_id) + " to " + std::to_string(count) +
                         " samples: it has " + std::to_string(job.samples_count));
  }
  {
    // A checkpoint past `count` would resume into a gap.
    auto select = db_->Prepare("SELECT samples_count FROM checkpoints WHERE job_id = :job_id");
    select->BindText(":job_id", job_id);
    if (select->Step() && select->ColumnInt64(0) > count) {
      throw StoreError(StoreErrorCode::kFailedPrecondition,
                       "job " + Quoted(job_id) + "'s checkpoint covers " +
                           std::to_string(select->ColumnInt64(0)) + " samples; truncating to " +
                           std::to_string(count) +
                           " would leave it pointing past the stored samples");
    }
  }
  {
    auto remove =
        db_->Prepare("DELETE FROM samples WHERE job_id = :job_id AND sample_index >= :count");
    remove->BindText(":job_id", job_id);
    remove->BindInt64(":count", count);
    remove->Run();
  }
  SaveSamplesCount(job_id, count);
  transaction.Commit();
}

std::vector<std::string> JobStore::JobsWithUnknownProgress() {
  std::lock_guard lock(mutex_);
  std::vector<std::string> ids;
  auto select = db_->Prepare(
      "SELECT id FROM jobs WHERE id IN (SELECT job_id FROM samples WHERE fraction_done IS NULL) "
      "ORDER BY sequence");
  while (select->Step()) ids.push_back(select->ColumnText(0));
  return ids;
}

void JobStore::FillProgress(std::string_view job_id, std::int64_t from_index,
                            const std::vector<double>& fraction_done) {
  std::lock_guard lock(mutex_);
  Transaction transaction(*db_);
  const Job job = LoadJobOrThrow(job_id);
  {
    auto update = db_->Prepare(
        "UPDATE samples SET fraction_done = :fraction_done WHERE job_id = :job_id AND "
        "sample_index = :sample_index AND fraction_done IS NULL");
    std::int64_t index = from_index;
    for (const double value : fraction_done) {
      update->BindDouble(":fraction_done", value);
      update->BindText(":job_id", job_id);
      update->BindInt64(":sample_index", index++);
      update->Run();
      update->Reset();
    }
  }
  SaveSamplesCount(job_id, job.samples_count);
  transaction.Commit();
}

// Results and checkpoints --------------------------------------------------------

void JobStore::PutResult(std::string_view job_id, std::string_view result) {
  std::lock_guard lock(mutex_);
  Transaction transaction(*db_);
  RequireRunning(LoadJobOrThrow(job_id), "a result is stored");
  auto upsert = db_->Prepare(
      "INSERT INTO results (job_id, data, updated_ms) VALUES (:job_id, :data, :now) "
      "ON CONFLICT (job_id) DO UPDATE SET data = excluded.data, updated_ms = excluded.updated_ms");
  upsert->BindText(":job_id", job_id);
  upsert->BindBlob(":data", result);
  upsert->BindInt64(":now", options_.clock());
  upsert->Run();
  transaction.Commit();
}

std::optional<Bytes> JobStore::GetResult(std::string_view job_id) {
  std::lock_guard lock(mutex_);
  Transaction transaction(*db_, Transaction::Mode::kDeferred);
  if (!LoadJob(job_id)) JobNotFound(job_id);
  std::optional<Bytes> result;
  {
    auto select = db_->Prepare("SELECT data FROM results WHERE job_id = :job_id");
    select->BindText(":job_id", job_id);
    if (select->Step()) result = select->ColumnBlob(0);
  }
  transaction.Commit();
  return result;
}

void JobStore::PutCheckpoint(std::string_view job_id, std::string_view state,
                             std::int64_t samples_count) {
  std::lock_guard lock(mutex_);
  Transaction transaction(*db_);
  const Job job = LoadJobOrThrow(job_id);
  RequireRunning(job, "a checkpoint is stored");
  if (samples_count < 0 || samples_count > job.samples_count) {
    throw StoreError(StoreErrorCode::kInvalidArgument,
                     "checkpoint of job " + Quoted(job_id) + " claims " +
                         std::to_string(samples_count) + " samples but " +
                         std::to_string(job.samples_count) +
                         " are stored; append samples before checkpointing");
  }
  auto upsert = db_->Prepare(
      "INSERT INTO checkpoints (job_id, data, samples_count, created_ms) "
      "VALUES (:job_id, :data, :samples_count, :now) "
      "ON CONFLICT (job_id) DO UPDATE SET data = excluded.data, "
      "samples_count = excluded.samples_count, created_ms = excluded.created_ms");
  upsert->BindText(":job_id", job_id);
  upsert->BindBlob(":data", state);
  upsert->BindInt64(":samples_count", samples_count);
  upsert->BindInt64(":now", options_.clock());
  upsert->Run();
  transaction.Commit();
}

std::optional<Checkpoint> JobStore::GetCheckpoint(std::string_view job_id) {
  std::lock_guard lock(mutex_);
  Transaction transaction(*db_, Transaction::Mode::kDeferred);
  if (!LoadJob(job_id)) JobNotFound(job_id);
  std::optional<Checkpoint> checkpoint;
  {
    auto select = db_->Prepare(
        "SELECT data, samples_count, created_ms FROM checkpoints WHERE job_id = :job_id");
    select->BindText(":job_id", job_id);
    if (select->Step()) {
      checkpoint =
          Checkpoint{select->ColumnBlob(0), select->ColumnInt64(1), select->ColumnInt64(2)};
    }
  }
  transaction.Commit();
  return checkpoint;
}

// Snapshots --------------------------------------------------------------------

void JobStore::PutSnapshot(std::string_view job_id, const SnapshotRecord& s) {
  std::lock_guard lock(mutex_);
  Transaction transaction(*db_);
  const Job job = LoadJobOrThrow(job_id);
  RequireRunning(job, "a snapshot is stored");
  if (s.index < 0) {
    throw StoreError(StoreErrorCode::kInvalidArgument,
                     "snapshot index " + std::to_string(s.index) + " of job " + Quoted(job_id) +
                         ": allowed >= 0");
  }
  auto upsert = db_->Prepare(
      "INSERT INTO snapshots (job_id, snapshot_index, stage, time, scheduled_time, particles, "
      "contacts, data) VALUES (:job_id, :index, :stage, :time, :scheduled, :particles, "
      ":contacts, :data) ON CONFLICT (job_id, snapshot_index) DO UPDATE SET "
      "stage = excluded.stage, time = excluded.time, scheduled_time = excluded.scheduled_time, "
      "particles = excluded.particles, contacts = excluded.contacts, data = excluded.data");
  upsert->BindText(":job_id", job_id);
  upsert->BindInt64(":index", s.index);
  upsert->BindText(":stage", s.stage);
  upsert->BindDouble(":time", s.time);
  upsert->BindDouble(":scheduled", s.scheduled_time);
  upsert->BindInt64(":particles", s.particles);
  upsert->BindInt64(":contacts", s.contacts);
  upsert->BindBlob(":data", s.data);
  upsert->Run();
  transaction.Commit();
}

std::vector<SnapshotRecord> JobStore::ListSnapshots(std::string_view job_id) {
  std::lock_guard lock(mutex_);
  Transaction transaction(*db_, Transaction::Mode::kDeferred);
  if (!LoadJob(job_id)) JobNotFound(job_id);
  std::vector<SnapshotRecord> out;
  {
    auto select = db_->Prepare(
        "SELECT snapshot_index, stage, time, scheduled_time, particles, contacts, length(data) "
        "FROM snapshots WHERE job_id = :job_id ORDER BY snapshot_index");
    select->BindText(":job_id", job_id);
    while (select->Step()) {
      SnapshotRecord r{select->ColumnInt64(0), select->ColumnText(1), select->ColumnDouble(2),
                       select->ColumnDouble(3), select->ColumnInt64(4), select->ColumnInt64(5),
                       {}};
      r.data_bytes = select->ColumnInt64(6);
      out.push_back(std::move(r));
    }
  }
  transaction.Commit();
  return out;
}

std::optional<SnapshotRecord> JobStore::GetSnapshot(std::string_view job_id, std::int64_t index) {
  std::lock_guard lock(mutex_);
  Transaction transaction(*db_, Transaction::Mode::kDeferred);
  if (!LoadJob(job_id)) JobNotFound(job_id);
  std::optional<SnapshotRecord> out;
  {
    auto select = db_->Prepare(
        "SELECT snapshot_index, stage, time, scheduled_time, particles, contacts, data "
        "FROM snapshots WHERE job_id = :job_id AND snapshot_index = :index");
    select->BindText(":job_id", job_id);
    select->BindInt64(":index", index);
    if (select->Step()) {
      out = SnapshotRecord{select->ColumnInt64(0), select->ColumnText(1), select->ColumnDouble(2),
                           select->ColumnDouble(3), select->ColumnInt64(4), select->ColumnInt64(5),
                           select->ColumnBlob(6)};
      out->data_bytes = static_cast<std::int64_t>(out->data.size());
    }
  }
  transaction.Commit();
  return out;
}

// Sweeps -----------------------------------------------------------------------

CreateSweepResult JobStore::CreateSweep(std::string_view request_id, std::string_view spec,
                                        const std::vector<Bytes>& job_specs, int priority) {
  if (job_specs.empty()) {
    throw StoreError(StoreErrorCode::kInvalidArgument, "a sweep needs at least one job");
  }
  std::lock_guard lock(mutex_);
  Transaction transaction(*db_);
  if (!request_id.empty()) {
    std::optional<std::string> existing;
    {
      auto select = db_->Prepare("SELECT id FROM sweeps WHERE request_id = :request_id");
      select->BindText(":request_id", request_id);
      if (select->Step()) existing = select->ColumnText(0);
    }
    if (existing) return CreateSweepResult{*LoadSweep(*existing), false};
  }
  Sweep sweep;
  sweep.id = options_.new_id();
  sweep.request_id = std::string(request_id);
  sweep.spec = std::string(spec);
  sweep.created_ms = options_.clock();
  sweep.sequence = NextSequence("sweeps");
  {
    auto insert = db_->Prepare(
        "INSERT INTO sweeps (id, request_id, spec, created_ms, sequence) "
        "VALUES (:id, :request_id, :spec, :created_ms, :sequence)");
    insert->BindText(":id", sweep.id);
    if (request_id.empty()) {
      insert->BindNull(":request_id");
    } else {
      insert->BindText(":request_id", request_id);
    }
    insert->BindBlob(":spec", spec);
    insert->BindInt64(":created_ms", sweep.created_ms);
    insert->BindInt64(":sequence", sweep.sequence);
    insert->Run();
  }
  for (std::size_t i = 0; i < job_specs.size(); ++i) {
    Job job;
    job.id = options_.new_id();
    job.sweep_id = sweep.id;
    job.priority = priority;
    job.spec = job_specs[i];
    job.created_ms = sweep.created_ms;
    InsertJob(job, static_cast<std::int64_t>(i));
    sweep.job_ids.push_back(job.id);
  }
  sweep.counts.queued = static_cast<std::int64_t>(job_specs.size());
  transaction.Commit();
  return CreateSweepResult{std::move(sweep), true};
}

std::optional<Sweep> JobStore::GetSweep(std::string_view id) {
  std::lock_guard lock(mutex_);
  Transaction transaction(*db_, Transaction::Mode::kDeferred);
  std::optional<Sweep> sweep = LoadSweep(id);
  transaction.Commit();
  return sweep;
}

std::optional<Sweep> JobStore::FindSweepByRequestId(std::string_view request_id) {
  if (request_id.empty()) return std::nullopt;
  std::lock_guard lock(mutex_);
  Transaction transaction(*db_, Transaction::Mode::kDeferred);
  std::optional<std::string> id;
  {
    auto select = db_->Prepare("SELECT id FROM sweeps WHERE request_id = :request_id");
    select->BindText(":request_id", request_id);
    if (select->Step()) id = select->ColumnText(0);
  }
  std::optional<Sweep> sweep = id ? LoadSweep(*id) : std::nullopt;
  transaction.Commit();
  return sweep;
}

SweepPage JobStore::ListSweeps(const ListSweepsQuery& query) {
  const int page_size = PageSize(query.page_size);
  constexpr std::string_view kScope = "sweeps";
  const PageCursor after = CursorFromToken(kScope, query.page_token);

  std::lock_guard lock(mutex_);
  Transaction transaction(*db_, Transaction::Mode::kDeferred);
  std::vector<std::string> ids;
  {
    auto select = db_->Prepare(
        "SELECT id FROM sweeps WHERE (sequence, id) > (:after_sequence, :after_id) "
        "ORDER BY sequence, id LIMIT :limit");
    select->BindInt64(":after_sequence", after.sequence);
    select->BindText(":after_id", after.id);
    select->BindInt64(":limit", std::int64_t{page_size} + 1);
    while (select->Step()) ids.push_back(select->ColumnText(0));
  }
  const bool more = ids.size() > static_cast<std::size_t>(page_size);
  if (more) ids.pop_back();
  SweepPage page;
  for (const std::string& id : ids) page.sweeps.push_back(*LoadSweep(id));
  transaction.Commit();
  if (more) {
    const Sweep& last = page.sweeps.back();
    page.next_page_token = EncodePageToken(kScope, PageCursor{last.sequence, last.id});
  }
  return page;
}

Sweep JobStore::CancelSweep(std::string_view id) {
  std::lock_guard lock(mutex_);
  Transaction transaction(*db_);
  std::vector<Job> unfinished;
  {
    auto select = db_->Prepare(SelectJobsWhere(
        "sweep_id = :sweep_id AND state IN ('QUEUED', 'RUNNING') ORDER BY sweep_index"));
    select->BindText(":sweep_id", id);
    while (select->Step()) unfinished.push_back(ReadJob(*select));
  }
  const std::int64_t now = options_.clock();
  for (Job& job : unfinished) CancelLoaded(job, now);
  std::optional<Sweep> sweep = LoadSweep(id);
  if (!sweep) SweepNotFound(id);
  transaction.Commit();
  return *std::move(sweep);
}

}  // namespace gyrocomp::server::store
