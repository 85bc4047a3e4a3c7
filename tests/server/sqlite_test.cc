#include "server/storage/sqlite.h"

#include <sqlite3.h>

#include <chrono>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include "tests/server/temp_db.h"

namespace guk::storage {
namespace {

using std::chrono::milliseconds;

std::string PragmaText(Db& db, const char* sql) {
  Statement s(db, sql);
  EXPECT_TRUE(s.Step()) << sql;
  return s.ColumnText(0);
}

std::int64_t CountRows(Db& db) {
  Statement s(db, "SELECT COUNT(*) FROM t");
  s.Step();
  return s.ColumnInt64(0);
}

TEST(Db, OpensInWalModeWithForeignKeysAndNormalSync) {
  TempDb temp;
  Db db(temp.path());
  EXPECT_EQ(PragmaText(db, "PRAGMA journal_mode"), "wal");
  EXPECT_EQ(PragmaText(db, "PRAGMA foreign_keys"), "1");
  EXPECT_EQ(PragmaText(db, "PRAGMA synchronous"), "1");  // NORMAL
  EXPECT_EQ(PragmaText(db, "PRAGMA busy_timeout"), "5000");
}

TEST(Db, BusyTimeoutIsTheConfiguredOne) {
  TempDb temp;
  Db db(temp.path(), DbOptions{.create = true, .busy_timeout = milliseconds(1234)});
  EXPECT_EQ(PragmaText(db, "PRAGMA busy_timeout"), "1234");
}

TEST(Db, MissingFileWithoutCreateNamesThePath) {
  TempDb temp;
  const std::string path = temp.path() + ".missing";
  try {
    Db db(path, DbOptions{.create = false, .busy_timeout = milliseconds(5000)});
    FAIL() << "opened a missing file";
  } catch (const DbError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
}

TEST(Statement, ErrorCarriesSqliteMessageAndSql) {
  TempDb temp;
  Db db(temp.path());
  try {
    Statement s(db, "SELEC 1");
    FAIL() << "prepared invalid SQL";
  } catch (const DbError& e) {
    EXPECT_EQ(e.sql(), "SELEC 1");
    EXPECT_EQ(e.code(), SQLITE_ERROR);
    EXPECT_EQ(std::string(e.what()), "sqlite: near \"SELEC\": syntax error (in: SELEC 1)");
  }
}

TEST(Statement, ConstraintErrorHasExtendedCode) {
  TempDb temp;
  Db db(temp.path());
  db.Exec("CREATE TABLE t (id INTEGER PRIMARY KEY, v TEXT NOT NULL)");
  Statement insert(db, "INSERT INTO t (v) VALUES (?1)");
  insert.BindNull(1);
  try {
    insert.Run();
    FAIL() << "NULL went into a NOT NULL column";
  } catch (const DbError& e) {
    EXPECT_EQ(e.code(), SQLITE_CONSTRAINT_NOTNULL);
    EXPECT_NE(std::string(e.what()).find("NOT NULL constraint failed: t.v"), std::string::npos);
  }
}

TEST(Statement, TakesExactlyOneStatement) {
  TempDb temp;
  Db db(temp.path());
  EXPECT_THROW(Statement(db, "SELECT 1; SELECT 2"), DbError);
  EXPECT_THROW(Statement(db, "  "), DbError);
}

TEST(Statement, BoundValuesRoundTrip) {
  TempDb temp;
  Db db(temp.path());
  db.Exec("CREATE TABLE t (i INTEGER, d REAL, s TEXT, b BLOB, n TEXT)");
  const std::string text = "it's \"quoted\"; DROP TABLE t; --";
  const unsigned char blob[] = {0, 1, 0xff, 0, 42};
  Statement insert(db, "INSERT INTO t VALUES (?1, ?2, ?3, ?4, ?5)");
  insert.BindInt64(1, std::numeric_limits<std::int64_t>::min())
      .BindDouble(2, 0.1 + 0.2)
      .BindText(3, text)
      .BindBlob(4, blob, sizeof blob)
      .BindNull(5)
      .Run();

  Statement select(db, "SELECT i, d, s, b, n FROM t");
  ASSERT_TRUE(select.Step());
  EXPECT_EQ(select.ColumnInt64(0), std::numeric_limits<std::int64_t>::min());
  EXPECT_EQ(select.ColumnDouble(1), 0.1 + 0.2);
  EXPECT_EQ(select.ColumnText(2), text);
  ASSERT_EQ(select.ColumnBytes(3), sizeof blob);
  EXPECT_EQ(std::memcmp(select.ColumnBlob(3), blob, sizeof blob), 0);
  EXPECT_TRUE(select.ColumnIsNull(4));
  EXPECT_FALSE(select.Step());
}

TEST(Statement, EmptyTextAndBlobAreNotNull) {
  TempDb temp;
  Db db(temp.path());
  db.Exec("CREATE TABLE t (s TEXT, b BLOB)");
  Statement insert(db, "INSERT INTO t VALUES (?1, ?2)");
  insert.BindText(1, std::string_view()).BindBlob(2, nullptr, 0).Run();
  Statement select(db, "SELECT s IS NULL, b IS NULL, length(s), length(b) FROM t");
  ASSERT_TRUE(select.Step());
  EXPECT_EQ(select.ColumnInt64(0), 0);
  EXPECT_EQ(select.ColumnInt64(1), 0);
  EXPECT_EQ(select.ColumnInt64(2), 0);
  EXPECT_EQ(select.ColumnInt64(3), 0);
}

TEST(Statement, NanCannotBeBoundBecauseSqliteWouldStoreNull) {
  TempDb temp;
  Db db(temp.path());
  Statement s(db, "SELECT ?1");
  EXPECT_THROW(s.BindDouble(1, std::numeric_limits<double>::quiet_NaN()), DbError);
}

TEST(Statement, ResetClearsBindingsAndAllowsReuse) {
  TempDb temp;
  Db db(temp.path());
  Statement s(db, "SELECT ?1");
  s.BindInt64(1, 7);
  ASSERT_TRUE(s.Step());
  EXPECT_EQ(s.ColumnInt64(0), 7);
  s.Reset();
  ASSERT_TRUE(s.Step());
  EXPECT_TRUE(s.ColumnIsNull(0));
}

TEST(Transaction, RollsBackWhenNotCommitted) {
  TempDb temp;
  Db db(temp.path());
  db.Exec("CREATE TABLE t (v INTEGER)");
  {
    Transaction transaction(db);
    db.Exec("INSERT INTO t VALUES (1)");
    EXPECT_EQ(CountRows(db), 1);
  }
  EXPECT_FALSE(db.InTransaction());
  EXPECT_EQ(CountRows(db), 0);
}

TEST(Transaction, RollsBackWhenAnExceptionLeavesTheScope) {
  TempDb temp;
  Db db(temp.path());
  db.Exec("CREATE TABLE t (v INTEGER)");
  try {
    Transaction transaction(db);
    db.Exec("INSERT INTO t VALUES (1)");
    throw std::runtime_error("stop");
  } catch (const std::runtime_error&) {
  }
  EXPECT_EQ(CountRows(db), 0);
}

TEST(Transaction, CommitKeepsTheWritesForAnotherConnection) {
  TempDb temp;
  Db db(temp.path());
  db.Exec("CREATE TABLE t (v INTEGER)");
  {
    Transaction transaction(db);
    db.Exec("INSERT INTO t VALUES (1)");
    transaction.Commit();
  }
  Db other(temp.path());
  EXPECT_EQ(CountRows(other), 1);
}

TEST(Transaction, NestedOneIsASavepointThatUndoesOnlyItself) {
  TempDb temp;
  Db db(temp.path());
  db.Exec("CREATE TABLE t (v INTEGER)");
  Transaction outer(db);
  db.Exec("INSERT INTO t VALUES (1)");
  {
    Transaction inner(db);
    db.Exec("INSERT INTO t VALUES (2)");
  }
  {
    Transaction inner(db);
    db.Exec("INSERT INTO t VALUES (3)");
    inner.Commit();
  }
  outer.Commit();
  Statement s(db, "SELECT group_concat(v) FROM t");
  ASSERT_TRUE(s.Step());
  EXPECT_EQ(s.ColumnText(0), "1,3");
}

TEST(Transaction, WaitsForAnotherWriterThatFinishesWithinTheTimeout) {
  TempDb temp;
  Db holder(temp.path());
  holder.Exec("CREATE TABLE t (v INTEGER)");
  holder.Exec("BEGIN IMMEDIATE");
  std::thread release([&holder] {
    std::this_thread::sleep_for(milliseconds(150));
    holder.Exec("COMMIT");
  });
  Db waiter(temp.path(), DbOptions{.create = true, .busy_timeout = milliseconds(3000)});
  EXPECT_NO_THROW({
    Transaction transaction(waiter);
    waiter.Exec("INSERT INTO t VALUES (1)");
    transaction.Commit();
  });
  release.join();
  EXPECT_EQ(CountRows(holder), 1);
}

TEST(Transaction, GivesUpWithSqliteBusyAfterTheTimeout) {
  TempDb temp;
  Db holder(temp.path());
  holder.Exec("CREATE TABLE t (v INTEGER)");
  holder.Exec("BEGIN IMMEDIATE");
  Db waiter(temp.path(), DbOptions{.create = true, .busy_timeout = milliseconds(50)});
  const auto start = std::chrono::steady_clock::now();
  try {
    Transaction transaction(waiter);
    FAIL() << "took the write lock another connection holds";
  } catch (const DbError& e) {
    EXPECT_EQ(e.code() & 0xff, SQLITE_BUSY);
    EXPECT_NE(std::string(e.what()).find("database is locked"), std::string::npos) << e.what();
  }
  // It waited for the busy timeout before giving up (a lower bound: sleeps are never shorter).
  EXPECT_GE(std::chrono::steady_clock::now() - start, milliseconds(45));
  holder.Exec("ROLLBACK");
}

}  // namespace
}  // namespace guk::storage
