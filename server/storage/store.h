#pragma once

// The run history in SQLite (DESIGN §4, §5): scenarios, runs, per-frame samples, events and
// sweeps. A Store is one connection with all its prepared statements (Nix's style); use one
// Store per thread. The server writes through a StoreWriter (writer.h) and reads through Stores
// of its own. Documents (scenario, summary, params, points) are JSON text the caller serialised.

#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "engine/run_status.h"
#include "server/storage/frame_blob.h"
#include "server/storage/sqlite.h"

namespace guk::storage {

// DESIGN §5's run statuses (engine/run_status.h), stored as their names.
using ::guk::IsFinished;
using ::guk::ParseRunStatus;
using ::guk::RunStatus;
using ::guk::RunStatusName;

enum class RunMode { kBatch, kLive };
std::string_view RunModeName(RunMode mode);  // "batch" or "live"
std::optional<RunMode> ParseRunMode(std::string_view name);

// A write for a run that does not exist (any more: it may have been deleted meanwhile).
class RunNotFound : public std::invalid_argument {
 public:
  explicit RunNotFound(std::int64_t run_id);
  std::int64_t run_id() const { return run_id_; }

 private:
  std::int64_t run_id_;
};

// An event past StoreOptions::max_events_per_run: not stored.
class EventLimitReached : public std::length_error {
 public:
  EventLimitReached(std::int64_t run_id, std::int64_t limit);
  std::int64_t run_id() const { return run_id_; }

 private:
  std::int64_t run_id_;
};

// Now as ISO-8601 UTC with milliseconds: "2024-05-01T12:34:56.789Z".
std::string UtcTimestamp();

struct ScenarioRow {
  std::int64_t id = 0;
  std::string name;
  std::string document;  // JSON
  std::string created_at;
};

struct NewRun {
  std::optional<std::int64_t> scenario_id;  // the saved scenario it came from, if any
  std::optional<std::int64_t> sweep_id;     // the sweep it belongs to, if any
  std::optional<std::int64_t> sweep_point;  // its point in that sweep (0-based)
  std::string name;
  RunMode mode = RunMode::kBatch;
  RunStatus status = RunStatus::kQueued;
  std::string scenario;  // the exact scenario JSON the engine runs
  std::string engine_version;
  // n + 1, the leader included: a frame holds robots × kValuesPerRobot values.
  std::int64_t robots = 0;
};

struct RunRow {
  std::int64_t id = 0;
  std::optional<std::int64_t> scenario_id;
  std::optional<std::int64_t> sweep_id;
  std::optional<std::int64_t> sweep_point;
  std::string name;
  RunMode mode = RunMode::kBatch;
  RunStatus status = RunStatus::kQueued;
  std::string scenario;  // JSON; empty in ListRuns(..., with_scenario = false)
  std::string engine_version;
  std::string created_at;
  std::optional<std::string> started_at;   // first time it was `running`
  std::optional<std::string> finished_at;  // when it reached a finished status
  std::optional<std::string> summary;      // JSON
  std::optional<std::string> error;
  std::int64_t frames = 0;  // frames stored so far
  std::int64_t robots = 0;
};

struct RunPage {
  std::vector<RunRow> runs;  // newest first
  std::int64_t total = 0;    // all runs, for paging
};

// Where a samples answer is: see Store::OpenFrames.
struct FrameCursor {
  std::int64_t run_id = 0;
  double from_t = 0, to_t = 0;  // widened bounds
  long stride = 1;
  long first = 0;  // the first frame index in the range
  long last = -1;  // the last one when the answer began
  long next = 0;   // the next index to return
  double next_t = 0;
  // Frames the answer holds at most: every stride-th index from first to last.
  std::int64_t frames() const { return last < first ? 0 : (last - first) / stride + 1; }
  bool done() const { return next > last; }
};

struct EventRow {
  std::int64_t id = 0;
  std::int64_t run_id = 0;
  double t = 0;  // simulated time the command took effect
  std::string cmd;
  std::string params;  // JSON
  std::string created_at;
};

struct SweepRow {
  std::int64_t id = 0;
  std::string name;
  std::string scenario;  // JSON
  std::string points;    // JSON array of gain objects
  std::string created_at;
};

inline constexpr std::int64_t kMaxEventsPerRun = 10000;

struct StoreOptions {
  DbOptions db;
  // Refuse writes on this connection (PRAGMA query_only) after the schema is up to date.
  bool read_only = false;
  // Events stored per run at most (a command flood stored 162 600 in 10 s without one);
  // AddEvent throws EventLimitReached beyond. 0: no limit.
  std::int64_t max_events_per_run = kMaxEventsPerRun;
  // A run's frames are sealed in compressed blocks of this many (frame_blob.h), fewer when
  // they would pass 512 KiB of doubles; the frames after its last full block wait one row each
  // until the run ends (SealFrames).
  long frames_per_block = 512;
};

class Store {
 public:
  // Opens (creating the file unless options.db.create is false) and migrates the schema.
  explicit Store(const std::string& path, StoreOptions options = {});
  ~Store();
  Store(Store&&) noexcept;
  Store& operator=(Store&&) noexcept;

  // Scenarios (newest first).
  std::int64_t CreateScenario(std::string_view name, std::string_view document);
  std::optional<ScenarioRow> GetScenario(std::int64_t id);
  std::vector<ScenarioRow> ListScenarios(std::int64_t limit = -1, std::int64_t offset = 0);
  std::int64_t CountScenarios();

  // Runs. Throws DbError on a constraint violation (e.g. a scenario_id that does not exist).
  std::int64_t CreateRun(const NewRun& run);
  std::optional<RunRow> GetRun(std::int64_t id);
  // Whether the run is there, without loading its scenario document.
  bool RunExists(std::int64_t id);
  // Its robots (n + 1), nullopt without the run.
  std::optional<std::int64_t> RunRobots(std::int64_t id);
  // limit < 0: all. The scenario documents are only loaded when asked for.
  RunPage ListRuns(std::int64_t limit, std::int64_t offset, bool with_scenario = false);
  std::int64_t CountRuns();
  // Sets the status; the first `running` sets started_at, the first finished status sets
  // finished_at (both to `at`). False when there is no such run.
  bool UpdateRunStatus(std::int64_t id, RunStatus status, const std::string& at = UtcTimestamp());
  // The run's end: a finished status (else std::invalid_argument), summary and error
  // (JSON text and a message, either may be absent) and finished_at = at.
  bool FinishRun(std::int64_t id, RunStatus status, const std::optional<std::string>& summary,
                 const std::optional<std::string>& error, const std::string& at = UtcTimestamp());
  // Deletes the run with its samples and events in one transaction. False when there is no
  // such run. The server deletes in steps instead (StoreWriter::DeleteRun):
  bool DeleteRun(std::int64_t id);
  // 1. hides the run from every read (it is `deleted`; false when there is no such run);
  bool MarkRunDeleted(std::int64_t id);
  // 2. deletes the first max_frames frames of a hidden run's samples; returns how many;
  std::int64_t DeleteSamplesPiece(std::int64_t id, std::int64_t max_frames);
  // 3. deletes the hidden run's row with its events (and any samples left).
  bool PurgeRun(std::int64_t id);
  // Runs hidden but not yet purged (a server stopped while deleting), with their robots.
  std::vector<std::pair<std::int64_t, std::int64_t>> DeletedRuns();
  // For server start: runs left queued, running or paused become interrupted (with
  // finished_at and an error text unless they had one). Returns how many.
  std::int64_t MarkInterrupted(const std::string& at = UtcTimestamp());

  // Samples. Appends the frames in one transaction and adds them to runs.frames. RunNotFound
  // without the run; every frame must hold run.robots × kValuesPerRobot values
  // (std::invalid_argument otherwise); an index already stored, or below the last one sealed
  // in a block, is a DbError (constraint). On any error nothing is written. Each time the
  // run's unsealed frames make a whole block they are sealed in one.
  void AppendFrames(std::int64_t run_id, std::span<const FrameRow> frames);
  // Seals the run's unsealed frames (a last block shorter than frames_per_block), once it has
  // ended. Returns how many frames it sealed. Reads are the same before and after.
  std::int64_t SealFrames(std::int64_t run_id);
  // Frames with from_t <= t <= to_t (simulated seconds, inclusive, with a tolerance of 1e-9 s,
  // relative above 1 s, so from = 0.3 finds the frame stored at 3 × 0.1), ordered by index:
  // the first one in the range and then every stride-th frame index after it. stride >= 1.
  std::vector<FrameRow> ReadFrames(std::int64_t run_id,
                                   double from_t = -std::numeric_limits<double>::infinity(),
                                   double to_t = std::numeric_limits<double>::infinity(),
                                   long stride = 1);
  // The same frames one at a time without holding them all (for CSV streaming); visit returns
  // false to stop early. Returns how many frames were visited.
  std::int64_t ForEachFrame(std::int64_t run_id, double from_t, double to_t, long stride,
                            const std::function<bool(const FrameRow&)>& visit);

  // A samples answer read in pieces: the range is fixed when it opens
  // (the first and last frame stored in [from_t, to_t], bounds as in ReadFrames), and each
  // ReadPiece is one short statement of its own, so a slow reader between two pieces holds no
  // read snapshot and the WAL can be checkpointed. Any Store on the same file may read a piece.
  FrameCursor OpenFrames(std::int64_t run_id, double from_t, double to_t, long stride);
  // Up to max_frames frames from where the cursor is, which then moves past them.
  std::vector<FrameRow> ReadPiece(FrameCursor& cursor, std::size_t max_frames);

  // Events (ordered by t, then insertion). AddEvent throws RunNotFound without the run.
  std::int64_t AddEvent(std::int64_t run_id, double t, std::string_view cmd,
                        std::string_view params, const std::string& at = UtcTimestamp());
  // limit < 0: all.
  std::vector<EventRow> ListEvents(std::int64_t run_id, std::int64_t limit = -1,
                                   std::int64_t offset = 0);
  std::int64_t CountEvents(std::int64_t run_id);

  // The bytes the database's pages hold (free pages not counted).
  std::int64_t UsedBytes();
  // Writes that would grow the file past max_bytes fail with SQLITE_FULL (PRAGMA
  // max_page_count), as a full disk would: the --max-db-bytes quota. 0 lifts the limit.
  void LimitBytes(std::int64_t max_bytes);

  // Sweeps: the sweep row; its runs are runs with sweep_id set (in creation order).
  std::int64_t CreateSweep(std::string_view name, std::string_view scenario,
                           std::string_view points);
  std::optional<SweepRow> GetSweep(std::int64_t id);
  // Newest first, without the scenario documents (scenario is empty); limit < 0: all.
  std::vector<SweepRow> ListSweeps(std::int64_t limit, std::int64_t offset);
  std::int64_t CountSweeps();
  std::vector<RunRow> ListSweepRuns(std::int64_t sweep_id);

  // The connection, e.g. for a Transaction that groups several operations (they nest).
  Db& db() { return db_; }

 private:
  struct Statements;
  StoreOptions options_;
  Db db_;
  std::unique_ptr<Statements> st_;  // declared after db_: finalized before it closes
  struct Samples;                   // store_samples.cc
  std::unique_ptr<Samples> samples_;
};

}  // namespace guk::storage
