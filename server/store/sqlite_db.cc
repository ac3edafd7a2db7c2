#include "store/sqlite_db.h"

#include <sqlite3.h>

#include <string>
#include <utility>

namespace gyrocomp::server::store {
namespace {

std::string FormatError(int code, std::string_view message, std::string_view sql) {
  std::string text = "SQLite error ";
  text += std::to_string(code);
  text += " (";
  text += sqlite3_errstr(code);
  text += "): ";
  text += message;
  if (!sql.empty()) {
    text += " [in: ";
    text += sql;
    text += "]";
  }
  return text;
}

}  // namespace

SqliteError::SqliteError(int code, std::string_view message, std::string_view sql)
    : std::runtime_error(FormatError(code, message, sql)), code_(code), sql_(sql) {}

// Statement ------------------------------------------------------------------

Statement::Statement(sqlite3* db, std::string_view sql) : db_(db), sql_(sql) {
  const char* tail = nullptr;
  // PREPARE_PERSISTENT: these statements live as long as the connection.
  const int code = sqlite3_prepare_v3(db_, sql_.data(), static_cast<int>(sql_.size()),
                                      SQLITE_PREPARE_PERSISTENT, &statement_, &tail);
  if (code != SQLITE_OK) Fail(code);
  if (statement_ == nullptr) throw std::logic_error("empty SQL statement: " + sql_);
  // One statement per Statement; a script belongs in Database::Execute.
  if (tail != nullptr &&
      std::string_view(tail).find_first_not_of(" \t\r\n;") != std::string_view::npos) {
    sqlite3_finalize(statement_);
    throw std::logic_error("more than one SQL statement: " + sql_);
  }
}

Statement::~Statement() { sqlite3_finalize(statement_); }

void Statement::Fail(int code) const { throw SqliteError(code, sqlite3_errmsg(db_), sql_); }

void Statement::CheckBind(int code) const {
  if (code != SQLITE_OK) Fail(code);
}

void Statement::BindInt64(int index, std::int64_t value) {
  CheckBind(sqlite3_bind_int64(statement_, index, value));
}

void Statement::BindText(int index, std::string_view value) {
  CheckBind(sqlite3_bind_text64(statement_, index, value.data(), value.size(), SQLITE_TRANSIENT,
                                SQLITE_UTF8));
}

void Statement::BindBlob(int index, std::string_view bytes) {
  // A null data pointer would bind NULL, not an empty blob.
  if (bytes.empty()) {
    CheckBind(sqlite3_bind_zeroblob(statement_, index, 0));
  } else {
    CheckBind(sqlite3_bind_blob64(statement_, index, bytes.data(), bytes.size(), SQLITE_TRANSIENT));
  }
}

void Statement::BindNull(int index) { CheckBind(sqlite3_bind_null(statement_, index)); }

int Statement::ParameterIndex(const char* name) const {
  const int index = sqlite3_bind_parameter_index(statement_, name);
  if (index == 0) throw std::logic_error(std::string("no parameter ") + name + " in: " + sql_);
  return index;
}

bool Statement::Step() {
  const int code = sqlite3_step(statement_);
  if (code == SQLITE_ROW) return true;
  if (code == SQLITE_DONE) return false;
  Fail(code);
}

void Statement::Run() {
  if (Step()) throw std::logic_error("statement returned a row where none was expected: " + sql_);
}

bool Statement::ColumnIsNull(int column) const {
  return sqlite3_column_type(statement_, column) == SQLITE_NULL;
}

void Statement::BindDouble(int index, double value) {
  CheckBind(sqlite3_bind_double(statement_, index, value));
}

double Statement::ColumnDouble(int column) const {
  return sqlite3_column_double(statement_, column);
}

std::int64_t Statement::ColumnInt64(int column) const {
  return sqlite3_column_int64(statement_, column);
}

std::string Statement::ColumnText(int column) const {
  const auto* text = sqlite3_column_text(statement_, column);
  // Length after the pointer: the conversion may move the value.
  const int size = sqlite3_column_bytes(statement_, column);
  if (text == nullptr) return {};
  return std::string(reinterpret_cast<const char*>(text), static_cast<std::size_t>(size));
}

std::string Statement::ColumnBlob(int column) const {
  const void* data = sqlite3_column_blob(statement_, column);
  const int size = sqlite3_column_bytes(statement_, column);
  if (data == nullptr) return {};
  return std::string(static_cast<const char*>(data), static_cast<std::size_t>(size));
}

void Statement::Reset() {
  // sqlite3_reset repeats the last step's error code; that error was already
  // thrown from Step(), so it is not thrown again here.
  sqlite3_reset(statement_);
  sqlite3_clear_bindings(statement_);
}

// ScopedStatement ------------------------------------------------------------

ScopedStatement::ScopedStatement(Statement* statement) : statement_(statement) {
  statement_->checked_out_ = true;
}

ScopedStatement::ScopedStatement(ScopedStatement&& other) noexcept
    : statement_(std::exchange(other.statement_, nullptr)) {}

ScopedStatement::~ScopedStatement() {
  if (statement_ == nullptr) return;
  statement_->Reset();
  statement_->checked_out_ = false;
}

// Database -------------------------------------------------------------------

void Database::Closer::operator()(sqlite3* db) const { sqlite3_close_v2(db); }

bool IsStoreFull(const SqliteError& error) { return (error.code() & 0xff) == SQLITE_FULL; }

Database::Database(const std::string& path, const DatabaseOptions& options)
    : path_(path), write_fault_(options.write_fault) {
  int flags = SQLITE_OPEN_READWRITE | SQLITE_OPEN_NOMUTEX;  // our callers serialize access
  if (options.create) flags |= SQLITE_OPEN_CREATE;
  sqlite3* raw = nullptr;
  const int code = sqlite3_open_v2(path_.c_str(), &raw, flags, nullptr);
  db_.reset(raw);  // a handle comes back even on failure and must be closed
  if (code != SQLITE_OK) {
    throw SqliteError(code, raw != nullptr ? sqlite3_errmsg(raw) : "out of memory",
                      "open " + path_);
  }
  sqlite3_extended_result_codes(raw, 1);
  sqlite3_busy_timeout(raw, options.busy_timeout_ms);

  // Each pragma is read back: SQLite ignores some silently (foreign_keys
  // inside a transaction, WAL on a file system without shared memory).
  const std::string journal_mode = QueryText("PRAGMA journal_mode=WAL");
  if (journal_mode != "wal") {
    throw SqliteError(SQLITE_ERROR, "journal_mode is '" + journal_mode + "', not 'wal': " + path_,
                      "PRAGMA journal_mode=WAL");
  }
  Execute("PRAGMA foreign_keys=ON");
  if (QueryInt64("PRAGMA foreign_keys") != 1) {
    throw SqliteError(SQLITE_ERROR, "foreign keys could not be enabled: " + path_,
                      "PRAGMA foreign_keys=ON");
  }
  const auto synchronous = static_cast<std::int64_t>(options.synchronous);
  Execute("PRAGMA synchronous=" + std::to_string(synchronous));
  if (QueryInt64("PRAGMA synchronous") != synchronous) {
    throw SqliteError(SQLITE_ERROR, "synchronous level did not take: " + path_,
                      "PRAGMA synchronous");
  }
}

Database::Database(const std::string& path) : Database(path, DatabaseOptions()) {}

Database::~Database() = default;

void Database::Execute(std::string_view sql) {
  const std::string script(sql);  // sqlite3_exec needs a terminating NUL
  char* message = nullptr;
  const int code = sqlite3_exec(db_.get(), script.c_str(), nullptr, nullptr, &message);
  if (code != SQLITE_OK) {
    std::string text = message != nullptr ? message : sqlite3_errmsg(db_.get());
    sqlite3_free(message);
    throw SqliteError(code, text, script);
  }
}

ScopedStatement Database::Prepare(std::string_view sql) {
  auto it = cache_.find(std::string(sql));
  if (it == cache_.end()) {
    it = cache_.emplace(std::string(sql), std::make_unique<Statement>(db_.get(), sql)).first;
  }
  if (it->second->checked_out_) {
    throw std::logic_error("statement already in use: " + it->first);
  }
  return ScopedStatement(it->second.get());
}

std::int64_t Database::Changes() const { return sqlite3_changes64(db_.get()); }

bool Database::InTransaction() const { return sqlite3_get_autocommit(db_.get()) == 0; }

std::string Database::QueryText(std::string_view sql) {
  // Run once per connection (at open, at migration); not worth a cache slot.
  Statement statement(db_.get(), sql);
  if (!statement.Step()) return {};
  return statement.ColumnText(0);
}

std::int64_t Database::QueryInt64(std::string_view sql) {
  Statement statement(db_.get(), sql);
  if (!statement.Step()) {
    throw SqliteError(SQLITE_ERROR, "query returned no value", sql);
  }
  return statement.ColumnInt64(0);
}

// Transaction ----------------------------------------------------------------

Transaction::Transaction(Database& db, Mode mode) : db_(db) {
  if (db_.InTransaction()) {
    // SQLite has no nested BEGIN; a silent join would make Commit() lie.
    throw std::logic_error("a transaction is already open on " + db_.path());
  }
  if (mode == Mode::kImmediate) db_.BeforeWrite();
  db_.Prepare(mode == Mode::kImmediate ? "BEGIN IMMEDIATE" : "BEGIN DEFERRED")->Run();
  open_ = true;
}

Transaction::~Transaction() {
  if (!open_ || !db_.InTransaction()) return;
  try {
    db_.Prepare("ROLLBACK")->Run();
  } catch (...) {
    // Nothing to do from a destructor: SQLite rolls back an open
    // transaction when the connection closes, and nothing was committed.
  }
}

void Transaction::Commit() {
  if (!open_) throw std::logic_error("Commit() on a finished transaction: " + db_.path());
  db_.Prepare("COMMIT")->Run();
  open_ = false;
}

}  // namespace gyrocomp::server::store
