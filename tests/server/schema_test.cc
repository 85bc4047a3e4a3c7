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
  EXPECT_EQ(LatestSchemaVersion(), 3);
  EXPECT_EQ(SchemaVersion(db), 3);
  // sqlite_sequence holds the AUTOINCREMENT counters of migration 2.
  const std::set<std::string> expected = {"scenarios", "sweeps",          "runs",
                                          "samples",   "sqlite_sequence", "events"};
  EXPECT_EQ(Tables(db), expected);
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
