#include "server/storage/retention.h"

#include <vector>

#include "server/storage/sqlite.h"

namespace guk::storage {

namespace {

// Finished: anything but queued, running and paused (the statuses a worker may still write).
constexpr const char* kFinished = "status NOT IN ('queued', 'running', 'paused')";

std::vector<std::int64_t> Ids(Statement& statement) {
  std::vector<std::int64_t> ids;
  while (statement.Step()) ids.push_back(statement.ColumnInt64(0));
  return ids;
}

std::int64_t Pragma(Db& db, const char* sql) {
  Statement statement(db, sql);
  return statement.Step() ? statement.ColumnInt64(0) : 0;
}

}  // namespace

std::int64_t DeleteExpiredRuns(Store& store, const RetentionPolicy& policy, const std::string& now,
                               StoreWriter* writer) {
  if (!policy.active()) return 0;
  Db& db = store.db();
  std::vector<std::int64_t> doomed;
  if (policy.keep_runs > 0) {
    // Ids grow with time (never reused), so the newest finished runs have the largest ids.
    Statement beyond(db, std::string("SELECT id FROM runs WHERE ") + kFinished +
                             " ORDER BY id DESC LIMIT -1 OFFSET ?1");
    beyond.BindInt64(1, policy.keep_runs);
    doomed = Ids(beyond);
  }
  if (policy.keep_days > 0) {
    Statement old(db, std::string("SELECT id FROM runs WHERE ") + kFinished +
                          " AND julianday(COALESCE(finished_at, created_at)) < julianday(?1) - ?2");
    old.BindText(1, now).BindDouble(2, policy.keep_days);
    for (const std::int64_t id : Ids(old)) doomed.push_back(id);
  }
  std::int64_t deleted = 0;
  for (const std::int64_t id : doomed) {
    deleted += (writer ? writer->DeleteUnlessHeld(store, id) : store.DeleteRun(id)) ? 1 : 0;
  }
  return deleted;
}

std::int64_t ReclaimSpace(const std::string& db_path) {
  DbOptions options;
  options.create = false;
  Db db(db_path, options);
  const std::int64_t free_before = Pragma(db, "PRAGMA freelist_count");
  if (Pragma(db, "PRAGMA auto_vacuum") != 2) db.Exec("PRAGMA auto_vacuum = INCREMENTAL; VACUUM");
  db.Exec("PRAGMA incremental_vacuum");
  const std::int64_t freed = free_before - Pragma(db, "PRAGMA freelist_count");
  // Moves the WAL's pages into the database and truncates the WAL (as far as readers permit).
  Statement checkpoint(db, "PRAGMA wal_checkpoint(TRUNCATE)");
  while (checkpoint.Step()) {
  }
  return freed;
}

}  // namespace guk::storage
