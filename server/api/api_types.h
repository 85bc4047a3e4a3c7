#pragma once

// The REST layer's own request and response, free of Beast: the HTTP session converts, the
// handlers (on the blocking pool, where SQLite may be used) only see these. An answer is one
// of three kinds: ready (its body whole), deferred (sent later by whoever has it) or streamed
// (its body in pieces or from a file).

#include <functional>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

#include <boost/asio/any_io_executor.hpp>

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

using Headers = std::vector<std::pair<std::string, std::string>>;

// The status line and headers of an answer.
struct Head {
  int status = 200;
  std::string content_type = "application/json";
  Headers headers;
};

// An answer known now, its body whole.
struct Ready : Head {
  std::string body;
};

// A web root file, sent by the connection straight from disk (server/http/static_files.h).
struct FileBody {
  std::string path;
};

// An answer whose body is sent as the socket takes it, never held whole in memory: pieces sent
// chunked, or a file.
struct Streamed : Head {
  std::variant<BodyPieces, FileBody> body;
};

struct ApiResponse;
// Where a deferred answer's completion handlers run (the blocking pool) and the function that
// sends the answer, which any thread may call once.
using Answer = std::function<void(ApiResponse)>;
using Executor = boost::asio::any_io_executor;

// An answer that waits for a worker or the writer: `start` is called on the blocking pool with
// the pool's executor (where the writer posts its completion handlers) and the function that
// sends the answer. Nothing waits on a thread meanwhile.
struct Deferred {
  std::function<void(const Executor& pool, Answer answer)> start;
};

struct ApiResponse : std::variant<Ready, Deferred, Streamed> {
  using variant::variant;
};

// The head of a ready or streamed answer (a deferred one has none yet: std::logic_error).
Head& HeadOf(ApiResponse& answer);
const Head& HeadOf(const ApiResponse& answer);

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
