// Migrations: a fresh file is at the latest version; a file as the first
// release (version 1) left it is upgraded with its data intact; a file from
// a newer gyrocompd is refused, untouched, with a message saying what to do.
#include "store/schema.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

#include "store/job_store.h"
#include "store_test_support.h"

namespace gyrocomp::server::store {
namespace {

using ::testing::HasSubstr;

// Version 1 exactly as released. Frozen here on purpose: if schema.cc's
// migration 1 ever changes, ReleasedMigrationOneIsFrozen fails, because files
// in the field were made by this text.
constexpr std::string_view kReleasedVersion1 = R"sql(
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

// What a version-1 gyrocompd wrote: a finished job with samples and a
// result, a running job with a checkpoint, a queued job.
constexpr std::string_view kVersion1Data = R"sql(
INSERT INTO jobs (id, request_id, state, priority, spec, failure_reason, created_ms, started_ms,
                  finished_ms, cancel_requested, samples_count)
VALUES ('done', 'req-done', 'SUCCEEDED', 1, X'0A0B', '', 1000, 1100, 1900, 0, 2),
       ('running', NULL, 'RUNNING', 0, X'0C', '', 2000, 2100, NULL, 0, 3),
       ('queued', 'req-queued', 'QUEUED', 5, X'0D', '', 3000, NULL, NULL, 0, 0);
INSERT INTO samples VALUES ('done', 0, X'01'), ('done', 1, X'02'),
                           ('running', 0, X'11'), ('running', 1, X'12'), ('running', 2, X'13');
INSERT INTO results VALUES ('done', X'FF00FF', 1900);
INSERT INTO checkpoints VALUES ('running', X'C0FFEE', 2, 2500);
PRAGMA user_version = 1;
)sql";

class SchemaTest : public testing::StoreTest {
 protected:
  std::int64_t TableCount(const std::string& name) {
    return Query("SELECT count(*) FROM sqlite_schema WHERE type = 'table' AND name = '" + name +
                 "'");
  }

  void WriteVersion1File() {
    Database db(path_);
    db.Execute(kReleasedVersion1);
    db.Execute(kVersion1Data);
  }
};

TEST_F(SchemaTest, ReleasedMigrationOneIsFrozen) {
  ASSERT_GE(Migrations().size(), 1u);
  EXPECT_EQ(Migrations()[0], kReleasedVersion1);
}

TEST_F(SchemaTest, LatestVersionIsTheNumberOfMigrations) {
  EXPECT_EQ(LatestSchemaVersion(), 5);
  EXPECT_EQ(Migrations().size(), 5u);
}

TEST_F(SchemaTest, FreshFileIsAtTheLatestVersion) {
  {
    Database db(path_);
    EXPECT_EQ(SchemaVersion(db), 0);
    Migrate(db);
    EXPECT_EQ(SchemaVersion(db), LatestSchemaVersion());
    EXPECT_EQ(db.QueryInt64("PRAGMA application_id"), 0x67797263);
  }
  for (const char* table : {"jobs", "samples", "results", "checkpoints", "sweeps"}) {
    EXPECT_EQ(TableCount(table), 1) << table;
  }
  EXPECT_EQ(Query("SELECT count(*) FROM pragma_table_info('jobs') WHERE name = 'sweep_id'"), 1);
}

TEST_F(SchemaTest, MigrateTwiceIsANoOp) {
  Database db(path_);
  Migrate(db);
  Migrate(db);
  EXPECT_EQ(SchemaVersion(db), LatestSchemaVersion());
}

TEST_F(SchemaTest, JobStoreOpensAFreshFileAtTheLatestVersion) {
  Open();
  EXPECT_EQ(Query("PRAGMA user_version"), LatestSchemaVersion());
}

TEST_F(SchemaTest, MigrateToStopsAtTheGivenVersion) {
  {
    Database db(path_);
    MigrateTo(db, 1);
    EXPECT_EQ(SchemaVersion(db), 1);
  }
  EXPECT_EQ(TableCount("jobs"), 1);
  EXPECT_EQ(TableCount("sweeps"), 0);
}

TEST_F(SchemaTest, UpgradesAVersionOneFileWithItsDataIntact) {
  WriteVersion1File();
  auto store = Open();
  EXPECT_EQ(Query("PRAGMA user_version"), LatestSchemaVersion());

  const std::optional<Job> done = store->GetJob("done");
  ASSERT_TRUE(done);
  EXPECT_EQ(done->request_id, "req-done");
  EXPECT_EQ(done->state, JobState::kSucceeded);
  EXPECT_EQ(done->priority, 1);
  EXPECT_EQ(done->spec, "\x0a\x0b");
  EXPECT_EQ(done->created_ms, 1000);
  EXPECT_EQ(done->started_ms, 1100);
  EXPECT_EQ(done->finished_ms, 1900);
  EXPECT_EQ(done->samples_count, 2);
  EXPECT_EQ(done->sweep_id, std::nullopt);  // the new column reads as "no sweep"
  // Version 3 numbered the old jobs in the (created_ms, id) order they were listed in.
  EXPECT_EQ(done->sequence, 1);
  EXPECT_EQ(store->GetJob("running")->sequence, 2);
  EXPECT_EQ(store->GetJob("queued")->sequence, 3);
  EXPECT_EQ(store->ReadSamples("done", 0, 10), (std::vector<Bytes>{"\x01", "\x02"}));
  EXPECT_EQ(store->GetResult("done"), Bytes("\xff\x00\xff", 3));

  const std::optional<Checkpoint> checkpoint = store->GetCheckpoint("running");
  ASSERT_TRUE(checkpoint);
  EXPECT_EQ(*checkpoint, (Checkpoint{"\xc0\xff\xee", 2, 2500}));

  // The old jobs take part in everything the new version does.
  EXPECT_EQ(store->CreateJob("req-queued", "other").created, false);
  EXPECT_EQ(store->NextQueued()->id, "queued");
  EXPECT_EQ(store->RecoverAfterCrash(), std::vector<std::string>{"running"});
  EXPECT_EQ(store->ListJobs({}).jobs.size(), 3u);
  const CreateSweepResult sweep = store->CreateSweep("sweep", "s", {"a", "b"});
  EXPECT_TRUE(sweep.created);
  EXPECT_EQ(store->ListJobs(testing::JobsQuery(0, std::nullopt, sweep.sweep.id)).jobs.size(), 2u);
  EXPECT_EQ(store->GetJob(sweep.sweep.job_ids[0])->sequence, 4);  // the counter went on from 3
}

// What a version-2 gyrocompd wrote: a sweep of two points and two plain
// jobs, three of them in one millisecond with ids in no particular order.
constexpr std::string_view kVersion2Data = R"sql(
INSERT INTO sweeps (id, request_id, spec, created_ms)
VALUES ('sweep-b', 'req-sweep', X'5A', 500), ('sweep-a', NULL, X'5B', 500);
INSERT INTO jobs (id, request_id, state, priority, spec, created_ms, samples_count, sweep_id,
                  sweep_index)
VALUES ('zeta', 'req-zeta', 'QUEUED', 0, X'01', 1000, 0, NULL, NULL),
       ('alpha', NULL, 'QUEUED', 0, X'02', 1000, 0, NULL, NULL),
       ('point-1', NULL, 'SUCCEEDED', 2, X'03', 500, 1, 'sweep-b', 1),
       ('point-0', NULL, 'QUEUED', 2, X'04', 500, 0, 'sweep-b', 0);
INSERT INTO samples VALUES ('point-1', 0, X'AA');
)sql";

TEST_F(SchemaTest, UpgradesAVersionTwoFileWithItsDataIntact) {
  {
    Database db(path_);
    MigrateTo(db, 2);
    db.Execute(kVersion2Data);
  }
  auto store = Open();
  EXPECT_EQ(Query("PRAGMA user_version"), LatestSchemaVersion());

  // Numbered in (created_ms, id) order: the order version 2 listed them in.
  std::vector<std::string> listed;
  for (const Job& job : store->ListJobs({}).jobs) listed.push_back(job.id);
  EXPECT_EQ(listed, (std::vector<std::string>{"point-0", "point-1", "alpha", "zeta"}));
  EXPECT_EQ(store->GetJob("zeta")->sequence, 4);
  EXPECT_EQ(store->GetJob("zeta")->request_id, "req-zeta");
  EXPECT_EQ(store->ReadSamples("point-1", 0, 10), std::vector<Bytes>{"\xaa"});

  const std::optional<Sweep> sweep = store->GetSweep("sweep-b");
  ASSERT_TRUE(sweep);
  EXPECT_EQ(sweep->job_ids, (std::vector<std::string>{"point-0", "point-1"}));
  EXPECT_EQ(sweep->counts.queued, 1);
  EXPECT_EQ(sweep->counts.succeeded, 1);
  EXPECT_EQ(sweep->sequence, 2);  // after sweep-a, which shares its millisecond
  EXPECT_EQ(store->CreateSweep("req-sweep", "x", {"y"}).created, false);

  // New rows continue both counters; the queue is by priority, then sequence.
  EXPECT_EQ(store->CreateJob("", "new").job.sequence, 5);
  EXPECT_EQ(store->CreateSweep("", "s", {"p"}).sweep.sequence, 3);
  EXPECT_EQ(store->NextQueued()->id, "point-0");
  store->TransitionJob("point-0", JobState::kQueued, JobState::kRunning);
  EXPECT_EQ(store->NextQueued()->id, "alpha");
}

// What a version-4 gyrocompd wrote: a finished job and a running one with
// samples (no fraction done yet), a queued one without.
constexpr std::string_view kVersion4Data = R"sql(
INSERT INTO jobs (id, request_id, state, priority, spec, created_ms, samples_count, sequence)
VALUES ('done', NULL, 'SUCCEEDED', 0, X'01', 1000, 2, 1),
       ('running', NULL, 'RUNNING', 0, X'02', 2000, 3, 2),
       ('queued', NULL, 'QUEUED', 0, X'03', 3000, 0, 3);
INSERT INTO samples VALUES ('done', 0, X'D0'), ('done', 1, X'D1'),
                           ('running', 0, X'A0'), ('running', 1, X'A1'), ('running', 2, X'A2');
UPDATE sequences SET value = 3 WHERE name = 'jobs';
)sql";

TEST_F(SchemaTest, UpgradesAVersionFourFileWithItsSamplesAndTheirProgressToFillIn) {
  {
    Database db(path_);
    MigrateTo(db, 4);
    db.Execute(kVersion4Data);
  }
  auto store = Open();
  EXPECT_EQ(Query("PRAGMA user_version"), LatestSchemaVersion());

  // Each job's row holds a copy of its last sample; no fraction done is known yet.
  EXPECT_EQ(store->GetJob("done")->last_sample, Bytes("\xd1"));
  EXPECT_EQ(store->GetJob("running")->last_sample, Bytes("\xa2"));
  EXPECT_EQ(store->GetJob("queued")->last_sample, Bytes());
  EXPECT_EQ(store->GetJob("running")->fraction_done, std::nullopt);
  EXPECT_EQ(store->ReadSamples("running", 0, 10), (std::vector<Bytes>{"\xa0", "\xa1", "\xa2"}));
  EXPECT_EQ(store->JobsWithUnknownProgress(), (std::vector<std::string>{"done", "running"}));

  // Filling in keeps the bytes and sets the fractions, the row's included.
  store->FillProgress("done", 0, {0.25, 1.0});
  store->FillProgress("running", 1, {0.5, 0.75});
  EXPECT_EQ(store->ReadSamplesWithProgress("done", 0, 10),
            (std::vector<Sample>{{"\xd0", 0.25}, {"\xd1", 1.0}}));
  EXPECT_EQ(store->GetJob("done")->fraction_done, 1.0);
  EXPECT_EQ(store->GetJob("running")->fraction_done, 0.75);
  EXPECT_EQ(store->JobsWithUnknownProgress(), std::vector<std::string>{"running"});  // sample 0
  store->FillProgress("running", 0, {0.0, 0.9, 0.9});  // known ones stay as they are
  EXPECT_EQ(store->ReadSamplesWithProgress("running", 0, 10),
            (std::vector<Sample>{{"\xa0", 0.0}, {"\xa1", 0.5}, {"\xa2", 0.75}}));
  EXPECT_TRUE(store->JobsWithUnknownProgress().empty());

  // The running job goes on: new samples bring their own fraction done.
  EXPECT_EQ(store->AppendSamplesWithProgress("running", 3, {{"\xa3", 0.8}}), 4);
  EXPECT_EQ(store->GetJob("running")->last_sample, Bytes("\xa3"));
  EXPECT_EQ(store->GetJob("running")->fraction_done, 0.8);
}

TEST_F(SchemaTest, RefusesAFileFromANewerGyrocompd) {
  {
    Database db(path_);
    Migrate(db);
    db.Execute("PRAGMA user_version = 6");
  }
  try {
    Open();
    FAIL() << "opened a newer file";
  } catch (const SchemaError& error) {
    EXPECT_THAT(error.what(),
                HasSubstr("database schema version 6 is newer than this gyrocompd supports (5); "
                          "upgrade gyrocompd"));
    EXPECT_THAT(error.what(), HasSubstr(path_));
  }
  EXPECT_EQ(Query("PRAGMA user_version"), 6);  // left as it was
}

TEST_F(SchemaTest, RefusesAnotherProgramsDatabase) {
  {
    Database db(path_);
    db.Execute("CREATE TABLE accounts (id INTEGER)");
  }
  EXPECT_THROW(Open(), SchemaError);
  EXPECT_EQ(TableCount("jobs"), 0);

  testing::TempDir other_dir;
  const std::string other = other_dir.File("other.db");
  { Database(other).Execute("PRAGMA application_id = 42"); }
  try {
    JobStore store(other, Options());
    FAIL();
  } catch (const SchemaError& error) {
    EXPECT_THAT(error.what(), HasSubstr("not a gyrocompd database"));
  }
}

TEST_F(SchemaTest, AFailedMigrationLeavesTheFileAtTheVersionBefore) {
  WriteVersion1File();
  // Something in the way of migration 2: it must fail as a whole.
  { Database(path_).Execute("CREATE INDEX sweeps_by_created ON jobs (created_ms)"); }
  EXPECT_THROW(Open(), SqliteError);
  EXPECT_EQ(Query("PRAGMA user_version"), 1);
  EXPECT_EQ(TableCount("sweeps"), 0);
  EXPECT_EQ(Query("SELECT count(*) FROM pragma_table_info('jobs') WHERE name = 'sweep_id'"), 0);
  EXPECT_EQ(Query("SELECT count(*) FROM jobs"), 3);
}

}  // namespace
}  // namespace gyrocomp::server::store
