// The SQLite layer: pragmas checked at open, statements cached and reset,
// errors that carry the message and the SQL, transactions that roll back
// unless committed.
#include "store/sqlite_db.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <fstream>
#include <stdexcept>
#include <string>

#include "store_test_support.h"

namespace gyrocomp::server::store {
namespace {

using ::testing::HasSubstr;
using testing::TempDir;

class SqliteDbTest : public ::testing::Test {
 protected:
  TempDir dir_;
  std::string path_ = dir_.File("test.db");
};

TEST_F(SqliteDbTest, OpenSetsAndChecksPragmas) {
  Database db(path_);
  EXPECT_EQ(db.QueryText("PRAGMA journal_mode"), "wal");
  EXPECT_EQ(db.QueryInt64("PRAGMA foreign_keys"), 1);
  EXPECT_EQ(db.QueryInt64("PRAGMA synchronous"), 2);  // FULL, the default
  EXPECT_EQ(db.QueryInt64("PRAGMA busy_timeout"), 5000);
}

TEST_F(SqliteDbTest, OptionsChooseSynchronousAndBusyTimeout) {
  DatabaseOptions options;
  options.synchronous = Synchronous::kNormal;
  options.busy_timeout_ms = 1234;
  Database db(path_, options);
  EXPECT_EQ(db.QueryInt64("PRAGMA synchronous"), 1);
  EXPECT_EQ(db.QueryInt64("PRAGMA busy_timeout"), 1234);
}

TEST_F(SqliteDbTest, WalIsPersistentInTheFile) {
  { Database db(path_); }
  // A plain connection without our pragmas still finds the file in WAL mode.
  sqlite3* raw = nullptr;
  ASSERT_EQ(sqlite3_open_v2(path_.c_str(), &raw, SQLITE_OPEN_READONLY, nullptr), SQLITE_OK);
  sqlite3_stmt* statement = nullptr;
  ASSERT_EQ(sqlite3_prepare_v2(raw, "PRAGMA journal_mode", -1, &statement, nullptr), SQLITE_OK);
  ASSERT_EQ(sqlite3_step(statement), SQLITE_ROW);
  EXPECT_STREQ(reinterpret_cast<const char*>(sqlite3_column_text(statement, 0)), "wal");
  sqlite3_finalize(statement);
  sqlite3_close(raw);
}

TEST_F(SqliteDbTest, RefusesADatabaseThatCannotUseWal) {
  // An in-memory database has no WAL; the open must say so, not carry on.
  try {
    Database db(":memory:");
    FAIL() << "opened without WAL";
  } catch (const SqliteError& error) {
    EXPECT_THAT(error.what(), HasSubstr("not 'wal'"));
    EXPECT_THAT(error.sql(), HasSubstr("journal_mode"));
  }
}

TEST_F(SqliteDbTest, RefusesAMissingFileWhenNotCreating) {
  DatabaseOptions options;
  options.create = false;
  EXPECT_THROW(Database(dir_.File("missing.db"), options), SqliteError);
}

TEST_F(SqliteDbTest, RefusesAFileThatIsNotADatabase) {
  std::ofstream(path_) << "this is not an SQLite file, it is just some text long enough";
  try {
    Database db(path_);
    FAIL() << "opened a text file";
  } catch (const SqliteError& error) {
    EXPECT_EQ(error.code(), SQLITE_NOTADB);
  }
}

TEST_F(SqliteDbTest, StatementBindsByIndexAndNameAndReadsColumns) {
  Database db(path_);
  db.Execute("CREATE TABLE t (i INTEGER, s TEXT, b BLOB, n TEXT)");
  {
    auto insert = db.Prepare("INSERT INTO t VALUES (?1, :s, :b, :n)");
    insert->BindInt64(1, -42);
    insert->BindText(":s", "text");
    insert->BindBlob(":b", std::string("a\0b", 3));  // embedded NUL survives
    insert->BindNull(":n");
    insert->Run();
  }
  auto select = db.Prepare("SELECT i, s, b, n FROM t");
  ASSERT_TRUE(select->Step());
  EXPECT_EQ(select->ColumnInt64(0), -42);
  EXPECT_EQ(select->ColumnText(1), "text");
  EXPECT_EQ(select->ColumnBlob(2), std::string("a\0b", 3));
  EXPECT_TRUE(select->ColumnIsNull(3));
  EXPECT_FALSE(select->ColumnIsNull(2));
  EXPECT_FALSE(select->Step());
}

TEST_F(SqliteDbTest, EmptyBlobIsNotNull) {
  Database db(path_);
  db.Execute("CREATE TABLE t (b BLOB NOT NULL)");
  auto insert = db.Prepare("INSERT INTO t VALUES (:b)");
  insert->BindBlob(":b", std::string_view());
  insert->Run();
  EXPECT_EQ(db.QueryInt64("SELECT length(b) FROM t WHERE b IS NOT NULL"), 0);
}

TEST_F(SqliteDbTest, UnknownParameterNameIsAProgrammingError) {
  Database db(path_);
  auto select = db.Prepare("SELECT :a");
  EXPECT_THROW(select->BindInt64(":b", 1), std::logic_error);
}

TEST_F(SqliteDbTest, StatementIsPreparedOnceAndResetAfterUse) {
  Database db(path_);
  db.Execute("CREATE TABLE t (i INTEGER); INSERT INTO t VALUES (1), (2), (3)");
  const Statement* first = nullptr;
  {
    auto select = db.Prepare("SELECT i FROM t ORDER BY i");
    first = &*select;
    ASSERT_TRUE(select->Step());  // left half-read on purpose
    EXPECT_EQ(select->ColumnInt64(0), 1);
  }
  auto again = db.Prepare("SELECT i FROM t ORDER BY i");
  EXPECT_EQ(&*again, first);  // the cached statement, not a new one
  ASSERT_TRUE(again->Step());
  EXPECT_EQ(again->ColumnInt64(0), 1);  // reset: it starts over
}

TEST_F(SqliteDbTest, BindingsAreClearedOnReset) {
  Database db(path_);
  {
    auto select = db.Prepare("SELECT :v");
    select->BindInt64(":v", 7);
  }
  auto select = db.Prepare("SELECT :v");
  ASSERT_TRUE(select->Step());
  EXPECT_TRUE(select->ColumnIsNull(0));
}

TEST_F(SqliteDbTest, NestedUseOfOneStatementIsRefused) {
  Database db(path_);
  auto outer = db.Prepare("SELECT 1");
  EXPECT_THROW(db.Prepare("SELECT 1"), std::logic_error);
}

TEST_F(SqliteDbTest, OneStatementPerPrepare) {
  Database db(path_);
  EXPECT_THROW(db.Prepare("SELECT 1; SELECT 2"), std::logic_error);
  EXPECT_NO_THROW(db.Prepare("SELECT 1;"));
}

TEST_F(SqliteDbTest, ErrorsCarryTheMessageAndTheSql) {
  Database db(path_);
  try {
    db.Prepare("SELEC 1");
    FAIL();
  } catch (const SqliteError& error) {
    EXPECT_EQ(error.code(), SQLITE_ERROR);
    EXPECT_EQ(error.sql(), "SELEC 1");
    EXPECT_THAT(error.what(), HasSubstr("syntax error"));
    EXPECT_THAT(error.what(), HasSubstr("SELEC 1"));
  }
  db.Execute("CREATE TABLE t (i INTEGER PRIMARY KEY)");
  auto insert = db.Prepare("INSERT INTO t VALUES (1)");
  insert->Run();
  insert->Reset();
  try {
    insert->Run();
    FAIL();
  } catch (const SqliteError& error) {
    EXPECT_EQ(error.code(), SQLITE_CONSTRAINT_PRIMARYKEY);  // extended codes are on
    EXPECT_THAT(error.what(), HasSubstr("UNIQUE constraint failed: t.i"));
  }
}

TEST_F(SqliteDbTest, ExecuteErrorsCarryTheScript) {
  Database db(path_);
  try {
    db.Execute("CREATE TABLE t (i); CREATE TABLE t (i)");
    FAIL();
  } catch (const SqliteError& error) {
    EXPECT_THAT(error.what(), HasSubstr("table t already exists"));
    EXPECT_THAT(error.sql(), HasSubstr("CREATE TABLE t"));
  }
}

TEST_F(SqliteDbTest, CommittedTransactionIsKept) {
  Database db(path_);
  db.Execute("CREATE TABLE t (i INTEGER)");
  {
    Transaction transaction(db);
    EXPECT_TRUE(db.InTransaction());
    db.Execute("INSERT INTO t VALUES (1)");
    transaction.Commit();
  }
  EXPECT_FALSE(db.InTransaction());
  EXPECT_EQ(Database(path_).QueryInt64("SELECT count(*) FROM t"), 1);
}

TEST_F(SqliteDbTest, TransactionRolledBackOnExceptionLeavesNothing) {
  Database db(path_);
  db.Execute("CREATE TABLE t (i INTEGER)");
  try {
    Transaction transaction(db);
    db.Execute("INSERT INTO t VALUES (1)");
    db.Execute("INSERT INTO t VALUES (2)");
    throw std::runtime_error("failure between the writes and the commit");
  } catch (const std::runtime_error&) {
  }
  EXPECT_FALSE(db.InTransaction());
  EXPECT_EQ(db.QueryInt64("SELECT count(*) FROM t"), 0);
  EXPECT_EQ(Database(path_).QueryInt64("SELECT count(*) FROM t"), 0);
}

TEST_F(SqliteDbTest, TransactionWithoutCommitRollsBack) {
  Database db(path_);
  db.Execute("CREATE TABLE t (i INTEGER)");
  {
    Transaction transaction(db);
    db.Execute("INSERT INTO t VALUES (1)");
  }
  EXPECT_EQ(db.QueryInt64("SELECT count(*) FROM t"), 0);
}

TEST_F(SqliteDbTest, NestedTransactionIsRefused) {
  Database db(path_);
  Transaction outer(db);
  EXPECT_THROW(Transaction inner(db), std::logic_error);
}

TEST_F(SqliteDbTest, ImmediateTransactionTakesTheWriteLock) {
  Database first(path_);
  first.Execute("CREATE TABLE t (i INTEGER); INSERT INTO t VALUES (1)");
  DatabaseOptions impatient;
  impatient.busy_timeout_ms = 50;
  Database second(path_, impatient);
  Transaction holding(first);
  first.Execute("INSERT INTO t VALUES (2)");
  try {
    Transaction waiting(second);
    FAIL() << "two write transactions at once";
  } catch (const SqliteError& error) {
    EXPECT_EQ(error.code() & 0xff, SQLITE_BUSY);
  }
  // A reader is not blocked by the writer (WAL) and sees the last commit.
  EXPECT_EQ(second.QueryInt64("SELECT count(*) FROM t"), 1);
}

TEST_F(SqliteDbTest, ForeignKeysAreEnforced) {
  Database db(path_);
  db.Execute(
      "CREATE TABLE parent (id INTEGER PRIMARY KEY);"
      "CREATE TABLE child (parent_id INTEGER REFERENCES parent (id) ON DELETE CASCADE)");
  EXPECT_THROW(db.Execute("INSERT INTO child VALUES (1)"), SqliteError);
  db.Execute("INSERT INTO parent VALUES (1); INSERT INTO child VALUES (1); DELETE FROM parent");
  EXPECT_EQ(db.QueryInt64("SELECT count(*) FROM child"), 0);
}

}  // namespace
}  // namespace gyrocomp::server::store
