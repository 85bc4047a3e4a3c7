#include "server/request_log.h"

#include <atomic>
#include <ctime>
#include <iostream>
#include <memory>
#include <mutex>
#include <sstream>

#include <nlohmann/json.hpp>

#include "server/api/api.h"
#include "server/metrics.h"

namespace guk::log {

namespace {

std::atomic<LogFormat> g_format{LogFormat::kText};
std::atomic<bool> g_enabled{false};
std::atomic<std::uint64_t> g_next_request{1};
std::mutex g_stderr;  // whole lines, never interleaved

// UTC with milliseconds: 2026-12-16T08:40:00.123Z.
std::string Now() {
  const auto now = std::chrono::system_clock::now();
  const std::time_t seconds = std::chrono::system_clock::to_time_t(now);
  const auto ms =
      std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()) % 1000;
  std::tm utc{};
  gmtime_r(&seconds, &utc);
  char text[40];
  const std::size_t n = std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%S", &utc);
  std::snprintf(text + n, sizeof text - n, ".%03dZ", static_cast<int>(ms.count()));
  return text;
}

void Write(const std::string& line) {
  std::lock_guard lock(g_stderr);
  std::cerr << line << '\n';
}

struct Pending {
  std::uint64_t id;
  std::string method;
  std::string target;
  std::string route;
  int status;
  std::chrono::steady_clock::time_point started;
  std::size_t bytes = 0;
};

void Finish(const Pending& p) {
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - p.started).count();
  metrics::CountRequest(p.route, p.method, p.status, seconds);
  if (!g_enabled) return;
  const std::string path = Redact(p.target);
  if (g_format == LogFormat::kJson) {
    Write(nlohmann::json({{"time", Now()},
                          {"event", "request"},
                          {"request_id", p.id},
                          {"method", p.method},
                          {"path", path},
                          {"route", p.route},
                          {"status", p.status},
                          {"bytes", p.bytes},
                          {"duration_ms", seconds * 1000}})
              .dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
    return;
  }
  char duration[32];
  std::snprintf(duration, sizeof duration, "%.3fms", seconds * 1000);
  std::ostringstream line;
  line << Now() << " request=" << p.id << ' ' << p.method << ' ' << path << ' ' << p.status << ' '
       << p.bytes << "B " << duration;
  Write(line.str());
}

}  // namespace

void SetFormat(LogFormat format) { g_format = format; }
void Enable(bool on) { g_enabled = on; }

std::string Redact(std::string_view target) {
  const std::size_t question = target.find('?');
  if (question == std::string_view::npos) return std::string(target);
  // Each parameter's key is decoded as the access check decodes it: ?tok%65n= is the token too.
  std::string out(target.substr(0, question));
  std::string_view query = target.substr(question + 1);
  char separator = '?';
  while (true) {
    const std::size_t amp = query.find('&');
    const std::string_view pair = query.substr(0, amp);
    const std::size_t eq = pair.find('=');
    out += separator;
    separator = '&';
    if (eq != std::string_view::npos && api::PercentDecode(pair.substr(0, eq)) == "token") {
      out.append(pair.substr(0, eq)).append("=***");
    } else {
      out.append(pair);
    }
    if (amp == std::string_view::npos) return out;
    query.remove_prefix(amp + 1);
  }
}

api::ApiResponse ObserveRequest(std::string_view method, std::string_view target,
                                api::ApiResponse answer,
                                std::chrono::steady_clock::time_point started) {
  api::Head& head = api::HeadOf(answer);
  auto pending = std::make_shared<Pending>(
      Pending{g_next_request++, std::string(method), std::string(target),
              api::RouteLabel(std::string(target)), head.status, started});
  head.headers.emplace_back("X-Request-Id", std::to_string(pending->id));
  auto* streamed = std::get_if<api::Streamed>(&answer);
  api::BodyPieces* pieces_of = streamed ? std::get_if<api::BodyPieces>(&streamed->body) : nullptr;
  if (!pieces_of) {
    const auto* ready = std::get_if<api::Ready>(&answer);
    pending->bytes = ready ? ready->body.size() : 0;
    Finish(*pending);
    return answer;
  }
  // A body sent in pieces is logged after its last piece, with what it handed on.
  *pieces_of = [pending, pieces = std::move(*pieces_of)]() -> std::optional<std::string> {
    std::optional<std::string> piece;
    try {
      piece = pieces();
    } catch (...) {
      Finish(*pending);
      throw;
    }
    if (piece) {
      pending->bytes += piece->size();
    } else {
      Finish(*pending);
    }
    return piece;
  };
  return answer;
}

void RunStatus(std::int64_t run_id, std::string_view status, double t) {
  if (!g_enabled) return;
  if (g_format == LogFormat::kJson) {
    Write(nlohmann::json(
              {{"time", Now()}, {"event", "run"}, {"run", run_id}, {"status", status}, {"t", t}})
              .dump());
    return;
  }
  std::ostringstream line;
  line << Now() << " run=" << run_id << ' ' << status << " t=" << t;
  Write(line.str());
}

void Message(std::string_view text) {
  if (g_format == LogFormat::kJson) {
    Write(nlohmann::json({{"time", Now()}, {"event", "message"}, {"message", text}}).dump());
    return;
  }
  std::string line = Now();
  line += ' ';
  line += text;
  Write(line);
}

}  // namespace guk::log
