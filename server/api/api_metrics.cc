// GET /api/metrics: Prometheus text format (version 0.0.4). Runs by status and the stored robot
// samples come from the database (read on this pool thread's own connection), queued and
// running runs from the manager, the rest from the process counters of metrics.h.

#include <filesystem>
#include <map>
#include <memory>

#include "server/api/handlers.h"
#include "server/metrics.h"
#include "server/storage/sqlite.h"

namespace guk::api {

namespace {

// A read connection of this thread for the aggregate queries (the Store has no GROUP BY).
storage::Db& MetricsDb(const std::string& path) {
  thread_local std::unique_ptr<storage::Db> db;
  thread_local std::string open_path;
  if (!db || open_path != path) {
    storage::DbOptions options;
    options.create = false;
    db = std::make_unique<storage::Db>(path, options);
    open_path = path;
  }
  return *db;
}

std::uintmax_t FileBytes(const std::string& path) {
  std::error_code ec;
  const std::uintmax_t bytes = std::filesystem::file_size(path, ec);
  return ec ? 0 : bytes;
}

}  // namespace

ApiResponse GetMetrics(const Call& call) {
  const ApiContext& context = call.context;
  storage::Db& db = MetricsDb(context.db_path);
  std::map<std::string, double> by_status;
  for (const char* status : {"queued", "running", "paused", "completed", "failed", "breached",
                             "cancelled", "interrupted"}) {
    by_status[status] = 0;
  }
  storage::Statement count(db, "SELECT status, COUNT(*) FROM runs GROUP BY status");
  while (count.Step()) by_status[count.ColumnText(0)] = static_cast<double>(count.ColumnInt64(1));
  storage::Statement live(db,
                          "SELECT COUNT(*) FROM runs WHERE mode = 'live' AND status IN "
                          "('queued', 'running', 'paused')");
  live.Step();
  storage::Statement samples(db, "SELECT COALESCE(SUM(frames * robots), 0) FROM runs");
  samples.Step();

  std::string out = "# HELP guk_runs Stored runs by status.\n# TYPE guk_runs gauge\n";
  for (const auto& [status, n] : by_status) {
    out +=
        "guk_runs{status=\"" + status + "\"} " + std::to_string(static_cast<long long>(n)) + "\n";
  }
  const runs::RunManager& manager = *context.manager;
  out += metrics::Sample("guk_runs_queued", "gauge", "Runs waiting for a worker.",
                         static_cast<double>(manager.queued()));
  out += metrics::Sample("guk_runs_running", "gauge", "Runs on a worker now (batch and live).",
                         static_cast<double>(manager.running()));
  out +=
      metrics::Sample("guk_live_runs", "gauge", "Live runs not finished (queued, running, paused).",
                      static_cast<double>(live.ColumnInt64(0)));
  out += metrics::Sample("guk_robot_samples_stored", "gauge",
                         "Robot samples (frames × robots) in the database.",
                         static_cast<double>(samples.ColumnInt64(0)));
  if (context.writer != nullptr) {
    const storage::StoreWriter::Stats stats = context.writer->stats();
    out += metrics::Sample("guk_frames_written_total", "counter",
                           "Frames committed to the database since the server started.",
                           static_cast<double>(stats.frames_written));
    out += metrics::Sample("guk_storage_errors_total", "counter", "Database writes that failed.",
                           static_cast<double>(stats.errors));
  }
  out += metrics::Sample(
      "guk_database_bytes", "gauge", "Size of the database file and its write-ahead log.",
      static_cast<double>(FileBytes(context.db_path) + FileBytes(context.db_path + "-wal")));
  out += metrics::RenderCounters();
  Ready answer;
  answer.content_type = "text/plain; version=0.0.4; charset=utf-8";
  answer.body = std::move(out);
  return answer;
}

}  // namespace guk::api
