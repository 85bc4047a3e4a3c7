#pragma once

// The REST API of DESIGN §4/§5 under /api. Handle() runs on the blocking pool, never on an I/O
// thread: handlers read SQLite through a connection of their own thread and write through the
// StoreWriter.

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "engine/scenario_config.h"
#include "server/api/api_types.h"
#include "server/runs/run_manager.h"
#include "server/storage/writer.h"

namespace guk::sweeps {
class SlurmExecutor;
}

namespace guk::api {

struct ApiContext {
  std::string db_path;
  storage::StoreWriter* writer = nullptr;
  runs::RunManager* manager = nullptr;
  ScenarioLimits limits;
  int max_json_depth = 64;
  std::size_t max_sample_rows = 50'000'000;  // rows (frames × robots) in one samples answer
  sweeps::SlurmExecutor* slurm = nullptr;    // --slurm-spool: sweeps with "executor": "slurm"
  std::int64_t max_run_bytes = 0;            // --max-run-bytes; 0: none
  std::int64_t max_db_bytes = 0;             // --max-db-bytes; 0: none
};

// What a WebSocket viewer starts with: the run to follow, or a finished run's hello and end.
// A live viewer's hello is made once it has joined the run (LiveHello): its history must end
// exactly before the first live frame the join gave it.
struct StreamStart {
  runs::Message hello;                      // a finished run's
  std::shared_ptr<runs::ActiveRun> active;  // null when the run has finished
  runs::Message end;                        // when it has finished
  nlohmann::json hello_base;                // an active run's hello before the join
};

class Api {
 public:
  explicit Api(ApiContext context) : context_(std::move(context)) {}

  ApiResponse Handle(const ApiRequest& request) const;
  // The stream of a run; nullopt when there is no such run.
  std::optional<StreamStart> PrepareStream(std::int64_t run_id, int fps) const;
  // The hello of a viewer that has joined an active run, which says how to fetch the frames
  // before its first live one: `done(hello)` is posted to `where` once the writer has stored
  // them (every write queued before the call). Nothing waits meanwhile.
  void LiveHello(const StreamStart& start, const runs::ViewerJoin& join, const Executor& where,
                 std::function<void(runs::Message hello)> done) const;

  const ApiContext& context() const { return context_; }

 private:
  ApiContext context_;
};

// The route pattern a target matches, as the OpenAPI document writes it ("/api/runs/{id}"):
// "static" outside /api, "unmatched" for an unknown API path (for logs and metrics).
std::string RouteLabel(const std::string& target);

// The route of the table a path matches: its pattern as RouteLabel writes it and the segments
// its ":x" parts captured; nullopt when no route matches.
struct RouteMatch {
  std::string pattern;
  std::vector<std::string> captures;
};
std::optional<RouteMatch> MatchRoute(const std::string& path);

// Every route of the table: its pattern and methods (the OpenAPI test checks each is documented).
struct RouteInfo {
  std::string path;
  std::vector<std::string> methods;
};
std::vector<RouteInfo> RouteTable();

}  // namespace guk::api
