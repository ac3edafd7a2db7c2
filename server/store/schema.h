// The database schema as an ordered list of forward-only migrations.
// Migration i (counting from 1) takes a file from schema version i-1 to i;
// PRAGMA user_version holds the number applied. A released migration is never
// edited: a change to the schema is a new migration at the end of the list
// (tests/server/store/schema_test.cc keeps a frozen copy of version 1).
#pragma once

#include <span>
#include <stdexcept>
#include <string>
#include <string_view>

#include "store/sqlite_db.h"

namespace gyrocomp::server::store {

// The file was written by a newer gyrocompd, or is otherwise unusable; the
// message says what to do.
class SchemaError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The migration scripts, oldest first.
std::span<const std::string_view> Migrations();

// The version this code writes: the number of migrations.
int LatestSchemaVersion();

// PRAGMA user_version of an open file (0 for a new, empty file).
int SchemaVersion(Database& db);

// Brings the file up to LatestSchemaVersion(), one transaction per
// migration, so a crash midway leaves a file at some whole version that the
// next start continues from. Refuses (SchemaError) a file whose version is
// newer than this code knows, before changing anything.
void Migrate(Database& db);

// Applies migrations up to `version` only; for tests that need a file as an
// older release left it.
void MigrateTo(Database& db, int version);

}  // namespace gyrocomp::server::store
