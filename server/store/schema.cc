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

constexpr std::array<std::string_view, 2> kMigrations = {kVersion1, kVersion2};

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
