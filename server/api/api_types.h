#pragma once

// The REST layer's own request and response, free of Beast: the HTTP session converts, the
// handlers (on the blocking pool, where SQLite may be used) only see these.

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

// Sends one part of a streamed body; false when the client is gone (stop producing).
using BodyWriter = std::function<bool(std::string&& part)>;

struct ApiResponse {
  int status = 200;
  std::string content_type = "application/json";
  std::string body;
  std::vector<std::pair<std::string, std::string>> headers;
  // When set, the body is produced by this (on the blocking pool) and sent chunked, part by
  // part, instead of `body`: a large answer is never held whole in memory.
  std::function<void(const BodyWriter& write)> stream;
  // When set, the answer comes later: this is called (on the blocking pool) with the function
  // that sends it, which any thread may call once. Nothing waits for it meanwhile.
  std::function<void(std::function<void(ApiResponse)> answer)> deferred;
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
