#pragma once

// The REST layer's own request and response, free of Beast: the HTTP session converts, the
// handlers (on the blocking pool, where SQLite may be used) only see these.

#include <chrono>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

namespace guk::api {

struct ApiRequest {
  std::string method;  // "GET", "POST", ...
  std::string target;  // path and query as received
  std::string body;
};

// The next piece of a streamed body, or nullopt after the last one. Each call is one short task
// on the blocking pool (its own read of the database, so no snapshot is held between pieces);
// the connection writes the piece asynchronously and asks for the next once it is sent, so a
// slow reader holds neither a thread nor a WAL snapshot. Throws to cut the answer short.
using BodyPieces = std::function<std::optional<std::string>()>;

struct ApiResponse;
// An answer that waits for a worker or the writer: checked on the connection's strand without
// blocking, every few milliseconds, until it fills `out` and returns true; called once more with
// `last` = true at the deadline, when it must answer.
using AnswerPoll = std::function<bool(bool last, ApiResponse& out)>;

struct ApiResponse {
  int status = 200;
  std::string content_type = "application/json";
  std::string body;
  std::vector<std::pair<std::string, std::string>> headers;
  // When set, the answer comes later: this is called (on the blocking pool) with the function
  // that sends it, which any thread may call once. Nothing waits for it meanwhile.
  std::function<void(std::function<void(ApiResponse)> answer)> deferred;
  // When set, the body is these pieces, sent chunked instead of `body`: a large answer is never
  // held whole in memory.
  BodyPieces pieces;
  // When set, the body is this file, sent by the connection straight from disk (a web root
  // file, server/http/static_files.h): a file is never held in memory.
  std::string file;
  // When set, the answer is not known yet: see AnswerPoll. Nothing waits on a thread for it.
  AnswerPoll poll;
  std::chrono::milliseconds poll_deadline{2000};
};

ApiResponse Json(int status, const nlohmann::json& body);

// {"error": {"code", "message", "path"}} (DESIGN §4); extra keys go into the error object.
ApiResponse Error(int status, const std::string& code, const std::string& message,
                  const std::string& path = "", nlohmann::json extra = nlohmann::json::object());

// The target split into its decoded path and query parameters.
struct Target {
  std::string path;
  std::map<std::string, std::string> query;
  bool valid = true;  // false: a malformed percent-encoding
};
Target ParseTarget(const std::string& target);

// Decodes %XX; nullopt when an escape is malformed. '+' stays '+' (paths, not forms).
std::optional<std::string> PercentDecode(std::string_view text);

}  // namespace guk::api
