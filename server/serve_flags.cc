#include "server/serve_flags.h"

#include <charconv>
#include <cmath>
#include <optional>
#include <sstream>

#include "server/http/access.h"

namespace guk::detail {

namespace {

template <class T>
bool ParseNumber(const std::string& text, T& out) {
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), out);
  return ec == std::errc() && end == text.data() + text.size();
}

std::string ShowNumber(double x) {
  std::ostringstream out;
  out << x;
  return out.str();
}

// An integer option in [lo, hi], reached through `field`.
template <class T, class Field>
ServeFlag Integer(std::string name, std::string value, std::string help, Field field, long long lo,
                  long long hi, std::string must) {
  return {std::move(name), std::move(value), std::move(help),
          [field, lo, hi, must](ServeOptions& o, const std::string& text) -> std::string {
            long long n = 0;
            if (!ParseNumber(text, n) || n < lo || n > hi) return must;
            field(o) = static_cast<T>(n);
            return "";
          },
          [field](const ServeOptions& o) { return std::to_string(field(o)); }};
}

template <class Field>
ServeFlag Seconds(std::string name, std::string help, Field field) {
  return {std::move(name), "SECONDS", std::move(help),
          [field](ServeOptions& o, const std::string& text) -> std::string {
            double x = 0;
            if (!ParseNumber(text, x) || !(x > 0) || x > 86400) return "seconds in (0, 86400]";
            field(o) = std::chrono::milliseconds(static_cast<long long>(std::llround(x * 1000)));
            return "";
          },
          [field](const ServeOptions& o) {
            return ShowNumber(static_cast<double>(field(o).count()) / 1000);
          }};
}

template <class Field>
ServeFlag Text(std::string name, std::string value, std::string help, Field field,
               bool secret = false) {
  return {std::move(name),
          std::move(value),
          std::move(help),
          [field](ServeOptions& o, const std::string& text) -> std::string {
            field(o) = text;
            return "";
          },
          [field](const ServeOptions& o) { return field(o); },
          secret};
}

template <class Field>
ServeFlag Switch(std::string name, std::string help, Field field) {
  return {std::move(name), "", std::move(help),
          [field](ServeOptions& o, const std::string& text) -> std::string {
            if (text == "1" || text == "true" || text == "yes" || text == "on") {
              field(o) = true;
            } else if (text == "0" || text == "false" || text == "no" || text == "off") {
              field(o) = false;
            } else {
              return "true or false (1/0, yes/no, on/off)";
            }
            return "";
          },
          [field](const ServeOptions& o) { return std::string(field(o) ? "true" : "false"); }};
}

constexpr long long kMaxThreads = 256;
constexpr long long kMaxCount = 10'000'000;
constexpr long long kMaxBytes = 1LL << 50;

}  // namespace

std::string EnvironmentName(std::string_view flag_name) {
  std::string out = "GUK_";
  for (const char c : flag_name) {
    out += c == '-' ? '_' : static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  }
  return out;
}

const std::vector<ServeFlag>& ServeFlags() {
  using O = ServeOptions;
  static const std::vector<ServeFlag> flags = {
      Text(
          "host", "ADDRESS", "address or name to listen on; not loopback: set a token",
          [](auto& o) -> auto& { return o.host; }),
      Integer<unsigned short>(
          "port", "PORT", "TCP port; 0 picks a free one and prints it",
          [](auto& o) -> auto& { return o.port; }, 0, 65535, "a port in [0, 65535]"),
      Text(
          "db", "FILE", "SQLite database (created with its folder)",
          [](auto& o) -> auto& { return o.db; }),
      Text(
          "web", "DIR", "web root of the dashboard", [](auto& o) -> auto& { return o.web; }),
      Integer<int>(
          "workers", "N", "simulation threads (default: one per core)",
          [](auto& o) -> auto& { return o.workers; }, 1, kMaxThreads,
          "a number of threads in [1, 256]"),
      Integer<int>(
          "io-threads", "N", "Beast I/O threads", [](auto& o) -> auto& { return o.io_threads; }, 1,
          kMaxThreads, "a number of threads in [1, 256]"),
      Integer<int>(
          "blocking-threads", "N", "API handler threads (SQLite reads, parsing)",
          [](auto& o) -> auto& { return o.blocking_threads; }, 1, kMaxThreads,
          "a number of threads in [1, 256]"),
      Integer<std::size_t>(
          "max-queued", "N", "runs waiting for a worker before 503 queue_full",
          [](auto& o) -> auto& { return o.max_queued; }, 1, kMaxCount, "a positive integer"),
      Integer<std::size_t>(
          "max-body", "BYTES", "request body (413 beyond)",
          [](auto& o) -> auto& { return o.max_body; }, 1, kMaxBytes, "a positive integer"),
      Integer<std::size_t>(
          "max-header", "BYTES", "request header (431 beyond)",
          [](auto& o) -> auto& { return o.max_header; }, 1, kMaxBytes, "a positive integer"),
      Integer<int>(
          "max-json-depth", "N", "nesting of a JSON body",
          [](auto& o) -> auto& { return o.max_json_depth; }, 1, kMaxCount, "a positive integer"),
      Integer<int>(
          "max-robots", "N", "robots in one scenario",
          [](auto& o) -> auto& { return o.limits.max_robots; }, 1, kMaxCount, "a positive integer"),
      {"max-robot-frames", "N", "robots × frames in one run",
       [](O& o, const std::string& text) -> std::string {
         double x = 0;
         if (!ParseNumber(text, x) || !(x >= 1) || !std::isfinite(x)) return "a number ≥ 1";
         o.limits.max_robot_frames = x;
         return "";
       },
       [](const O& o) { return ShowNumber(o.limits.max_robot_frames); }},
      Integer<std::size_t>(
          "max-expression", "CHARS", "characters in one expression",
          [](auto& o) -> auto& { return o.limits.expr.max_length; }, 1, kMaxCount,
          "a positive integer"),
      Integer<int>(
          "max-expression-depth", "N", "nesting in one expression",
          [](auto& o) -> auto& { return o.limits.expr.max_depth; }, 1, kMaxCount,
          "a positive integer"),
      Integer<std::size_t>(
          "max-ws-message", "BYTES", "WebSocket message from a client",
          [](auto& o) -> auto& { return o.max_ws_message; }, 1, kMaxBytes, "a positive integer"),
      Integer<std::size_t>(
          "max-sample-rows", "N", "rows (frames × robots) in one samples answer",
          [](auto& o) -> auto& { return o.max_sample_rows; }, 1, kMaxBytes, "a positive integer"),
      Seconds(
          "request-timeout", "a whole request must arrive within this",
          [](auto& o) -> auto& { return o.request_timeout; }),
      Seconds(
          "idle-timeout", "keep-alive and WebSocket idle time",
          [](auto& o) -> auto& { return o.idle_timeout; }),
      Integer<std::int64_t>(
          "max-run-bytes", "BYTES",
          "stored bytes one run may reach; 0: no limit (507 before it starts)",
          [](auto& o) -> auto& { return o.max_run_bytes; }, 0, kMaxBytes,
          "a number of bytes (0: no limit)"),
      Integer<std::int64_t>(
          "max-db-bytes", "BYTES",
          "size the database may reach; 0: no limit (507 before a run starts)",
          [](auto& o) -> auto& { return o.max_db_bytes; }, 0, kMaxBytes,
          "a number of bytes (0: no limit)"),
      Integer<std::int64_t>(
          "max-events-per-run", "N",
          "commands one run stores as events; then only stop (409 too_many_events)",
          [](auto& o) -> auto& { return o.max_events_per_run; }, 2, kMaxCount,
          "an integer of at least 2"),
      Integer<std::size_t>(
          "max-live-runs", "N", "live runs at once before 503 too_many_live_runs",
          [](auto& o) -> auto& { return o.max_live_runs; }, 1, kMaxCount, "a positive integer"),
      Seconds(
          "live-idle-timeout", "a live run with no viewer and no command ends `abandoned`",
          [](auto& o) -> auto& { return o.live_idle_timeout; }),
      {"max-frame-seconds", "SECONDS", "compute for one frame before its run fails",
       [](O& o, const std::string& text) -> std::string {
         double x = 0;
         if (!ParseNumber(text, x) || !(x > 0) || x > 1e7) return "seconds in (0, 1e7]";
         o.max_frame_seconds = x;
         return "";
       },
       [](const O& o) { return ShowNumber(o.max_frame_seconds); }},
      Text(
          "token", "TOKEN", "every change needs Authorization: Bearer TOKEN (default: none)",
          [](auto& o) -> auto& { return o.token; }, true),
      Switch(
          "token-reads", "API reads need the token too",
          [](auto& o) -> auto& { return o.token_reads; }),
      {"allowed-hosts", "H1,H2", "Host names accepted besides loopback and the server's own",
       [](O& o, const std::string& text) -> std::string {
         o.allowed_hosts.clear();
         std::size_t start = 0;
         while (start <= text.size()) {
           const std::size_t comma = std::min(text.find(',', start), text.size());
           if (comma > start) o.allowed_hosts.push_back(text.substr(start, comma - start));
           start = comma + 1;
         }
         return "";
       },
       [](const O& o) {
         std::string out;
         for (const std::string& h : o.allowed_hosts) out += (out.empty() ? "" : ",") + h;
         return out;
       }},
      {"allowed-origins", "O1,O2",
       "origins whose pages may change and stream, besides the server's own "
       "(https://guk.example.org)",
       [](O& o, const std::string& text) -> std::string {
         std::vector<std::string> origins;
         std::size_t start = 0;
         while (start <= text.size()) {
           const std::size_t comma = std::min(text.find(',', start), text.size());
           const std::string item = text.substr(start, comma - start);
           start = comma + 1;
           if (item.find_first_not_of(" \t") == std::string::npos) continue;
           const std::optional<std::string> origin = http::NormalOrigin(item);
           if (!origin || !(origin->starts_with("http://") || origin->starts_with("https://"))) {
             return "a comma-separated list of origins scheme://host[:port], http or https and "
                    "no path (https://guk.example.org,http://10.0.0.5:8080); '" +
                    item + "' is not one";
           }
           origins.push_back(*origin);
         }
         o.allowed_origins = std::move(origins);
         return "";
       },
       [](const O& o) {
         std::string out;
         for (const std::string& origin : o.allowed_origins) {
           out += (out.empty() ? "" : ",") + origin;
         }
         return out;
       }},
      {"log-format", "text|json", "request and run log lines on stderr",
       [](O& o, const std::string& text) -> std::string {
         if (text == "text") {
           o.log_format = LogFormat::kText;
         } else if (text == "json") {
           o.log_format = LogFormat::kJson;
         } else {
           return "text or json";
         }
         return "";
       },
       [](const O& o) { return std::string(o.log_format == LogFormat::kJson ? "json" : "text"); }},
      Integer<long long>(
          "retain-runs", "N", "keep the newest N finished runs (0: all)",
          [](auto& o) -> auto& { return o.retain_runs; }, 0, kMaxBytes, "a whole number ≥ 0"),
      {"retain-days", "DAYS", "delete finished runs older than this (0: never)",
       [](O& o, const std::string& text) -> std::string {
         double x = 0;
         if (!ParseNumber(text, x) || !(x >= 0) || x > 1e6) return "days in [0, 1e6]";
         o.retain_days = x;
         return "";
       },
       [](const O& o) { return ShowNumber(o.retain_days); }},
      Switch(
          "check-config", "print the resolved configuration and exit",
          [](auto& o) -> auto& { return o.check_config; }),
      Text(
          "slurm-spool", "DIR",
          "a folder the Slurm compute nodes share: sweeps may use \"executor\": \"slurm\"",
          [](auto& o) -> auto& { return o.slurm_spool; }),
      Integer<int>(
          "slurm-max-parallel", "P", "array tasks of one sweep at once (%P; 0: Slurm decides)",
          [](auto& o) -> auto& { return o.slurm_max_parallel; }, 0, 1'000'000, "an integer >= 0"),
      Text(
          "slurm-options", "\"OPTIONS\"", "extra sbatch options, split at spaces",
          [](auto& o) -> auto& { return o.slurm_options; }),
  };
  return flags;
}

}  // namespace guk::detail
