// The routes of DESIGN §4: a path pattern (":x" captures one segment) and its methods. A path
// that matches no pattern is 404; a known path with another method is 405 with Allow.

#include "server/api/api.h"

#include <functional>
#include <string_view>

#include "server/api/handlers.h"
#include "server/foxglove/run_export.h"

namespace guk::api {

namespace {

using Handler = ApiResponse (*)(const Call&);

struct Route {
  std::vector<std::string_view> pattern;
  std::vector<std::pair<std::string_view, Handler>> methods;
};

ApiResponse StreamNeedsUpgrade(const Call&) {
  ApiResponse out = Error(426, "upgrade_required",
                          "this is a WebSocket endpoint: connect with ws://…/stream?fps=N", "");
  HeadOf(out).headers.emplace_back("Upgrade", "websocket");
  return out;
}

const std::vector<Route>& Routes() {
  static const std::vector<Route> routes = {
      {{"api", "health"}, {{"GET", Health}}},
      {{"api", "presets"}, {{"GET", ListPresetsHandler}}},
      {{"api", "presets", ":name"}, {{"GET", GetPreset}}},
      {{"api", "scenarios", "validate"}, {{"POST", ValidateScenario}}},
      {{"api", "scenarios", "trajectory"}, {{"POST", ScenarioTrajectory}}},
      {{"api", "scenarios"}, {{"GET", ListScenarios}, {"POST", CreateScenario}}},
      {{"api", "scenarios", ":id"}, {{"GET", GetScenario}}},
      {{"api", "runs"}, {{"GET", ListRuns}, {"POST", CreateRun}}},
      {{"api", "runs", ":id"}, {{"GET", GetRun}, {"DELETE", DeleteRun}}},
      {{"api", "runs", ":id", "samples"}, {{"GET", GetSamples}}},
      {{"api", "runs", ":id", "events"}, {{"GET", GetEvents}}},
      {{"api", "runs", ":id", "control"}, {{"POST", ControlRun}}},
      {{"api", "runs", ":id", "stream"}, {{"GET", StreamNeedsUpgrade}}},
      {{"api", "runs", ":id", "export.mcap"}, {{"GET", foxglove::ExportMcap}}},
      {{"api", "sweeps"}, {{"GET", ListSweeps}, {"POST", CreateSweep}}},
      {{"api", "sweeps", ":id"}, {{"GET", GetSweep}}},
      {{"api", "sweeps", ":id", "summary"}, {{"GET", GetSweepSummary}}},
      {{"api", "sweeps", ":id", "cancel"}, {{"POST", CancelSweep}}},
      {{"api", "metrics"}, {{"GET", GetMetrics}}},
      {{"api", "openapi.json"}, {{"GET", GetOpenApi}}},
  };
  return routes;
}

std::vector<std::string> Segments(std::string_view path) {
  std::vector<std::string> out;
  while (!path.empty()) {
    if (path.front() == '/') {
      path.remove_prefix(1);
      continue;
    }
    const std::size_t slash = path.find('/');
    out.emplace_back(path.substr(0, slash));
    path = slash == std::string_view::npos ? std::string_view() : path.substr(slash);
  }
  return out;
}

bool Match(const Route& route, const std::vector<std::string>& segments,
           std::vector<std::string>& captures) {
  if (route.pattern.size() != segments.size()) return false;
  captures.clear();
  for (std::size_t k = 0; k < segments.size(); ++k) {
    if (route.pattern[k].starts_with(':')) {
      captures.push_back(segments[k]);
    } else if (route.pattern[k] != segments[k]) {
      return false;
    }
  }
  return true;
}

}  // namespace

ApiResponse Api::Handle(const ApiRequest& request) const {
  const Target target = ParseTarget(request.target);
  if (!target.valid) return Error(400, "bad_request", "malformed percent-encoding in the URL", "");
  const std::vector<std::string> segments = Segments(target.path);
  std::vector<std::string> captures;
  for (const Route& route : Routes()) {
    if (!Match(route, segments, captures)) continue;
    std::string allow;
    for (const auto& [method, handler] : route.methods) {
      if (method == request.method) {
        try {
          return handler(Call{context_, request, target, captures});
        } catch (const storage::DbError& e) {
          return StorageError(e);
        } catch (const std::exception& e) {
          return Error(500, "internal_error", std::string("the server failed: ") + e.what(), "");
        }
      }
      allow += (allow.empty() ? "" : ", ") + std::string(method);
    }
    ApiResponse out =
        Error(405, "method_not_allowed",
              request.method + " is not allowed on " + target.path + "; allowed: " + allow, "");
    HeadOf(out).headers.emplace_back("Allow", allow);
    return out;
  }
  return Error(404, "not_found", "no API endpoint " + target.path, "");
}

namespace {

std::string OpenApiPath(const Route& route) {
  std::string out;
  for (const std::string_view part : route.pattern) {
    out += '/';
    if (part.starts_with(':')) {
      out += '{';
      out.append(part.substr(1));
      out += '}';
    } else {
      out.append(part);
    }
  }
  return out;
}

}  // namespace

std::string RouteLabel(const std::string& target) {
  const Target parsed = ParseTarget(target);
  if (!(parsed.path == "/api" || parsed.path.starts_with("/api/"))) return "static";
  const std::vector<std::string> segments = Segments(parsed.path);
  std::vector<std::string> captures;
  for (const Route& route : Routes()) {
    if (Match(route, segments, captures)) return OpenApiPath(route);
  }
  return "unmatched";
}

std::optional<RouteMatch> MatchRoute(const std::string& path) {
  const std::vector<std::string> segments = Segments(path);
  std::vector<std::string> captures;
  for (const Route& route : Routes()) {
    if (Match(route, segments, captures)) return RouteMatch{OpenApiPath(route), captures};
  }
  return std::nullopt;
}

std::vector<RouteInfo> RouteTable() {
  std::vector<RouteInfo> out;
  for (const Route& route : Routes()) {
    RouteInfo info{OpenApiPath(route), {}};
    for (const auto& [method, handler] : route.methods) info.methods.emplace_back(method);
    out.push_back(std::move(info));
  }
  return out;
}

}  // namespace guk::api
