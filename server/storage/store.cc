#include "server/storage/store.h"

#include <sqlite3.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <ctime>
#include <stdexcept>

#include "server/storage/schema.h"
#include "server/storage/store_samples.h"

namespace guk::storage {

namespace {

// The one number of a SELECT COUNT(*) statement.
std::int64_t Count(Statement& s) {
  ResetOnExit reset(s);
  s.Step();
  return s.ColumnInt64(0);
}

constexpr std::array<std::string_view, 2> kModeNames = {"batch", "live"};

// SELECT of the columns ReadRun() expects, in its order; `scenario` is the column or ''.
std::string SelectRuns(std::string_view scenario, std::string_view rest) {
  return "SELECT id, scenario_id, sweep_id, name, mode, status, " + std::string(scenario) +
         ", engine_version, created_at, started_at, finished_at, summary, error, frames, robots, "
         "sweep_point FROM runs " +
         std::string(rest);
}

std::optional<std::string> OptionalText(const Statement& s, int column) {
  if (s.ColumnIsNull(column)) return std::nullopt;
  return s.ColumnText(column);
}

std::optional<std::int64_t> OptionalInt64(const Statement& s, int column) {
  if (s.ColumnIsNull(column)) return std::nullopt;
  return s.ColumnInt64(column);
}

void BindOptional(Statement& s, int index, const std::optional<std::string>& value) {
  if (value) {
    s.BindText(index, *value);
  } else {
    s.BindNull(index);
  }
}

void BindOptional(Statement& s, int index, const std::optional<std::int64_t>& value) {
  if (value) {
    s.BindInt64(index, *value);
  } else {
    s.BindNull(index);
  }
}

RunRow ReadRun(const Statement& s) {
  RunRow row;
  row.id = s.ColumnInt64(0);
  row.scenario_id = OptionalInt64(s, 1);
  row.sweep_id = OptionalInt64(s, 2);
  row.name = s.ColumnText(3);
  const std::string mode = s.ColumnText(4);
  const std::string status = s.ColumnText(5);
  const auto parsed_mode = ParseRunMode(mode);
  const auto parsed_status = ParseRunStatus(status);
  if (!parsed_mode || !parsed_status) {
    throw DbError(
        SQLITE_CORRUPT,
        "run " + std::to_string(row.id) + " has mode '" + mode + "' and status '" + status + "'",
        s.sql());
  }
  row.mode = *parsed_mode;
  row.status = *parsed_status;
  row.scenario = s.ColumnText(6);
  row.engine_version = s.ColumnText(7);
  row.created_at = s.ColumnText(8);
  row.started_at = OptionalText(s, 9);
  row.finished_at = OptionalText(s, 10);
  row.summary = OptionalText(s, 11);
  row.error = OptionalText(s, 12);
  row.frames = s.ColumnInt64(13);
  row.robots = s.ColumnInt64(14);
  row.sweep_point = OptionalInt64(s, 15);
  return row;
}

ScenarioRow ReadScenario(const Statement& s) {
  return {s.ColumnInt64(0), s.ColumnText(1), s.ColumnText(2), s.ColumnText(3)};
}

}  // namespace

RunNotFound::RunNotFound(std::int64_t run_id)
    : std::invalid_argument("there is no run " + std::to_string(run_id)), run_id_(run_id) {}

EventLimitReached::EventLimitReached(std::int64_t run_id, std::int64_t limit)
    : std::length_error("run " + std::to_string(run_id) + " has its " + std::to_string(limit) +
                        " events already"),
      run_id_(run_id) {}

std::string_view RunModeName(RunMode mode) { return kModeNames[static_cast<std::size_t>(mode)]; }

std::optional<RunMode> ParseRunMode(std::string_view name) {
  for (std::size_t k = 0; k < kModeNames.size(); ++k) {
    if (kModeNames[k] == name) return static_cast<RunMode>(k);
  }
  return std::nullopt;
}

std::string UtcTimestamp() {
  const auto now = std::chrono::system_clock::now();
  const auto ms =
      std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count() % 1000;
  const std::time_t seconds = std::chrono::system_clock::to_time_t(now);
  std::tm utc{};
  gmtime_r(&seconds, &utc);
  char text[32];
  const std::size_t length = std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%S", &utc);
  return std::string(text, length) + "." + std::to_string(1000 + ms).substr(1) + "Z";
}

// Every statement of the store, prepared once per connection (Nix's `Stmts`).
struct Store::Statements {
  explicit Statements(const Db& db)
      : insert_scenario(db,
                        "INSERT INTO scenarios (name, document, created_at) VALUES (?1, ?2, ?3)"),
        get_scenario(db, "SELECT id, name, document, created_at FROM scenarios WHERE id = ?1"),
        list_scenarios(db,
                       "SELECT id, name, document, created_at FROM scenarios "
                       "ORDER BY id DESC LIMIT ?1 OFFSET ?2"),
        count_scenarios(db, "SELECT COUNT(*) FROM scenarios"),
        insert_run(db,
                   "INSERT INTO runs (scenario_id, sweep_id, name, mode, status, scenario, "
                   "engine_version, created_at, robots, sweep_point) "
                   "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10)"),
        get_run(db, SelectRuns("scenario", "WHERE id = ?1 AND deleted = 0")),
        list_runs(db,
                  SelectRuns("scenario", "WHERE deleted = 0 ORDER BY id DESC LIMIT ?1 OFFSET ?2")),
        list_runs_light(db,
                        SelectRuns("''", "WHERE deleted = 0 ORDER BY id DESC LIMIT ?1 OFFSET ?2")),
        count_runs(db, "SELECT COUNT(*) FROM runs WHERE deleted = 0"),
        update_status(db,
                      "UPDATE runs SET status = ?2, "
                      "started_at = CASE WHEN ?2 = 'running' THEN COALESCE(started_at, ?3) "
                      "ELSE started_at END, "
                      "finished_at = CASE WHEN ?4 THEN COALESCE(finished_at, ?3) "
                      "ELSE finished_at END "
                      "WHERE id = ?1 AND deleted = 0"),
        finish_run(db,
                   "UPDATE runs SET status = ?2, summary = ?3, error = ?4, finished_at = ?5 "
                   "WHERE id = ?1 AND deleted = 0"),
        mark_deleted(db, "UPDATE runs SET deleted = 1 WHERE id = ?1 AND deleted = 0"),
        purge_run(db, "DELETE FROM runs WHERE id = ?1 AND deleted = 1"),
        deleted_runs(db, "SELECT id, robots FROM runs WHERE deleted = 1 ORDER BY id"),
        mark_interrupted(db,
                         "UPDATE runs SET status = 'interrupted', "
                         "finished_at = COALESCE(finished_at, ?1), "
                         "error = COALESCE(error, 'the server stopped before the run finished') "
                         "WHERE status IN ('queued', 'running', 'paused') AND deleted = 0"),
        run_robots(db, "SELECT robots FROM runs WHERE id = ?1 AND deleted = 0"),
        insert_event(db,
                     "INSERT INTO events (run_id, t, cmd, params, created_at) "
                     "VALUES (?1, ?2, ?3, ?4, ?5)"),
        list_events(db,
                    "SELECT id, run_id, t, cmd, params, created_at FROM events "
                    "WHERE run_id = ?1 ORDER BY t, id LIMIT ?2 OFFSET ?3"),
        count_events(db, "SELECT COUNT(*) FROM events WHERE run_id = ?1"),
        insert_sweep(db,
                     "INSERT INTO sweeps (name, scenario, points, created_at) "
                     "VALUES (?1, ?2, ?3, ?4)"),
        get_sweep(db, "SELECT id, name, scenario, points, created_at FROM sweeps WHERE id = ?1"),
        list_sweep_runs(db,
                        SelectRuns("scenario", "WHERE sweep_id = ?1 AND deleted = 0 ORDER BY id")),
        list_sweeps(db,
                    "SELECT id, name, '', points, created_at FROM sweeps "
                    "ORDER BY id DESC LIMIT ?1 OFFSET ?2"),
        count_sweeps(db, "SELECT COUNT(*) FROM sweeps") {}

  Statement insert_scenario, get_scenario, list_scenarios, count_scenarios;
  Statement insert_run, get_run, list_runs, list_runs_light, count_runs;
  Statement update_status, finish_run, mark_deleted, purge_run, deleted_runs, mark_interrupted;
  Statement run_robots;
  Statement insert_event, list_events, count_events;
  Statement insert_sweep, get_sweep, list_sweep_runs, list_sweeps, count_sweeps;
};

Store::Store(const std::string& path, StoreOptions options)
    : options_(options), db_(path, options.db) {
  Migrate(db_);
  if (options.read_only) db_.Exec("PRAGMA query_only=ON");
  st_ = std::make_unique<Statements>(db_);
  samples_ = std::make_unique<Samples>(db_, options_.frames_per_block);
}

Store::~Store() = default;
Store::Store(Store&&) noexcept = default;
Store& Store::operator=(Store&&) noexcept = default;

// ---------------------------------------------------------------------------------------------
// Scenarios

std::int64_t Store::CreateScenario(std::string_view name, std::string_view document) {
  Statement& s = st_->insert_scenario;
  ResetOnExit reset(s);
  s.BindText(1, name).BindText(2, document).BindText(3, UtcTimestamp()).Run();
  return db_.LastInsertRowid();
}

std::optional<ScenarioRow> Store::GetScenario(std::int64_t id) {
  Statement& s = st_->get_scenario;
  ResetOnExit reset(s);
  s.BindInt64(1, id);
  if (!s.Step()) return std::nullopt;
  return ReadScenario(s);
}

std::int64_t Store::CountScenarios() { return Count(st_->count_scenarios); }

std::vector<ScenarioRow> Store::ListScenarios(std::int64_t limit, std::int64_t offset) {
  Statement& s = st_->list_scenarios;
  ResetOnExit reset(s);
  s.BindInt64(1, limit).BindInt64(2, offset);
  std::vector<ScenarioRow> rows;
  while (s.Step()) rows.push_back(ReadScenario(s));
  return rows;
}

// ---------------------------------------------------------------------------------------------
// Runs

std::int64_t Store::CreateRun(const NewRun& run) {
  if (run.robots < 0) throw std::invalid_argument("a run needs robots >= 0");
  Statement& s = st_->insert_run;
  ResetOnExit reset(s);
  BindOptional(s, 1, run.scenario_id);
  BindOptional(s, 2, run.sweep_id);
  s.BindText(3, run.name)
      .BindText(4, RunModeName(run.mode))
      .BindText(5, RunStatusName(run.status))
      .BindText(6, run.scenario)
      .BindText(7, run.engine_version)
      .BindText(8, UtcTimestamp())
      .BindInt64(9, run.robots);
  BindOptional(s, 10, run.sweep_point);
  s.Run();
  return db_.LastInsertRowid();
}

std::optional<RunRow> Store::GetRun(std::int64_t id) {
  Statement& s = st_->get_run;
  ResetOnExit reset(s);
  s.BindInt64(1, id);
  if (!s.Step()) return std::nullopt;
  return ReadRun(s);
}

RunPage Store::ListRuns(std::int64_t limit, std::int64_t offset, bool with_scenario) {
  // One snapshot for the page and the total.
  Transaction read(db_, TransactionKind::kDeferred);
  RunPage page;
  {
    Statement& s = with_scenario ? st_->list_runs : st_->list_runs_light;
    ResetOnExit reset(s);
    s.BindInt64(1, limit).BindInt64(2, offset);
    while (s.Step()) page.runs.push_back(ReadRun(s));
  }
  page.total = CountRuns();
  read.Commit();
  return page;
}

std::int64_t Store::CountRuns() { return Count(st_->count_runs); }

bool Store::UpdateRunStatus(std::int64_t id, RunStatus status, const std::string& at) {
  Statement& s = st_->update_status;
  ResetOnExit reset(s);
  s.BindInt64(1, id)
      .BindText(2, RunStatusName(status))
      .BindText(3, at)
      .BindInt64(4, IsFinished(status) ? 1 : 0)
      .Run();
  return db_.Changes() > 0;
}

bool Store::FinishRun(std::int64_t id, RunStatus status, const std::optional<std::string>& summary,
                      const std::optional<std::string>& error, const std::string& at) {
  if (!IsFinished(status)) {
    throw std::invalid_argument("FinishRun needs a finished status, got '" +
                                std::string(RunStatusName(status)) + "'");
  }
  Statement& s = st_->finish_run;
  ResetOnExit reset(s);
  s.BindInt64(1, id).BindText(2, RunStatusName(status));
  BindOptional(s, 3, summary);
  BindOptional(s, 4, error);
  s.BindText(5, at).Run();
  return db_.Changes() > 0;
}

bool Store::DeleteRun(std::int64_t id) {
  Transaction transaction(db_);
  if (!MarkRunDeleted(id)) return false;
  while (DeleteSamplesPiece(id, 4096) > 0) {
  }
  PurgeRun(id);
  transaction.Commit();
  return true;
}

bool Store::MarkRunDeleted(std::int64_t id) {
  Statement& s = st_->mark_deleted;
  ResetOnExit reset(s);
  s.BindInt64(1, id).Run();
  return db_.Changes() > 0;
}

bool Store::PurgeRun(std::int64_t id) {
  Statement& s = st_->purge_run;
  ResetOnExit reset(s);
  s.BindInt64(1, id).Run();
  return db_.Changes() > 0;
}

std::vector<std::pair<std::int64_t, std::int64_t>> Store::DeletedRuns() {
  Statement& s = st_->deleted_runs;
  ResetOnExit reset(s);
  std::vector<std::pair<std::int64_t, std::int64_t>> out;
  while (s.Step()) out.emplace_back(s.ColumnInt64(0), s.ColumnInt64(1));
  return out;
}

std::int64_t Store::UsedBytes() {
  const auto pragma = [this](const char* sql) {
    Statement s(db_, sql);
    s.Step();
    return s.ColumnInt64(0);
  };
  return pragma("PRAGMA page_size") *
         (pragma("PRAGMA page_count") - pragma("PRAGMA freelist_count"));
}

void Store::LimitBytes(std::int64_t max_bytes) {
  Statement size(db_, "PRAGMA page_size");
  size.Step();
  const std::int64_t page = size.ColumnInt64(0);
  size.Reset();
  // SQLite's own largest page count when lifted.
  const std::int64_t pages =
      max_bytes <= 0 ? 4294967294 : std::max<std::int64_t>(1, max_bytes / page);
  // PRAGMA takes no parameters; the number is computed here, never user text.
  db_.Exec("PRAGMA max_page_count=" + std::to_string(pages));
}

std::int64_t Store::MarkInterrupted(const std::string& at) {
  Statement& s = st_->mark_interrupted;
  ResetOnExit reset(s);
  s.BindText(1, at).Run();
  return db_.Changes();
}

// ---------------------------------------------------------------------------------------------
// Samples

bool Store::RunExists(std::int64_t id) {
  Statement& s = st_->run_robots;
  ResetOnExit reset(s);
  s.BindInt64(1, id);
  return s.Step();
}

std::optional<std::int64_t> Store::RunRobots(std::int64_t id) {
  Statement& s = st_->run_robots;
  ResetOnExit reset(s);
  s.BindInt64(1, id);
  if (!s.Step()) return std::nullopt;
  return s.ColumnInt64(0);
}

// ---------------------------------------------------------------------------------------------
// Events

std::int64_t Store::AddEvent(std::int64_t run_id, double t, std::string_view cmd,
                             std::string_view params, const std::string& at) {
  if (options_.max_events_per_run > 0 && CountEvents(run_id) >= options_.max_events_per_run) {
    throw EventLimitReached(run_id, options_.max_events_per_run);
  }
  Statement& s = st_->insert_event;
  ResetOnExit reset(s);
  s.BindInt64(1, run_id).BindDouble(2, t).BindText(3, cmd).BindText(4, params).BindText(5, at);
  try {
    s.Run();
  } catch (const DbError& e) {
    // run_id is the table's only foreign key.
    if (e.code() == SQLITE_CONSTRAINT_FOREIGNKEY) throw RunNotFound(run_id);
    throw;
  }
  return db_.LastInsertRowid();
}

std::int64_t Store::CountEvents(std::int64_t run_id) {
  Statement& s = st_->count_events;
  s.BindInt64(1, run_id);
  return Count(s);
}

std::vector<EventRow> Store::ListEvents(std::int64_t run_id, std::int64_t limit,
                                        std::int64_t offset) {
  Statement& s = st_->list_events;
  ResetOnExit reset(s);
  s.BindInt64(1, run_id).BindInt64(2, limit).BindInt64(3, offset);
  std::vector<EventRow> rows;
  while (s.Step()) {
    rows.push_back({s.ColumnInt64(0), s.ColumnInt64(1), s.ColumnDouble(2), s.ColumnText(3),
                    s.ColumnText(4), s.ColumnText(5)});
  }
  return rows;
}

// ---------------------------------------------------------------------------------------------
// Sweeps

std::int64_t Store::CreateSweep(std::string_view name, std::string_view scenario,
                                std::string_view points) {
  Statement& s = st_->insert_sweep;
  ResetOnExit reset(s);
  s.BindText(1, name).BindText(2, scenario).BindText(3, points).BindText(4, UtcTimestamp()).Run();
  return db_.LastInsertRowid();
}

std::optional<SweepRow> Store::GetSweep(std::int64_t id) {
  Statement& s = st_->get_sweep;
  ResetOnExit reset(s);
  s.BindInt64(1, id);
  if (!s.Step()) return std::nullopt;
  return SweepRow{s.ColumnInt64(0), s.ColumnText(1), s.ColumnText(2), s.ColumnText(3),
                  s.ColumnText(4)};
}

std::vector<SweepRow> Store::ListSweeps(std::int64_t limit, std::int64_t offset) {
  Statement& s = st_->list_sweeps;
  ResetOnExit reset(s);
  s.BindInt64(1, limit).BindInt64(2, offset);
  std::vector<SweepRow> rows;
  while (s.Step()) {
    rows.push_back(SweepRow{s.ColumnInt64(0), s.ColumnText(1), s.ColumnText(2), s.ColumnText(3),
                            s.ColumnText(4)});
  }
  return rows;
}

std::int64_t Store::CountSweeps() { return Count(st_->count_sweeps); }

std::vector<RunRow> Store::ListSweepRuns(std::int64_t sweep_id) {
  Statement& s = st_->list_sweep_runs;
  ResetOnExit reset(s);
  s.BindInt64(1, sweep_id);
  std::vector<RunRow> rows;
  while (s.Step()) rows.push_back(ReadRun(s));
  return rows;
}

}  // namespace guk::storage
