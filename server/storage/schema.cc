#include "server/storage/schema.h"

#include <sqlite3.h>

#include <array>
#include <string>

namespace guk::storage {

namespace {

// Migration k (1-based) takes user_version from k - 1 to k. Append new ones; never edit one
// that has shipped. Timestamps are ISO-8601 UTC text ("2024-05-01T12:00:00.000Z"); JSON columns
// are checked with json_valid so a half-written document cannot get in.
constexpr std::array<const char*, 1> kMigrations = {
    // 1: scenarios, sweeps, runs, samples, events.
    R"sql(
CREATE TABLE scenarios (
  id         INTEGER PRIMARY KEY,
  name       TEXT NOT NULL,
  document   TEXT NOT NULL CHECK (json_valid(document)),
  created_at TEXT NOT NULL
);

CREATE TABLE sweeps (
  id         INTEGER PRIMARY KEY,
  name       TEXT NOT NULL,
  scenario   TEXT NOT NULL CHECK (json_valid(scenario)),
  points     TEXT NOT NULL CHECK (json_valid(points)),
  created_at TEXT NOT NULL
);

CREATE TABLE runs (
  id             INTEGER PRIMARY KEY,
  scenario_id    INTEGER REFERENCES scenarios(id) ON DELETE SET NULL,
  sweep_id       INTEGER REFERENCES sweeps(id) ON DELETE SET NULL,
  name           TEXT NOT NULL,
  mode           TEXT NOT NULL CHECK (mode IN ('batch', 'live')),
  status         TEXT NOT NULL CHECK (status IN ('queued', 'running', 'paused', 'completed',
                                                 'failed', 'breached', 'cancelled',
                                                 'interrupted')),
  scenario       TEXT NOT NULL CHECK (json_valid(scenario)),
  engine_version TEXT NOT NULL,
  created_at     TEXT NOT NULL,
  started_at     TEXT,
  finished_at    TEXT,
  summary        TEXT CHECK (summary IS NULL OR json_valid(summary)),
  error          TEXT,
  frames         INTEGER NOT NULL DEFAULT 0,
  robots         INTEGER NOT NULL CHECK (robots >= 0)
);
CREATE INDEX runs_by_status ON runs(status);
CREATE INDEX runs_by_sweep ON runs(sweep_id);
CREATE INDEX runs_by_scenario ON runs(scenario_id);

-- One row per frame: data packs robots x 14 doubles (x y theta vx vy omega ex ey etheta e_norm
-- uce_r uce_l uci_r uci_l per robot) as little-endian IEEE 754, so values come back bit-exact.
CREATE TABLE samples (
  run_id        INTEGER NOT NULL REFERENCES runs(id) ON DELETE CASCADE,
  frame         INTEGER NOT NULL CHECK (frame >= 0),
  t             REAL NOT NULL,
  region_active INTEGER NOT NULL CHECK (region_active IN (0, 1)),
  data          BLOB NOT NULL,
  PRIMARY KEY (run_id, frame)
);
-- Time-range reads with a stride decide on (t, frame) from the index alone and fetch only the
-- blobs they return.
CREATE INDEX samples_by_time ON samples(run_id, t, frame);

CREATE TABLE events (
  id         INTEGER PRIMARY KEY,
  run_id     INTEGER NOT NULL REFERENCES runs(id) ON DELETE CASCADE,
  t          REAL NOT NULL,
  cmd        TEXT NOT NULL,
  params     TEXT NOT NULL CHECK (json_valid(params)),
  created_at TEXT NOT NULL
);
CREATE INDEX events_by_run ON events(run_id, t, id);
)sql",
};

}  // namespace

int LatestSchemaVersion() { return static_cast<int>(kMigrations.size()); }

int SchemaVersion(Db& db) {
  Statement query(db, "PRAGMA user_version");
  query.Step();
  return static_cast<int>(query.ColumnInt64(0));
}

void Migrate(Db& db) {
  const int latest = LatestSchemaVersion();
  // Fast path for every open after the first: no write lock taken.
  int version = SchemaVersion(db);
  if (version == latest) return;
  for (;;) {
    Transaction transaction(db, TransactionKind::kImmediate);
    // Read again under the write lock: another connection may have migrated meanwhile.
    version = SchemaVersion(db);
    if (version > latest) {
      throw DbError(SQLITE_ERROR,
                    "database '" + db.path() + "' has schema version " + std::to_string(version) +
                        ", newer than this build's " + std::to_string(latest) + "; use a newer guk",
                    "PRAGMA user_version");
    }
    if (version == latest) return;
    db.Exec(kMigrations[static_cast<std::size_t>(version)]);
    // PRAGMA takes no parameters; the number is ours, never user text.
    db.Exec("PRAGMA user_version=" + std::to_string(version + 1));
    transaction.Commit();
  }
}

}  // namespace guk::storage
