#include "store/schema.h"

#include <array>
#include <cstdint>
#include <string>

namespace gyrocomp::server::store {
namespace {

// Version 1, the first released schema: jobs and what a run produces. The
// application_id ('gyrc') marks the file as ours, so another program's
// database is refused rather than migrated.
// request_id is NULL for a submit without one (UNIQUE allows many NULLs).
// States are stored by name so the file reads plainly in the sqlite3 shell
// and does not depend on any enum's numbering.
constexpr std::string_view kVersion1 = R"sql(
PRAGMA application_id = 1736012387;
CREATE TABLE jobs (
  id               TEXT PRIMARY KEY NOT NULL,
  request_id       TEXT UNIQUE,
  state            TEXT NOT NULL
                   CHECK (state IN ('QUEUED', 'RUNNING', 'SUCCEEDED', 'FAILED', 'CANCELLED')),
  priority         INTEGER NOT NULL DEFAULT 0,
  spec             BLOB NOT NULL,
  failure_reason   TEXT NOT NULL DEFAULT '',
  created_ms       INTEGER NOT NULL,
  started_ms       INTEGER,
  finished_ms      INTEGER,
  cancel_requested INTEGER NOT NULL DEFAULT 0 CHECK (cancel_requested IN (0, 1)),
  samples_count    INTEGER NOT NULL DEFAULT 0 CHECK (samples_count >= 0)
);
CREATE INDEX jobs_by_created ON jobs (created_ms, id);
CREATE INDEX jobs_by_state ON jobs (state, created_ms, id);

CREATE TABLE samples (
  job_id       TEXT NOT NULL REFERENCES jobs (id) ON DELETE CASCADE,
  sample_index INTEGER NOT NULL CHECK (sample_index >= 0),
  data         BLOB NOT NULL,
  PRIMARY KEY (job_id, sample_index)
) WITHOUT ROWID;

CREATE TABLE results (
  job_id     TEXT PRIMARY KEY NOT NULL REFERENCES jobs (id) ON DELETE CASCADE,
  data       BLOB NOT NULL,
  updated_ms INTEGER NOT NULL
);

CREATE TABLE checkpoints (
  job_id        TEXT PRIMARY KEY NOT NULL REFERENCES jobs (id) ON DELETE CASCADE,
  data          BLOB NOT NULL,
  samples_count INTEGER NOT NULL CHECK (samples_count >= 0),
  created_ms    INTEGER NOT NULL
);
)sql";

// Version 2: sweeps. Each point of a sweep is an ordinary job that points
// back to its sweep and remembers its position in it; and a partial index
// for the scheduler's "next queued job" query.
constexpr std::string_view kVersion2 = R"sql(
CREATE TABLE sweeps (
  id         TEXT PRIMARY KEY NOT NULL,
  request_id TEXT UNIQUE,
  spec       BLOB NOT NULL,
  created_ms INTEGER NOT NULL
);
CREATE INDEX sweeps_by_created ON sweeps (created_ms, id);

ALTER TABLE jobs ADD COLUMN sweep_id TEXT REFERENCES sweeps (id);
ALTER TABLE jobs ADD COLUMN sweep_index INTEGER;
CREATE INDEX jobs_by_sweep ON jobs (sweep_id, sweep_index) WHERE sweep_id IS NOT NULL;
CREATE INDEX jobs_queue ON jobs (priority DESC, created_ms, id) WHERE state = 'QUEUED';
)sql";

// Version 3: submission order. created_ms cannot order jobs submitted in
// the same millisecond (ties fell back to the random id), so each job and
// sweep gets a sequence number from a counter that only grows: a deleted
// row's number is never handed out again, which keeps page tokens (keyed by
// it) meaning the same point of a listing. Existing rows are numbered in
// the (created_ms, id) order that earlier versions listed them in.
constexpr std::string_view kVersion3 = R"sql(
CREATE TABLE sequences (
  name  TEXT PRIMARY KEY NOT NULL,
  value INTEGER NOT NULL
);

ALTER TABLE jobs ADD COLUMN sequence INTEGER NOT NULL DEFAULT 0;
UPDATE jobs SET sequence = numbered.n
  FROM (SELECT id, row_number() OVER (ORDER BY created_ms, id) AS n FROM jobs) AS numbered
  WHERE numbered.id = jobs.id;
CREATE UNIQUE INDEX jobs_by_sequence ON jobs (sequence);
CREATE INDEX jobs_by_state_sequence ON jobs (state, sequence);
DROP INDEX jobs_queue;
CREATE INDEX jobs_queue_by_sequence ON jobs (priority DESC, sequence) WHERE state = 'QUEUED';

ALTER TABLE sweeps ADD COLUMN sequence INTEGER NOT NULL DEFAULT 0;
UPDATE sweeps SET sequence = numbered.n
  FROM (SELECT id, row_number() OVER (ORDER BY created_ms, id) AS n FROM sweeps) AS numbered
  WHERE numbered.id = sweeps.id;
CREATE UNIQUE INDEX sweeps_by_sequence ON sweeps (sequence);

INSERT INTO sequences (name, value) VALUES
  ('jobs', (SELECT coalesce(max(sequence), 0) FROM jobs)),
  ('sweeps', (SELECT coalesce(max(sequence), 0) FROM sweeps));
)sql";

// Version 4: snapshots (docs/snapshots.md). One row per snapshot a run
// took, its data a serialized gyrocomp.v1.Snapshot; a resumed run takes the
// ones after its checkpoint again under the same index (they replace).
constexpr std::string_view kVersion4 = R"sql(
CREATE TABLE snapshots (
  job_id         TEXT NOT NULL REFERENCES jobs (id) ON DELETE CASCADE,
  snapshot_index INTEGER NOT NULL CHECK (snapshot_index >= 0),
  stage          TEXT NOT NULL,
  time           REAL NOT NULL,
  scheduled_time REAL NOT NULL,
  particles      INTEGER NOT NULL CHECK (particles >= 0),
  contacts       INTEGER NOT NULL CHECK (contacts >= 0),
  data           BLOB NOT NULL,
  PRIMARY KEY (job_id, snapshot_index)
) WITHOUT ROWID;
)sql";

// Version 5: progress computed once. Each sample keeps the fraction done
// its runner computed as it took it, and each job keeps a copy of its last
// sample with that fraction, so reading a job or watching it reads no other
// sample and converts no spec. Samples stored before have no fraction done
// (NULL): gyrocompd fills it in from the spec when it opens the file
// (JobStore::FillProgress); the last-sample copies are made here. The
// partial index finds those samples without a scan, and is empty after.
constexpr std::string_view kVersion5 = R"sql(
ALTER TABLE samples ADD COLUMN fraction_done REAL;
CREATE INDEX samples_unknown_progress ON samples (job_id) WHERE fraction_done IS NULL;
ALTER TABLE jobs ADD COLUMN last_sample BLOB;
ALTER TABLE jobs ADD COLUMN fraction_done REAL;
UPDATE jobs SET last_sample = (SELECT data FROM samples WHERE samples.job_id = jobs.id AND
                                      samples.sample_index = jobs.samples_count - 1);
)sql";

constexpr std::array<std::string_view, 5> kMigrations = {kVersion1, kVersion2, kVersion3,
                                                         kVersion4, kVersion5};

constexpr std::int64_t kApplicationId = 0x67797263;  // "gyrc"

// Refuses a file that some other program wrote.
void CheckOwnFile(Database& db, int version) {
  const std::int64_t application_id = db.QueryInt64("PRAGMA application_id");
  if (application_id != 0 && application_id != kApplicationId) {
    throw SchemaError(db.path() + ": not a gyrocompd database (application_id " +
                      std::to_string(application_id) + ")");
  }
  if (version == 0 && db.QueryInt64("SELECT count(*) FROM sqlite_schema") != 0) {
    throw SchemaError(db.path() + ": holds tables but no gyrocompd schema version");
  }
}

void CheckNotNewer(Database& db, int version) {
  if (version > LatestSchemaVersion()) {
    throw SchemaError(db.path() + ": database schema version " + std::to_string(version) +
                      " is newer than this gyrocompd supports (" +
                      std::to_string(LatestSchemaVersion()) + "); upgrade gyrocompd");
  }
}

}  // namespace

std::span<const std::string_view> Migrations() { return kMigrations; }

int LatestSchemaVersion() { return static_cast<int>(kMigrations.size()); }

int SchemaVersion(Database& db) { return static_cast<int>(db.QueryInt64("PRAGMA user_version")); }

void Migrate(Database& db) { MigrateTo(db, LatestSchemaVersion()); }

void MigrateTo(Database& db, int version) {
  CheckNotNewer(db, SchemaVersion(db));
  if (version < 0 || version > LatestSchemaVersion()) {
    throw std::logic_error("no schema version " + std::to_string(version));
  }
  while (true) {
    Transaction transaction(db);
    // Read again under the write lock: another process may have migrated
    // (or a newer gyrocompd written) the file since the check above.
    const int current = SchemaVersion(db);
    CheckNotNewer(db, current);
    if (current >= version) return;  // nothing written; the rollback is a no-op
    CheckOwnFile(db, current);
    db.Execute(kMigrations[static_cast<std::size_t>(current)]);
    // user_version lives in the file header, so it commits or rolls back
    // with the migration itself.
    db.Execute("PRAGMA user_version=" + std::to_string(current + 1));
    transaction.Commit();
  }
}

}  // namespace gyrocomp::server::store
