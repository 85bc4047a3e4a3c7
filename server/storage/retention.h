#pragma once

// Retention (`guk serve --retain-runs N --retain-days D`): finished runs beyond the newest N, and
// those that finished more than D days ago, are deleted with their samples and events; a queued,
// running or paused run never is. Then the WAL is checkpointed and the freed pages are given back
// to the file system (incremental vacuum).

#include <cstdint>
#include <string>

#include "server/storage/store.h"
#include "server/storage/writer.h"

namespace guk::storage {

struct RetentionPolicy {
  long long keep_runs = 0;  // 0: no limit by count
  double keep_days = 0;     // 0: no limit by age
  bool active() const { return keep_runs > 0 || keep_days > 0; }
};

// Deletes what the policy no longer keeps; returns how many runs. A job for the writer thread
// (StoreWriter::Submit). `now` is an SQLite time value ('now', or a UTC timestamp such as
// "2026-12-16T08:00:00.000Z"). With the writer whose job it is, a run that a reader is
// downloading is hidden now and deleted once the reader is done (StoreWriter::HoldSamples).
std::int64_t DeleteExpiredRuns(Store& store, const RetentionPolicy& policy,
                               const std::string& now = "now", StoreWriter* writer = nullptr);

// On a connection of its own, outside the writer's batch transactions (VACUUM and a checkpoint
// cannot run inside one): gives free pages back (converting the database to auto_vacuum =
// INCREMENTAL once, with a full VACUUM) and truncates the WAL. Returns the pages freed.
std::int64_t ReclaimSpace(const std::string& db_path);

}  // namespace guk::storage
