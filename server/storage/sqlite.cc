#include "server/storage/sqlite.h"

#include <sqlite3.h>

#include <algorithm>
#include <cmath>
#include <thread>
#include <utility>

namespace guk::storage {

namespace {

// Error texts quote the SQL; a whole schema would drown the message.
std::string Abbreviated(std::string_view sql) {
  constexpr std::size_t kMax = 240;
  if (sql.size() <= kMax) return std::string(sql);
  return std::string(sql.substr(0, kMax)) + "...";
}

bool IsBlank(std::string_view text) {
  return std::all_of(text.begin(), text.end(), [](char c) {
    return c == ' ' || c == '\n' || c == '\t' || c == '\r' || c == ';';
  });
}

}  // namespace

DbError::DbError(int code, const std::string& message, std::string sql)
    : std::runtime_error(sql.empty() ? "sqlite: " + message
                                     : "sqlite: " + message + " (in: " + Abbreviated(sql) + ")"),
      code_(code),
      sql_(std::move(sql)),
      reason_(message) {}

bool DbError::full() const { return (code_ & 0xff) == SQLITE_FULL; }

bool DbError::storage_fault() const {
  switch (code_ & 0xff) {
    case SQLITE_FULL:
    case SQLITE_IOERR:
    case SQLITE_READONLY:
    case SQLITE_CORRUPT:
    case SQLITE_NOTADB:
    case SQLITE_CANTOPEN:
    case SQLITE_NOMEM:
    case SQLITE_BUSY:
    case SQLITE_LOCKED:
      return true;
    default:
      return false;
  }
}

// ---------------------------------------------------------------------------------------------
// Db

Db::Db(const std::string& path, DbOptions options) : path_(path) {
  const int flags =
      SQLITE_OPEN_READWRITE | (options.create ? SQLITE_OPEN_CREATE : 0) | SQLITE_OPEN_NOMUTEX;
  const int rc = sqlite3_open_v2(path.c_str(), &db_, flags, nullptr);
  if (rc != SQLITE_OK) {
    const std::string message = db_ ? sqlite3_errmsg(db_) : sqlite3_errstr(rc);
    sqlite3_close_v2(db_);
    db_ = nullptr;
    throw DbError(rc, "cannot open database '" + path + "': " + message, "");
  }
  sqlite3_extended_result_codes(db_, 1);
  busy_timeout_ = options.busy_timeout;
  sqlite3_busy_timeout(db_, static_cast<int>(busy_timeout_.count()));

  try {
    // journal_mode answers with the mode it ended in; anything but WAL (or an in-memory
    // database's "memory") means the file cannot have concurrent readers and one writer.
    Statement wal(*this, "PRAGMA journal_mode=WAL");
    const std::string mode = wal.Step() ? wal.ColumnText(0) : std::string();
    if (mode != "wal" && mode != "memory") {
      throw DbError(SQLITE_ERROR,
                    "cannot switch '" + path + "' to WAL (journal_mode is '" + mode + "')",
                    wal.sql());
    }
    wal.Reset();
    // NORMAL is durable across application crashes in WAL mode; a power cut may lose the last
    // transactions but never corrupts the file.
    Exec(
        "PRAGMA synchronous=NORMAL;"
        "PRAGMA foreign_keys=ON;"
        "PRAGMA journal_size_limit=67108864;");
  } catch (...) {
    sqlite3_close_v2(db_);
    db_ = nullptr;
    throw;
  }
}

Db::~Db() {
  if (db_) sqlite3_close_v2(db_);
}

Db::Db(Db&& other) noexcept
    : db_(std::exchange(other.db_, nullptr)),
      path_(std::move(other.path_)),
      busy_timeout_(other.busy_timeout_) {}

Db& Db::operator=(Db&& other) noexcept {
  if (this != &other) {
    if (db_) sqlite3_close_v2(db_);
    db_ = std::exchange(other.db_, nullptr);
    path_ = std::move(other.path_);
    busy_timeout_ = other.busy_timeout_;
  }
  return *this;
}

void Db::Exec(std::string_view sql) {
  while (!IsBlank(sql)) {
    // Find where the first statement ends, then run it as a Statement (with its busy retry).
    sqlite3_stmt* probe = nullptr;
    const char* tail = nullptr;
    const int rc = sqlite3_prepare_v2(db_, sql.data(), static_cast<int>(sql.size()), &probe, &tail);
    sqlite3_finalize(probe);
    if (rc != SQLITE_OK)
      throw DbError(sqlite3_extended_errcode(db_), sqlite3_errmsg(db_), std::string(sql));
    const auto length = static_cast<std::size_t>(tail - sql.data());
    Statement statement(*this, sql.substr(0, length));
    while (statement.Step()) {
    }
    sql.remove_prefix(length);
  }
}

std::int64_t Db::LastInsertRowid() const { return sqlite3_last_insert_rowid(db_); }

int Db::Changes() const { return sqlite3_changes(db_); }

bool Db::InTransaction() const { return sqlite3_get_autocommit(db_) == 0; }

// ---------------------------------------------------------------------------------------------
// Statement

Statement::Statement(const Db& db, std::string_view sql)
    : db_(db.handle()), sql_(sql), busy_timeout_(db.busy_timeout()) {
  const char* tail = nullptr;
  const int rc =
      sqlite3_prepare_v2(db_, sql_.c_str(), static_cast<int>(sql_.size()), &stmt_, &tail);
  if (rc != SQLITE_OK) Throw(rc);
  if (stmt_ == nullptr) throw DbError(SQLITE_MISUSE, "no SQL statement to prepare", sql_);
  if (!IsBlank(std::string_view(tail))) {
    sqlite3_finalize(stmt_);
    stmt_ = nullptr;
    throw DbError(SQLITE_MISUSE, "a Statement takes exactly one SQL statement", sql_);
  }
}

Statement::~Statement() { sqlite3_finalize(stmt_); }

Statement::Statement(Statement&& other) noexcept
    : db_(other.db_),
      stmt_(std::exchange(other.stmt_, nullptr)),
      sql_(std::move(other.sql_)),
      busy_timeout_(other.busy_timeout_),
      has_row_(other.has_row_) {}

Statement& Statement::operator=(Statement&& other) noexcept {
  if (this != &other) {
    sqlite3_finalize(stmt_);
    db_ = other.db_;
    stmt_ = std::exchange(other.stmt_, nullptr);
    sql_ = std::move(other.sql_);
    busy_timeout_ = other.busy_timeout_;
    has_row_ = other.has_row_;
  }
  return *this;
}

void Statement::Throw(int rc) const {
  const int code = db_ ? sqlite3_extended_errcode(db_) : rc;
  throw DbError(code, db_ ? sqlite3_errmsg(db_) : sqlite3_errstr(rc), sql_);
}

void Statement::Check(int rc) const {
  if (rc != SQLITE_OK) Throw(rc);
}

Statement& Statement::BindInt64(int index, std::int64_t value) {
  Check(sqlite3_bind_int64(stmt_, index, value));
  return *this;
}

Statement& Statement::BindDouble(int index, double value) {
  if (std::isnan(value)) {
    throw DbError(SQLITE_MISMATCH, "cannot bind NaN to parameter " + std::to_string(index), sql_);
  }
  Check(sqlite3_bind_double(stmt_, index, value));
  return *this;
}

Statement& Statement::BindText(int index, std::string_view value) {
  // A null pointer would bind SQL NULL; an empty string must stay an empty string.
  const char* data = value.data() ? value.data() : "";
  Check(sqlite3_bind_text64(stmt_, index, data, value.size(), SQLITE_TRANSIENT, SQLITE_UTF8));
  return *this;
}

Statement& Statement::BindBlob(int index, const void* data, std::size_t size) {
  if (size == 0) {
    Check(sqlite3_bind_zeroblob(stmt_, index, 0));
  } else {
    Check(sqlite3_bind_blob64(stmt_, index, data, size, SQLITE_TRANSIENT));
  }
  return *this;
}

Statement& Statement::BindNull(int index) {
  Check(sqlite3_bind_null(stmt_, index));
  return *this;
}

bool Statement::Step() {
  // Nix retries on SQLITE_BUSY. The busy handler covers most waits; what is left (a lock held
  // past the timeout, WAL recovery by another connection) is retried here while it is safe to:
  // the statement returned no row yet and is not inside a transaction (retrying a statement in
  // a transaction that lost its snapshot cannot succeed), or it is the COMMIT itself.
  const auto deadline = std::chrono::steady_clock::now() + busy_timeout_;
  auto pause = std::chrono::milliseconds(1);
  for (;;) {
    const int rc = sqlite3_step(stmt_);
    if (rc == SQLITE_ROW) {
      has_row_ = true;
      return true;
    }
    if (rc == SQLITE_DONE) return false;
    const bool busy = (rc & 0xff) == SQLITE_BUSY;
    const bool retryable = !has_row_ && (sqlite3_get_autocommit(db_) != 0 || sql_ == "COMMIT");
    if (busy && retryable && std::chrono::steady_clock::now() < deadline) {
      sqlite3_reset(stmt_);  // keeps the bindings
      std::this_thread::sleep_for(pause);
      pause = std::min(pause * 2, std::chrono::milliseconds(50));
      continue;
    }
    Throw(rc);
  }
}

void Statement::Run() {
  while (Step()) {
  }
}

bool Statement::ColumnIsNull(int column) const {
  return sqlite3_column_type(stmt_, column) == SQLITE_NULL;
}

std::int64_t Statement::ColumnInt64(int column) const {
  return sqlite3_column_int64(stmt_, column);
}

double Statement::ColumnDouble(int column) const { return sqlite3_column_double(stmt_, column); }

std::string Statement::ColumnText(int column) const {
  const auto* text = sqlite3_column_text(stmt_, column);
  const int size = sqlite3_column_bytes(stmt_, column);
  if (text == nullptr) return {};
  return std::string(reinterpret_cast<const char*>(text), static_cast<std::size_t>(size));
}

const std::byte* Statement::ColumnBlob(int column) const {
  return static_cast<const std::byte*>(sqlite3_column_blob(stmt_, column));
}

std::size_t Statement::ColumnBytes(int column) const {
  return static_cast<std::size_t>(sqlite3_column_bytes(stmt_, column));
}

void Statement::Reset() noexcept {
  // The error of a failed step has already been thrown by Step(); reset's copy of it is not news.
  sqlite3_reset(stmt_);
  sqlite3_clear_bindings(stmt_);
  has_row_ = false;
}

// ---------------------------------------------------------------------------------------------
// Transaction

Transaction::Transaction(Db& db, TransactionKind kind) : db_(db), nested_(db.InTransaction()) {
  if (nested_) {
    db_.Exec("SAVEPOINT guk_nested");
  } else {
    db_.Exec(kind == TransactionKind::kImmediate ? "BEGIN IMMEDIATE" : "BEGIN");
  }
}

void Transaction::Commit() {
  if (done_) throw std::logic_error("Transaction::Commit called twice");
  // Some errors (SQLITE_FULL, SQLITE_IOERR, ...) make SQLite roll the whole transaction back.
  if (!db_.InTransaction()) {
    done_ = true;
    throw DbError(SQLITE_ERROR, "the transaction was rolled back by an earlier error",
                  nested_ ? "RELEASE guk_nested" : "COMMIT");
  }
  db_.Exec(nested_ ? "RELEASE guk_nested" : "COMMIT");
  done_ = true;
}

Transaction::~Transaction() {
  if (done_ || !db_.InTransaction()) return;
  try {
    if (nested_) {
      db_.Exec("ROLLBACK TO guk_nested");
      db_.Exec("RELEASE guk_nested");
    } else {
      db_.Exec("ROLLBACK");
    }
  } catch (...) {
    // A destructor must not throw; SQLite rolls back whatever is left when the connection closes.
  }
}

}  // namespace guk::storage
