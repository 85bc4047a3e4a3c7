#include "server/http/request_route.h"

#include <utility>

#include "server/api/api_common.h"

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
  api::HeadOf(answer).headers.emplace_back("Allow", "GET, HEAD");
  return answer;
}

std::optional<std::int64_t> StreamRunId(const api::Target& target) {
  if (!target.valid) return std::nullopt;
  const std::optional<api::RouteMatch> route = api::MatchRoute(target.path);
  if (!route || route->pattern != "/api/runs/{id}/stream") return std::nullopt;
  return api::ParseId(route->captures.at(0));
}

Response ToResponse(api::ApiResponse&& answer, unsigned version, bool keep_alive, bool head) {
  return ToResponse(std::get<api::Ready>(std::move(answer)), version, keep_alive, head);
}

Response ToHeader(const api::Head& head, unsigned version, bool keep_alive) {
  Response res{static_cast<bhttp::status>(head.status), version};
  res.set(bhttp::field::server, "guk/" GUK_VERSION);
  res.set(bhttp::field::content_type, head.content_type);
  res.set(bhttp::field::cache_control, "no-store");
  for (const auto& [name, value] : head.headers) res.set(name, value);
  res.keep_alive(keep_alive);
  return res;
}

Response ToResponse(api::Ready&& answer, unsigned version, bool keep_alive, bool head) {
  Response res = ToHeader(answer, version, keep_alive);
  if (head) {
    res.content_length(answer.body.size());
  } else {
    res.body() = std::move(answer.body);
    res.prepare_payload();
  }
  return res;
}

}  // namespace guk::http
