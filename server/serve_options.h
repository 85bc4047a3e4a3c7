#pragma once

// `guk serve` options (DESIGN §4): where to listen, the database, the web root, the worker
// pool, every limit, access control, logging and retention, each with the default DESIGN gives.
// Every option is a flag `--NAME` and an environment variable `GUK_NAME` (upper case, '-' → '_');
// a flag wins over its variable. The table of options is in serve_flags.cc; CLI11 reads
// the command line.

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "engine/scenario_config.h"

namespace CLI {
class App;
}  // namespace CLI

namespace guk {

enum class LogFormat { kText, kJson };

struct ServeOptions {
  std::string host = "127.0.0.1";
  unsigned short port = 8080;  // 0: an ephemeral port, printed
  std::string db = "./data/guk.db";
  std::string web = "./web";
  int workers = 0;           // simulation threads; 0: one per core
  int io_threads = 2;        // Beast's I/O threads
  int blocking_threads = 4;  // API handlers: SQLite reads, parsing, validation
  std::size_t max_queued = 64;
  std::size_t max_body = std::size_t{16} << 20;
  std::size_t max_header = 8 << 10;
  int max_json_depth = 64;
  ScenarioLimits limits;  // expressions (4096 characters, nesting 64), robots, robot-frames
  std::size_t max_ws_message = 64 << 10;
  std::size_t max_sample_rows = 50'000'000;
  // Storage quotas, in bytes; 0: none. A run whose frames could exceed either
  // is refused with 507 before it starts; the database file never grows past max_db_bytes.
  std::int64_t max_run_bytes = 0;
  std::int64_t max_db_bytes = 0;
  // Events (commands) one run stores; a command past them is refused with 409 too_many_events.
  std::int64_t max_events_per_run = 10000;
  std::chrono::milliseconds request_timeout{15000};  // a whole request must arrive in this
  std::chrono::milliseconds idle_timeout{60000};     // keep-alive and WebSocket idle
  std::size_t max_live_runs = 1000;
  std::chrono::milliseconds live_idle_timeout{30 * 60 * 1000};  // no viewer, no command
  double max_frame_seconds = 60;                                // compute for one frame

  // Access control (server/http/access.h): with a token every change needs
  // `Authorization: Bearer TOKEN`; token_reads makes API reads need it too.
  std::string token;
  bool token_reads = false;
  std::vector<std::string> allowed_hosts;  // Host names besides loopback and the server's own
  // Origins (scheme://host[:port]) whose pages may change anything or open a stream, besides
  // the server's own (http:// and the Host a request names).
  std::vector<std::string> allowed_origins;

  LogFormat log_format = LogFormat::kText;

  // Retention (server/storage/retention.h): 0 keeps every finished run.
  long long retain_runs = 0;
  double retain_days = 0;

  bool check_config = false;  // parse, print the configuration, exit

  std::string slurm_spool;     // --slurm-spool DIR: enables "executor": "slurm" sweeps
  int slurm_max_parallel = 0;  // --slurm-max-parallel P: array tasks at once (0: Slurm's)
  std::string slurm_options;   // --slurm-options "…": extra sbatch options
};

// Where option values come from besides the command line: the process environment by default.
using Environment = std::function<std::optional<std::string>(const std::string& name)>;
std::optional<std::string> ProcessEnvironment(const std::string& name);

// One CLI11 option per row of the table (serve_flags.h) on `serve`, the `guk serve` command,
// with --help printing ServeUsage().
void AddServeOptions(CLI::App& serve);

// The options `serve` parsed, over the environment's GUK_* variables (a flag wins over its
// variable); nullopt with a message on stderr (naming the flag or the variable) when one is
// wrong.
std::optional<ServeOptions> ServeOptionsOf(const CLI::App& serve,
                                           const Environment& environment = ProcessEnvironment);

// `guk serve` arguments parsed as above; nullopt after a message on stderr (or, for --help,
// the usage on stdout).
std::optional<ServeOptions> ParseServeArgs(const std::vector<std::string>& args,
                                           const Environment& environment = ProcessEnvironment);

// `guk serve --help`: every option with its variable and default.
std::string ServeUsage();

// The resolved configuration, one `NAME=value` line per option (secrets masked).
std::string DescribeServeOptions(const ServeOptions& options);

}  // namespace guk
