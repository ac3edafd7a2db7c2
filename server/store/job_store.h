// JobStore: gyrocompd's durable state in one SQLite file — jobs and their
// state machine, the samples each run streams, partial and final results,
// checkpoints to resume from after a crash, and sweeps.
//
// Every write is one transaction (BEGIN IMMEDIATE ... COMMIT), so each call
// either happens entirely or not at all, and a kill -9 at any instant leaves
// the file as of the last completed call.
//
// Errors: StoreError for the caller's mistakes (unknown id, refused
// transition, sample gap, bad page token), each with a code that maps to a
// canonical gRPC status; SqliteError when the database itself fails;
// SchemaError at open for a file this build cannot use.
//
// Threads: a JobStore is safe to call from any number of threads; a mutex
// serializes calls on its one connection. For reads that must not queue
// behind writes (watchers reading samples while workers append them), open
// one JobStore per thread on the same file: in WAL mode readers and the
// writer proceed concurrently, readers see the last committed state, and
// writers take turns on the write lock, waiting up to the busy timeout.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "store/job_state.h"
#include "store/records.h"
#include "store/sqlite_db.h"
#include "store/store_error.h"

namespace gyrocomp::server::store {

// Unix time in milliseconds from the system clock.
std::int64_t SystemClockMs();
// A generator of random 128-bit ids as 32 hex digits.
std::function<std::string()> RandomIdGenerator();

struct JobStoreOptions {
  DatabaseOptions database;
  // Injected so that tests get reproducible times and ids.
  std::function<std::int64_t()> clock = SystemClockMs;  // unix ms
  std::function<std::string()> new_id = RandomIdGenerator();
  // List calls: page_size 0 means the default; larger sizes are capped.
  int default_page_size = 50;
  int max_page_size = 1000;
};

struct CreateJobResult {
  Job job;
  bool created = false;  // false: the request_id was seen before; `job` is that job
};

struct CreateSweepResult {
  Sweep sweep;
  bool created = false;  // false: the request_id was seen before; `sweep` is that sweep
};

struct ListJobsQuery {
  int page_size = 0;
  std::string page_token;  // empty: the first page
  std::optional<JobState> state;
  std::optional<std::string> sweep_id;
  // > 0: end the page early (with a next_page_token) before the specs on it
  // would pass this many bytes, so a page of large specs stays bounded in
  // memory and on the wire. A page always holds at least one job.
  std::int64_t max_spec_bytes = 0;
};

struct JobPage {
  std::vector<Job> jobs;        // in submission order (Job::sequence)
  std::string next_page_token;  // empty: this is the last page
};

struct ListSweepsQuery {
  int page_size = 0;
  std::string page_token;
};

struct SweepPage {
  std::vector<Sweep> sweeps;  // in submission order (Sweep::sequence)
  std::string next_page_token;
};

class JobStore {
 public:
  // Opens (creating if needed) and migrates the file. Throws SchemaError for
  // a file written by a newer gyrocompd.
  explicit JobStore(const std::string& path, JobStoreOptions options);
  // The default options. (Not a default argument: GCC 12 then warns, wrongly,
  // of an uninitialized std::function in the options at every caller.)
  explicit JobStore(const std::string& path);
  ~JobStore();
  JobStore(const JobStore&) = delete;
  JobStore& operator=(const JobStore&) = delete;

  // Jobs ---------------------------------------------------------------------

  // A new QUEUED job, or, if a job with this non-empty request_id exists,
  // that job unchanged (a retried submit is idempotent). An empty request_id
  // always creates. sweep_id, if set, must name an existing sweep.
  CreateJobResult CreateJob(std::string_view request_id, std::string_view spec, int priority = 0,
                            const std::optional<std::string>& sweep_id = std::nullopt);
  std::optional<Job> GetJob(std::string_view id);
  // The job created with this request_id, if any (nullopt for an empty one),
  // without creating: lets a caller answer a retried submit before checking
  // limits that only a new job must pass.
  std::optional<Job> FindJobByRequestId(std::string_view request_id);
  // Jobs in `state` (all jobs for nullopt), counted exactly in one query.
  std::int64_t CountJobs(std::optional<JobState> state = std::nullopt);
  // A page of jobs in submission order. A page token from a gyrocompd
  // before schema version 3 is refused with kInvalidArgument (page_token.h).
  JobPage ListJobs(const ListJobsQuery& query);

  // Moves a job from `from` to `to`, atomically checking that it is in
  // `from` (so two workers cannot both claim one queued job). Refuses
  // transitions outside the state machine (job_state.h). `reason` is
  // required for FAILED and kept as failure_reason for FAILED or CANCELLED.
  // RUNNING stamps started_ms the first time; a final state stamps finished_ms.
  Job TransitionJob(std::string_view id, JobState from, JobState to, std::string_view reason = {});

  // Cancellation is cooperative: a QUEUED job is CANCELLED at once (no one is
  // running it); a RUNNING job gets cancel_requested and its runner moves it
  // to CANCELLED when it next checks; a finished job is returned unchanged.
  Job RequestCancel(std::string_view id);

  // Removes a finished job with its samples, result and checkpoint.
  void DeleteJob(std::string_view id);

  // The job the scheduler should run next: QUEUED, not cancel_requested,
  // highest priority first, then the first submitted (Job::sequence).
  std::optional<Job> NextQueued();
  // The first queued job in that order that `accept` takes (e.g. a worker
  // of 2 MPI ranks takes only jobs of 2 ranks), or nullopt.
  std::optional<Job> NextQueued(const std::function<bool(const Job&)>& accept);

  // At daemon start, before any worker: every job left RUNNING by a crash
  // goes back to QUEUED with its checkpoint kept, to resume from it; returns
  // their ids. One whose cancel had been requested is CANCELLED instead, so
  // an acknowledged cancel survives the crash.
  std::vector<std::string> RecoverAfterCrash();

  // Samples ------------------------------------------------------------------

  // Appends a batch in one transaction. first_index must equal the job's
  // samples_count (no gaps, no duplicates); the job must be RUNNING. The
  // job's row takes the last one's bytes and fraction done (Job::last_sample).
  // Returns the new samples_count.
  std::int64_t AppendSamplesWithProgress(std::string_view job_id, std::int64_t first_index,
                                         const std::vector<Sample>& samples);
  // The same with each fraction done not known (tests of the store's own rules).
  std::int64_t AppendSamples(std::string_view job_id, std::int64_t first_index,
                             const std::vector<Bytes>& samples);
  // Up to `limit` samples starting at from_index (fewer at the end).
  std::vector<Bytes> ReadSamples(std::string_view job_id, std::int64_t from_index,
                                 std::int64_t limit);
  // The same with each sample's fraction done.
  std::vector<Sample> ReadSamplesWithProgress(std::string_view job_id, std::int64_t from_index,
                                              std::int64_t limit);
  // Drops the samples from index `count` on. A resumed run calls it with
  // its checkpoint's samples_count, then re-emits those samples itself.
  void TruncateSamples(std::string_view job_id, std::int64_t count);

  // Filling in what files before schema version 5 lack: the jobs with a
  // sample whose fraction done is not known, and the fraction done of the
  // job's samples from `from_index` on (any state: the samples' bytes stay
  // as they are; a sample whose fraction done is known keeps it).
  std::vector<std::string> JobsWithUnknownProgress();
  void FillProgress(std::string_view job_id, std::int64_t from_index,
                    const std::vector<double>& fraction_done);

  // Results and checkpoints --------------------------------------------------

  // One result per job, replaceable while the job is RUNNING (partial
  // results); frozen once it is finished. A runner stores its final result
  // and then makes the transition; a crash between the two reruns the job.
  void PutResult(std::string_view job_id, std::string_view result);
  std::optional<Bytes> GetResult(std::string_view job_id);

  // One checkpoint per RUNNING job, replaced atomically. samples_count must
  // not exceed the samples stored: flush samples before checkpointing.
  void PutCheckpoint(std::string_view job_id, std::string_view state, std::int64_t samples_count);
  std::optional<Checkpoint> GetCheckpoint(std::string_view job_id);

  // Snapshots ----------------------------------------------------------------

  // Stores one snapshot of a RUNNING job, replacing one of the same index (a
  // resumed run takes the snapshots after its checkpoint again).
  void PutSnapshot(std::string_view job_id, const SnapshotRecord& snapshot);
  // The job's snapshots in index order, without their data (NOT_FOUND for no such job).
  std::vector<SnapshotRecord> ListSnapshots(std::string_view job_id);
  // One snapshot with its data; nullopt if the job has none of that index.
  std::optional<SnapshotRecord> GetSnapshot(std::string_view job_id, std::int64_t index);

  // Sweeps -------------------------------------------------------------------

  // The sweep and one QUEUED job per spec, all in one transaction; or the
  // existing sweep if this non-empty request_id was seen before.
  CreateSweepResult CreateSweep(std::string_view request_id, std::string_view spec,
                                const std::vector<Bytes>& job_specs, int priority = 0);
  std::optional<Sweep> GetSweep(std::string_view id);
  // The sweep created with this request_id, if any (nullopt for an empty
  // one), without creating: as FindJobByRequestId.
  std::optional<Sweep> FindSweepByRequestId(std::string_view request_id);
  SweepPage ListSweeps(const ListSweepsQuery& query);
  // RequestCancel on every unfinished job of the sweep, in one transaction.
  Sweep CancelSweep(std::string_view id);

 private:
  std::optional<Job> LoadJob(std::string_view id);
  Job LoadJobOrThrow(std::string_view id);
  void SaveJobState(const Job& job);
  // samples_count, and the row's copy of the last sample (Job::last_sample).
  void SaveSamplesCount(std::string_view job_id, std::int64_t samples_count);
  // The next number of the named counter (table `sequences`).
  std::int64_t NextSequence(std::string_view name);
  // Sets job.sequence.
  void InsertJob(Job& job, std::optional<std::int64_t> sweep_index);
  void CancelLoaded(Job& job, std::int64_t now);
  std::optional<Sweep> LoadSweep(std::string_view id);
  int PageSize(int requested) const;

  JobStoreOptions options_;
  std::mutex mutex_;
  std::unique_ptr<Database> db_;
};

}  // namespace gyrocomp::server::store
