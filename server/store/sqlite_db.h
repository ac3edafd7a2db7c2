// A thin RAII layer over the SQLite C API, in the manner of Chromium's sql/
// and Bitcoin Core's wallet/sqlite.cpp: a connection that checks its pragmas
// at open, statements prepared once per connection and reset after each use,
// and transactions that roll back unless committed. Every failure throws a
// SqliteError carrying SQLite's message and the SQL that failed.
//
// Not thread-safe: a Database and its statements are used by one thread at a
// time (JobStore serializes access with its own mutex).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <unordered_map>

// Forward declarations keep <sqlite3.h> out of every includer.
struct sqlite3;
struct sqlite3_stmt;

namespace gyrocomp::server::store {

class SqliteError : public std::runtime_error {
 public:
  SqliteError(int code, std::string_view message, std::string_view sql);

  int code() const { return code_; }  // the extended result code, e.g. SQLITE_BUSY
  const std::string& sql() const { return sql_; }

 private:
  int code_;
  std::string sql_;
};

// SQLITE_FULL (the disk, or the database's page limit): more room would let
// the same write succeed.
bool IsStoreFull(const SqliteError& error);

// The PRAGMA synchronous levels that are safe with WAL.
enum class Synchronous { kNormal = 1, kFull = 2 };

struct DatabaseOptions {
  // How long a connection waits for another connection's write lock before
  // failing with SQLITE_BUSY. Writers hold it for one short transaction (a
  // sample batch, a checkpoint), so a few seconds is ample headroom.
  int busy_timeout_ms = 5000;
  // FULL fsyncs the WAL at every commit, so a commit survives power loss and
  // OS crashes, not only kill -9 (which NORMAL already survives). Our commit
  // rate is low (batched samples, a checkpoint every few minutes), so the
  // fsync costs little and a result reported as stored stays stored.
  Synchronous synchronous = Synchronous::kFull;
  // false: fail instead of creating a missing file.
  bool create = true;
  // Tests only: called before each write transaction begins; a fault it
  // throws (a SqliteError with SQLITE_FULL, say) fails that write as a full
  // disk would, on demand, without filling a real one.
  std::function<void()> write_fault;
};

// One prepared statement. Bind parameters are numbered from 1 (SQLite's
// convention) or named (":name"); columns are numbered from 0.
class Statement {
 public:
  Statement(sqlite3* db, std::string_view sql);
  ~Statement();
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  void BindInt64(int index, std::int64_t value);
  void BindDouble(int index, double value);
  void BindText(int index, std::string_view value);
  void BindBlob(int index, std::string_view bytes);
  void BindNull(int index);
  void BindInt64(const char* name, std::int64_t value) { BindInt64(ParameterIndex(name), value); }
  void BindDouble(const char* name, double value) { BindDouble(ParameterIndex(name), value); }
  void BindText(const char* name, std::string_view value) { BindText(ParameterIndex(name), value); }
  void BindBlob(const char* name, std::string_view bytes) { BindBlob(ParameterIndex(name), bytes); }
  void BindNull(const char* name) { BindNull(ParameterIndex(name)); }
  // Throws std::logic_error for a name the SQL does not contain.
  int ParameterIndex(const char* name) const;

  // true: a row is ready for the column getters; false: the statement is done.
  bool Step();
  // Runs a statement that returns no rows (INSERT, UPDATE, DELETE, DDL).
  void Run();

  bool ColumnIsNull(int column) const;
  std::int64_t ColumnInt64(int column) const;
  double ColumnDouble(int column) const;
  std::string ColumnText(int column) const;
  std::string ColumnBlob(int column) const;

  // Back to the start with no bindings, ready for reuse.
  void Reset();

  const std::string& sql() const { return sql_; }

 private:
  friend class Database;
  friend class ScopedStatement;
  [[noreturn]] void Fail(int code) const;
  void CheckBind(int code) const;

  sqlite3* db_;
  sqlite3_stmt* statement_ = nullptr;
  std::string sql_;
  bool checked_out_ = false;  // a ScopedStatement holds it
};

// A statement borrowed from its Database's cache. It is reset (bindings
// cleared, any read snapshot released) when this goes out of scope, so a
// half-read SELECT never pins an old WAL snapshot.
class ScopedStatement {
 public:
  explicit ScopedStatement(Statement* statement);
  ~ScopedStatement();
  ScopedStatement(ScopedStatement&& other) noexcept;
  ScopedStatement(const ScopedStatement&) = delete;
  ScopedStatement& operator=(const ScopedStatement&) = delete;
  ScopedStatement& operator=(ScopedStatement&&) = delete;

  Statement* operator->() const { return statement_; }
  Statement& operator*() const { return *statement_; }

 private:
  Statement* statement_;
};

class Database {
 public:
  // Opens (or creates) the file, then sets and checks the pragmas: WAL,
  // foreign keys on, the synchronous level, the busy timeout. Throws
  // SqliteError if the file cannot be opened or a pragma does not take.
  Database(const std::string& path, const DatabaseOptions& options);
  // The default options (an overload, not a default argument: see JobStore).
  explicit Database(const std::string& path);
  ~Database();
  Database(const Database&) = delete;
  Database& operator=(const Database&) = delete;

  // Runs a script of one or more statements without parameters (migrations,
  // pragmas). Anything with values goes through Prepare().
  void Execute(std::string_view sql);

  // The statement for this SQL, prepared on first use and cached for the
  // life of the connection. Throws std::logic_error if the same SQL is
  // already checked out (a nested use would clobber its bindings).
  ScopedStatement Prepare(std::string_view sql);

  // Rows changed by the last INSERT, UPDATE or DELETE.
  std::int64_t Changes() const;
  // true between BEGIN and COMMIT/ROLLBACK.
  bool InTransaction() const;

  // Runs SQL that yields one value (a pragma, a count) without caching it.
  std::string QueryText(std::string_view sql);
  std::int64_t QueryInt64(std::string_view sql);

  const std::string& path() const { return path_; }
  // Runs DatabaseOptions::write_fault, if set (Transaction, before a write).
  void BeforeWrite() const {
    if (write_fault_) write_fault_();
  }

 private:
  struct Closer {
    void operator()(sqlite3* db) const;
  };

  std::string path_;
  std::function<void()> write_fault_;
  // Declared before the cache so that it is closed after every cached
  // statement has been finalized.
  std::unique_ptr<sqlite3, Closer> db_;
  std::unordered_map<std::string, std::unique_ptr<Statement>> cache_;
};

// BEGIN ... COMMIT as an object: the destructor rolls back unless Commit()
// ran, so an exception anywhere in between leaves the database untouched.
class Transaction {
 public:
  enum class Mode {
    // Takes the write lock at BEGIN (waiting up to the busy timeout), so a
    // read-then-write never fails midway with SQLITE_BUSY_SNAPSHOT. For
    // every transaction that writes.
    kImmediate,
    // A consistent read snapshot across several statements; must not write.
    kDeferred,
  };

  explicit Transaction(Database& db, Mode mode = Mode::kImmediate);
  ~Transaction();
  Transaction(const Transaction&) = delete;
  Transaction& operator=(const Transaction&) = delete;

  void Commit();

 private:
  Database& db_;
  bool open_ = false;
};

}  // namespace gyrocomp::server::store
