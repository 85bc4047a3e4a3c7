#include "server/storage/schema.h"

#include <sqlite3.h>

#include <set>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "server/storage/store.h"
#include "tests/server/temp_db.h"

namespace guk::storage {
namespace {

std::set<std::string> Tables(Db& db) {
  Statement s(db, "SELECT name FROM sqlite_schema WHERE type = 'table'");
  std::set<std::string> names;
  while (s.Step()) names.insert(s.ColumnText(0));
  return names;
}

TEST(Schema, TheMigrationsCreateEveryTableAndSetUserVersion) {
  TempDb temp;
  Db db(temp.path());
  EXPECT_EQ(SchemaVersion(db), 0);
  Migrate(db);
  EXPECT_EQ(LatestSchemaVersion(), 5);
  EXPECT_EQ(SchemaVersion(db), 5);
  // sqlite_sequence holds the AUTOINCREMENT counters of migration 2; the slurm_ tables are
  // migration 4's, sample_blocks migration 5's.
  const std::set<std::string> expected = {
      "scenarios", "sweeps",       "runs",         "samples",       "sqlite_sequence",
      "events",    "slurm_sweeps", "slurm_points", "slurm_imports", "sample_blocks"};
  EXPECT_EQ(Tables(db), expected);
}

// The Slurm executor's tables as a server before migration 4 created them when missing, each
// with a row.
constexpr const char* kSlurmTablesOfAnOlderServer = R"sql(
CREATE TABLE IF NOT EXISTS slurm_sweeps (
  sweep_id INTEGER PRIMARY KEY,
  job_id   TEXT NOT NULL,
  spool    TEXT NOT NULL UNIQUE,
  points   INTEGER NOT NULL CHECK (points >= 0),
  state    TEXT NOT NULL CHECK (state IN ('running', 'finished', 'cancelled'))
);
CREATE TABLE IF NOT EXISTS slurm_points (
  sweep_id INTEGER NOT NULL,
  point    INTEGER NOT NULL CHECK (point >= 0),
  run_id   INTEGER,
  state    TEXT NOT NULL CHECK (state IN ('done', 'failed', 'cancelled')),
  error    TEXT NOT NULL DEFAULT '',
  PRIMARY KEY (sweep_id, point)
);
CREATE TABLE IF NOT EXISTS slurm_imports (
  sweep_id INTEGER NOT NULL,
  point    INTEGER NOT NULL CHECK (point >= 0),
  run_id   INTEGER NOT NULL,
  PRIMARY KEY (sweep_id, point)
);
INSERT INTO slurm_sweeps VALUES (1, '4242', '/spool/1', 2, 'running');
INSERT INTO slurm_points VALUES (1, 0, NULL, 'failed', 'no output');
INSERT INTO slurm_imports VALUES (1, 1, 5);
)sql";

// A version-3 file (the first three migrations' tables) holding a saved scenario, with or
// without the Slurm tables of an older server.
std::int64_t WriteVersion3File(const std::string& path, bool with_slurm_tables) {
  std::int64_t scenario = 0;
  {
    Store store(path);
    scenario = store.CreateScenario("kept", "{}");
  }
  Db db(path);
  db.Exec(
      "DROP TABLE slurm_sweeps; DROP TABLE slurm_points; DROP TABLE slurm_imports; "
      "DROP TABLE sample_blocks;");
  if (with_slurm_tables) db.Exec(kSlurmTablesOfAnOlderServer);
  db.Exec("PRAGMA user_version=3");
  return scenario;
}

std::int64_t CountRows(Db& db, const std::string& table) {
  Statement s(db, "SELECT COUNT(*) FROM " + table);
  s.Step();
  return s.ColumnInt64(0);
}

TEST(Schema, AVersion3FileWithoutTheSlurmTablesGetsThemAndKeepsItsRows) {
  TempDb temp;
  const std::int64_t scenario = WriteVersion3File(temp.path(), /*with_slurm_tables=*/false);
  Store store(temp.path());
  EXPECT_EQ(SchemaVersion(store.db()), LatestSchemaVersion());
  ASSERT_TRUE(store.GetScenario(scenario).has_value());
  EXPECT_EQ(store.GetScenario(scenario)->name, "kept");
  for (const char* table : {"slurm_sweeps", "slurm_points", "slurm_imports"}) {
    EXPECT_TRUE(Tables(store.db()).contains(table)) << table;
    EXPECT_EQ(CountRows(store.db(), table), 0) << table;
  }
}

TEST(Schema, AVersion3FileWithTheSlurmTablesOfAnOlderServerKeepsTheirRows) {
  TempDb temp;
  const std::int64_t scenario = WriteVersion3File(temp.path(), /*with_slurm_tables=*/true);
  Store store(temp.path());
  EXPECT_EQ(SchemaVersion(store.db()), LatestSchemaVersion());
  ASSERT_TRUE(store.GetScenario(scenario).has_value());
  for (const char* table : {"slurm_sweeps", "slurm_points", "slurm_imports"}) {
    EXPECT_EQ(CountRows(store.db(), table), 1) << table;
  }
  Statement point(store.db(), "SELECT state, error FROM slurm_points WHERE sweep_id = 1");
  ASSERT_TRUE(point.Step());
  EXPECT_EQ(point.ColumnText(0), "failed");
  EXPECT_EQ(point.ColumnText(1), "no output");
}

TEST(Schema, MigrateIsIdempotentOnTheSameConnectionAndOnReopen) {
  TempDb temp;
  std::int64_t id = 0;
  {
    Store store(temp.path());
    id = store.CreateScenario("kept", "{}");
    Migrate(store.db());
    EXPECT_EQ(SchemaVersion(store.db()), LatestSchemaVersion());
  }
  Store reopened(temp.path());
  EXPECT_EQ(SchemaVersion(reopened.db()), LatestSchemaVersion());
  ASSERT_TRUE(reopened.GetScenario(id).has_value());
  EXPECT_EQ(reopened.GetScenario(id)->name, "kept");
}

TEST(Schema, ConnectionsOpeningANewFileAtOnceMigrateItOnce) {
  TempDb temp;
  std::vector<std::thread> threads;
  std::vector<std::string> errors(4);
  for (std::size_t k = 0; k < errors.size(); ++k) {
    threads.emplace_back([&, k] {
      try {
        Store store(temp.path());
      } catch (const std::exception& e) {
        errors[k] = e.what();
      }
    });
  }
  for (auto& thread : threads) thread.join();
  for (const auto& error : errors) EXPECT_EQ(error, "");
  Db db(temp.path());
  EXPECT_EQ(SchemaVersion(db), LatestSchemaVersion());
}

TEST(Schema, NewerFileIsRefusedWithAClearMessage) {
  TempDb temp;
  {
    Db db(temp.path());
    db.Exec("PRAGMA user_version=99");
  }
  try {
    Store store(temp.path());
    FAIL() << "opened a file from the future";
  } catch (const DbError& e) {
    EXPECT_NE(std::string(e.what()).find("has schema version 99, newer than this build's " +
                                         std::to_string(LatestSchemaVersion())),
              std::string::npos)
        << e.what();
  }
}

TEST(Schema, JsonColumnsRejectTextThatIsNotJson) {
  TempDb temp;
  Store store(temp.path());
  try {
    store.CreateScenario("broken", "{\"version\": 1");
    FAIL() << "stored half a JSON document";
  } catch (const DbError& e) {
    EXPECT_EQ(e.code(), SQLITE_CONSTRAINT_CHECK);
  }
}

}  // namespace
}  // namespace guk::storage
