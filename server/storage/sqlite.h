#pragma once

// A thin RAII layer over SQLite (SQLiteCpp's shape): a `Db` connection, a prepared `Statement`
// and a `Transaction` that rolls back unless committed. Values only ever reach SQL through
// Statement::Bind*; SQL text is always a constant of our own. One connection per thread.

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

struct sqlite3;
struct sqlite3_stmt;

namespace guk::storage {

// An SQLite failure: the library's message, its (extended) result code and the SQL that failed.
class DbError : public std::runtime_error {
 public:
  DbError(int code, const std::string& message, std::string sql);
  int code() const { return code_; }  // extended result code, e.g. SQLITE_CONSTRAINT_FOREIGNKEY
  const std::string& sql() const { return sql_; }
  // The library's message alone, without the SQL: what a user may be shown.
  const std::string& reason() const { return reason_; }
  // SQLITE_FULL: the disk, or the database's page limit (--max-db-bytes), has no room.
  bool full() const;
  // The file cannot be written at all (I/O error, read-only, corrupt, gone), as opposed to a
  // statement that failed on its data (a constraint): the server is degraded.
  bool storage_fault() const;

 private:
  int code_;
  std::string sql_;
  std::string reason_;
};

struct DbOptions {
  bool create = true;  // create the file when missing (never its folder)
  // SQLite's busy handler waits this long for another connection's write lock; Step() then
  // retries an autocommit statement that still got SQLITE_BUSY for as long again.
  std::chrono::milliseconds busy_timeout{5000};
};

// One connection, opened with WAL journaling, synchronous=NORMAL and foreign_keys=ON.
class Db {
 public:
  explicit Db(const std::string& path, DbOptions options = {});
  ~Db();
  Db(Db&& other) noexcept;
  Db& operator=(Db&& other) noexcept;
  Db(const Db&) = delete;
  Db& operator=(const Db&) = delete;

  // Runs constant SQL of our own (schema, pragmas), one or more statements; never user text.
  void Exec(std::string_view sql);

  std::int64_t LastInsertRowid() const;
  int Changes() const;         // rows changed by the last INSERT, UPDATE or DELETE
  bool InTransaction() const;  // false in autocommit mode
  const std::string& path() const { return path_; }
  std::chrono::milliseconds busy_timeout() const { return busy_timeout_; }
  sqlite3* handle() const { return db_; }

 private:
  sqlite3* db_ = nullptr;
  std::string path_;
  std::chrono::milliseconds busy_timeout_{0};
};

// A prepared statement. Bind indices start at 1, column indices at 0 (as in SQLite).
class Statement {
 public:
  Statement(const Db& db, std::string_view sql);
  ~Statement();
  Statement(Statement&& other) noexcept;
  Statement& operator=(Statement&& other) noexcept;
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  Statement& BindInt64(int index, std::int64_t value);
  Statement& BindDouble(int index, double value);  // NaN would be stored as NULL: throws
  Statement& BindText(int index, std::string_view value);
  Statement& BindBlob(int index, const void* data, std::size_t size);
  Statement& BindNull(int index);

  // Advances to the next row: true while a row is available, false when done. Throws DbError.
  bool Step();
  // Steps a statement that returns no rows (INSERT, UPDATE, ...) to its end.
  void Run();

  bool ColumnIsNull(int column) const;
  std::int64_t ColumnInt64(int column) const;
  double ColumnDouble(int column) const;
  std::string ColumnText(int column) const;
  // The column's bytes, valid until the next Step() or Reset().
  const std::byte* ColumnBlob(int column) const;
  std::size_t ColumnBytes(int column) const;

  // Back to the start with all bindings cleared; releases the read snapshot a SELECT holds.
  void Reset() noexcept;
  const std::string& sql() const { return sql_; }

 private:
  [[noreturn]] void Throw(int rc) const;
  void Check(int rc) const;

  sqlite3* db_ = nullptr;
  sqlite3_stmt* stmt_ = nullptr;
  std::string sql_;
  std::chrono::milliseconds busy_timeout_{0};
  bool has_row_ = false;  // a row was returned since the last reset: no more retries
};

// Resets a statement when the scope ends, however it ends, so no statement keeps a snapshot.
class ResetOnExit {
 public:
  explicit ResetOnExit(Statement& statement) : statement_(statement) {}
  ~ResetOnExit() { statement_.Reset(); }
  ResetOnExit(const ResetOnExit&) = delete;
  ResetOnExit& operator=(const ResetOnExit&) = delete;

 private:
  Statement& statement_;
};

enum class TransactionKind {
  kDeferred,   // BEGIN: for reads, takes the write lock only when it writes
  kImmediate,  // BEGIN IMMEDIATE: for writes, takes the write lock at once (no upgrade deadlock)
};

// Rolls back in its destructor unless Commit() was called. Inside an open transaction it
// becomes a SAVEPOINT, so a Store operation can run on its own or inside a writer's batch and
// a failed operation undoes only itself.
class Transaction {
 public:
  explicit Transaction(Db& db, TransactionKind kind = TransactionKind::kImmediate);
  ~Transaction();
  Transaction(const Transaction&) = delete;
  Transaction& operator=(const Transaction&) = delete;

  void Commit();

 private:
  Db& db_;
  bool nested_;
  bool done_ = false;
};

}  // namespace guk::storage
