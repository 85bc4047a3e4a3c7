#include "server/serve_options.h"

#include <charconv>
#include <iostream>
#include <thread>

namespace guk {

const char* const kServeUsage =
    "usage: guk serve [--host 127.0.0.1] [--port 8080] [--db ./data/guk.db] [--web ./web]\n"
    "                 [--workers N] [--io-threads 2] [--blocking-threads 4] [--max-queued 64]\n"
    "                 [--max-body BYTES] [--max-header BYTES] [--max-json-depth 64]\n"
    "                 [--max-robots 100000] [--max-robot-frames 5e7] [--max-expression 4096]\n"
    "                 [--max-expression-depth 64] [--max-ws-message BYTES]\n"
    "                 [--max-sample-rows 50000000] [--request-timeout SECONDS]\n"
    "                 [--idle-timeout SECONDS] [--max-run-bytes BYTES] [--max-db-bytes BYTES]\n"
    "defaults: body 16 MiB, header 8 KiB, WebSocket message 64 KiB, request 15 s (a request\n"
    "must arrive whole in it), idle 60 s (keep-alive between requests, WebSocket), workers one\n"
    "per core, no storage quota (the free disk space still bounds a run)\n";

namespace {

constexpr long long kMaxThreads = 256;

template <class T>
bool ParseNumber(const std::string& text, T& out) {
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), out);
  return ec == std::errc() && end == text.data() + text.size();
}

}  // namespace

std::optional<ServeOptions> ParseServeArgs(const std::vector<std::string>& args) {
  ServeOptions o;
  for (std::size_t k = 0; k < args.size(); ++k) {
    std::string key = args[k];
    std::string value;
    if (const std::size_t eq = key.find('='); key.starts_with("--") && eq != std::string::npos) {
      value = key.substr(eq + 1);
      key = key.substr(0, eq);
    } else if (key.starts_with("--") && k + 1 < args.size()) {
      value = args[++k];
    } else {
      std::cerr << "error: unexpected argument '" << key << "'\n" << kServeUsage;
      return std::nullopt;
    }
    const auto bad = [&](const char* what) {
      std::cerr << "error: " << key << " must be " << what << ", got '" << value << "'\n";
      return std::nullopt;
    };
    long long n = 0;
    double x = 0;
    if (key == "--host") {
      o.host = value;
    } else if (key == "--db") {
      o.db = value;
    } else if (key == "--web") {
      o.web = value;
    } else if (key == "--port") {
      if (!ParseNumber(value, n) || n < 0 || n > 65535) return bad("a port in [0, 65535]");
      o.port = static_cast<unsigned short>(n);
    } else if (key == "--workers" || key == "--io-threads" || key == "--blocking-threads" ||
               key == "--max-json-depth" || key == "--max-expression-depth" ||
               key == "--max-robots") {
      if (!ParseNumber(value, n) || n < 1 || n > 10'000'000) return bad("a positive integer");
      const bool threads =
          key == "--workers" || key == "--io-threads" || key == "--blocking-threads";
      if (threads && n > kMaxThreads) return bad("a number of threads in [1, 256]");
      const int v = static_cast<int>(n);
      if (key == "--workers") o.workers = v;
      if (key == "--io-threads") o.io_threads = v;
      if (key == "--blocking-threads") o.blocking_threads = v;
      if (key == "--max-json-depth") o.max_json_depth = v;
      if (key == "--max-expression-depth") o.limits.expr.max_depth = v;
      if (key == "--max-robots") o.limits.max_robots = v;
    } else if (key == "--max-queued" || key == "--max-body" || key == "--max-header" ||
               key == "--max-expression" || key == "--max-ws-message" ||
               key == "--max-sample-rows") {
      if (!ParseNumber(value, n) || n < 1) return bad("a positive integer");
      const auto v = static_cast<std::size_t>(n);
      if (key == "--max-queued") o.max_queued = v;
      if (key == "--max-body") o.max_body = v;
      if (key == "--max-header") o.max_header = v;
      if (key == "--max-expression") o.limits.expr.max_length = v;
      if (key == "--max-ws-message") o.max_ws_message = v;
      if (key == "--max-sample-rows") o.max_sample_rows = v;
    } else if (key == "--max-run-bytes" || key == "--max-db-bytes") {
      if (!ParseNumber(value, n) || n < 0) return bad("a number of bytes (0: no limit)");
      (key == "--max-run-bytes" ? o.max_run_bytes : o.max_db_bytes) = n;
    } else if (key == "--max-robot-frames") {
      if (!ParseNumber(value, x) || !(x >= 1)) return bad("a number ≥ 1");
      o.limits.max_robot_frames = x;
    } else if (key == "--request-timeout" || key == "--idle-timeout") {
      if (!ParseNumber(value, x) || !(x > 0) || x > 86400) return bad("seconds in (0, 86400]");
      const auto ms = std::chrono::milliseconds(static_cast<long long>(x * 1000));
      (key == "--request-timeout" ? o.request_timeout : o.idle_timeout) = ms;
    } else {
      std::cerr << "error: unknown option '" << key << "'\n" << kServeUsage;
      return std::nullopt;
    }
  }
  if (o.workers == 0) o.workers = std::max(1u, std::thread::hardware_concurrency());
  return o;
}

}  // namespace guk
