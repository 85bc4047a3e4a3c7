#include "server/storage/schema.h"

#include <sqlite3.h>

#include <array>
#include <string>

namespace guk::storage {

namespace {

// Migration k (1-based) takes user_version from k - 1 to k. Append new ones; never edit one
// that has shipped. Timestamps are ISO-8601 UTC text ("2024-05-01T12:00:00.000Z"); JSON columns
// are checked with json_valid so a half-written document cannot get in.
constexpr std::array<const char*, 5> kMigrations = {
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
    // 2: ids are never reused (without AUTOINCREMENT a stale DELETE of run 4
    // deleted the next run given id 4), and a run being deleted is hidden at once (`deleted`)
    // while its samples go in batches that each hold the writer briefly. The tables are rebuilt
    // as SQLite's ALTER TABLE documentation describes, with foreign keys off (see Migrate).
    R"sql(
CREATE TABLE scenarios_v2 (
  id         INTEGER PRIMARY KEY AUTOINCREMENT,
  name       TEXT NOT NULL,
  document   TEXT NOT NULL CHECK (json_valid(document)),
  created_at TEXT NOT NULL
);
INSERT INTO scenarios_v2 (id, name, document, created_at)
  SELECT id, name, document, created_at FROM scenarios;
DROP TABLE scenarios;
ALTER TABLE scenarios_v2 RENAME TO scenarios;

CREATE TABLE sweeps_v2 (
  id         INTEGER PRIMARY KEY AUTOINCREMENT,
  name       TEXT NOT NULL,
  scenario   TEXT NOT NULL CHECK (json_valid(scenario)),
  points     TEXT NOT NULL CHECK (json_valid(points)),
  created_at TEXT NOT NULL
);
INSERT INTO sweeps_v2 (id, name, scenario, points, created_at)
  SELECT id, name, scenario, points, created_at FROM sweeps;
DROP TABLE sweeps;
ALTER TABLE sweeps_v2 RENAME TO sweeps;

CREATE TABLE runs_v2 (
  id             INTEGER PRIMARY KEY AUTOINCREMENT,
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
  robots         INTEGER NOT NULL CHECK (robots >= 0),
  deleted        INTEGER NOT NULL DEFAULT 0 CHECK (deleted IN (0, 1))
);
INSERT INTO runs_v2 (id, scenario_id, sweep_id, name, mode, status, scenario, engine_version,
                     created_at, started_at, finished_at, summary, error, frames, robots)
  SELECT id, scenario_id, sweep_id, name, mode, status, scenario, engine_version, created_at,
         started_at, finished_at, summary, error, frames, robots FROM runs;
DROP TABLE runs;
ALTER TABLE runs_v2 RENAME TO runs;
CREATE INDEX runs_by_status ON runs(status);
CREATE INDEX runs_by_sweep ON runs(sweep_id);
CREATE INDEX runs_by_scenario ON runs(scenario_id);
CREATE INDEX runs_deleted ON runs(deleted) WHERE deleted = 1;
)sql",
    // 3: a sweep's run knows its point, so that the summary joins on it and a deleted run
    // leaves the other points where they are. The runs stored before it are given the points
    // in creation order, as they were made.
    R"sql(
ALTER TABLE runs ADD COLUMN sweep_point INTEGER CHECK (sweep_point IS NULL OR sweep_point >= 0);
UPDATE runs SET sweep_point = (SELECT COUNT(*) FROM runs AS earlier
                               WHERE earlier.sweep_id = runs.sweep_id AND earlier.id < runs.id)
  WHERE sweep_id IS NOT NULL;
)sql",
    // 4: what the Slurm executor keeps (server/sweeps/slurm_tables.h): each Slurm sweep's job
    // and spool folder, the end of each of its points and the imports under way. A server
    // before this migration created these tables itself when missing, with these very columns,
    // so a file may already hold some of them with their rows: those stay as they are.
    R"sql(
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
)sql",
    // 5: a run's frames sealed in blocks (server/storage/frame_blob.h): each row holds the frames
    // first_frame..last_frame (t_first..t_last), compressed. The frames not yet sealed stay one
    // row each in samples, as do all frames stored before this migration.
    R"sql(
CREATE TABLE sample_blocks (
  run_id      INTEGER NOT NULL REFERENCES runs(id) ON DELETE CASCADE,
  first_frame INTEGER NOT NULL CHECK (first_frame >= 0),
  last_frame  INTEGER NOT NULL CHECK (last_frame >= first_frame),
  t_first     REAL NOT NULL,
  t_last      REAL NOT NULL,
  frames      INTEGER NOT NULL CHECK (frames > 0),
  data        BLOB NOT NULL,
  PRIMARY KEY (run_id, first_frame)
);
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
  // A migration that rebuilds a table drops the old one, and with foreign keys on that drop
  // would delete (cascade) every sample and event of every run. The pragma has no effect inside
  // a transaction, so it is switched here, around the loop, and back on however it ends.
  db.Exec("PRAGMA foreign_keys=OFF");
  struct ForeignKeysBackOn {
    Db& db;
    ~ForeignKeysBackOn() {
      try {
        db.Exec("PRAGMA foreign_keys=ON");
      } catch (...) {
      }
    }
  } back_on{db};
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
    // The rebuilt tables must still hold together before the version moves on.
    {
      Statement check(db, "PRAGMA foreign_key_check");
      if (check.Step()) {
        throw DbError(SQLITE_CONSTRAINT_FOREIGNKEY,
                      "migration " + std::to_string(version + 1) + " of '" + db.path() +
                          "' left a dangling reference in table " + check.ColumnText(0),
                      check.sql());
      }
    }
    // PRAGMA takes no parameters; the number is ours, never user text.
    db.Exec("PRAGMA user_version=" + std::to_string(version + 1));
    transaction.Commit();
  }
}

}  // namespace guk::storage
