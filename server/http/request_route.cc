#include "server/http/request_route.h"

#include <utility>

namespace guk::http {

bool IsApiTarget(std::string_view target) {
  return target == "/api" || target.starts_with("/api/") || target.starts_with("/api?");
}

api::ApiResponse Route(const api::Api& api, const StaticFiles& files, const std::string& method,
                       const std::string& target, std::string body) {
  if (IsApiTarget(target)) return api.Handle({method, target, std::move(body)});
  if (method == "GET") return files.Get(target);
  api::ApiResponse answer =
      api::Error(405, "method_not_allowed", "files are read with GET or HEAD", "");
  answer.headers.emplace_back("Allow", "GET, HEAD");
  return answer;
}

Response ToResponse(api::ApiResponse&& answer, unsigned version, bool keep_alive, bool head) {
  Response res{static_cast<bhttp::status>(answer.status), version};
  res.set(bhttp::field::server, "guk/" GUK_VERSION);
  res.set(bhttp::field::content_type, answer.content_type);
  res.set(bhttp::field::cache_control, "no-store");
  for (const auto& [name, value] : answer.headers) res.set(name, value);
  res.keep_alive(keep_alive);
  if (head) {
    res.content_length(answer.body.size());
  } else {
    res.body() = std::move(answer.body);
    res.prepare_payload();
  }
  return res;
}

}  // namespace guk::http
