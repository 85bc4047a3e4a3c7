// POST /api/scenarios/trajectory: the leader's reference q₀ʳ(t) and the formation offsets
// hᵢ(t) of a scenario over a time window, evaluated with the engine's own compiled expressions
// (BuildModel's ExpressionSet), so that the page draws exactly what the engine tracks instead
// of re-implementing the expression language.
//
// Body: {"scenario" | "preset" | "scenario_id", "from"?: 0, "to"?: t_end, "samples"?: 1001,
//        "formation"?: true}. Answer: {"t": [...], "leader": [[x, y, θ], ...] or null (network
// mode: the leader follows no path), "h": [[x₁, y₁, θ₁, x₂, …], ...] per sample or null,
// "edges": [[j, i], ...] (i hears j; leader links from 0) as the generators expanded them}.

#include <cmath>
#include <string>

#include "engine/model.h"
#include "engine/scenario/error_format.h"
#include "engine/scenario/scenario_json.h"
#include "server/api/handlers.h"

namespace guk::api {

using nlohmann::json;

namespace {

constexpr long kMaxSamples = 20001;
// Numbers in one answer at most (samples × 3 per follower): about 40 MB of JSON text.
constexpr double kMaxValues = 3e6;

// A finite number at `key` of the body, `fallback` when the key is absent.
std::variant<double, ApiResponse> ReadTime(const json& body, const char* key, double fallback) {
  const auto it = body.find(key);
  if (it == body.end()) return fallback;
  if (!it->is_number() || !std::isfinite(it->get<double>())) {
    return Error(400, "invalid_request",
                 std::string("must be a finite number of seconds, got ") + Describe(*it),
                 std::string("/") + key);
  }
  return it->get<double>();
}

// 422: the expression at base + list/row/column (h's rows are h_1..h_n, one per follower) has
// no finite value at t.
ApiResponse NotFinite(const std::string& base, const std::string& list, std::size_t row,
                      std::size_t column, double t) {
  const std::string path = base + list + (list == "/formation/h" ? "/" + std::to_string(row) : "") +
                           "/" + std::to_string(column);
  return Error(422, "not_finite", "has no finite value at t = " + FormatNumber(t), path);
}

}  // namespace

ApiResponse ScenarioTrajectory(const Call& call) {
  auto body_or = ParseBody(call);
  if (auto* error = std::get_if<ApiResponse>(&body_or)) return std::move(*error);
  const json& body = std::get<json>(body_or);
  auto source_or = ReadScenarioSource(call, body);
  if (auto* error = std::get_if<ApiResponse>(&source_or)) return std::move(*error);
  const ScenarioSource& source = std::get<ScenarioSource>(source_or);
  ParseResult parsed = ParseScenario(source.document, call.context.limits);
  if (!parsed.scenario) return InvalidScenario(parsed.errors, source.base);
  const Scenario& scenario = *parsed.scenario;

  auto from_or = ReadTime(body, "from", 0.0);
  if (auto* error = std::get_if<ApiResponse>(&from_or)) return std::move(*error);
  auto to_or = ReadTime(body, "to", scenario.sim.t_end);
  if (auto* error = std::get_if<ApiResponse>(&to_or)) return std::move(*error);
  const double from = std::get<double>(from_or);
  const double to = std::get<double>(to_or);
  if (to < from) {
    return Error(400, "invalid_request",
                 "must not be before from (" + FormatNumber(from) + "), got " + FormatNumber(to),
                 "/to");
  }
  long samples = 1001;
  if (const auto it = body.find("samples"); it != body.end()) {
    if (!it->is_number_integer() || it->get<long>() < 1 || it->get<long>() > kMaxSamples) {
      return Error(
          400, "invalid_request",
          "must be an integer from 1 to " + std::to_string(kMaxSamples) + ", got " + Describe(*it),
          "/samples");
    }
    samples = it->get<long>();
  }
  // The sample times are from + (to − from)·k/(samples − 1): a window that wide overflows.
  if (!std::isfinite(to - from) || !std::isfinite((to - from) * static_cast<double>(samples - 1))) {
    return Error(400, "invalid_request",
                 "the window from " + FormatNumber(from) + " to " + FormatNumber(to) +
                     " s is too wide to sample in double precision",
                 "/from");
  }
  bool with_formation = true;
  if (const auto it = body.find("formation"); it != body.end()) {
    if (!it->is_boolean()) {
      return Error(400, "invalid_request", "must be true or false, got " + Describe(*it),
                   "/formation");
    }
    with_formation = it->get<bool>();
  }
  const int followers = scenario.followers();
  if (with_formation && static_cast<double>(samples) * 3.0 * followers > kMaxValues) {
    return Error(400, "too_large",
                 std::to_string(samples) + " samples of " + std::to_string(followers) +
                     " formation offsets are more than " + FormatNumber(kMaxValues) +
                     " numbers; ask for fewer samples or \"formation\": false",
                 "/samples");
  }

  const Model model = BuildModel(scenario);
  const bool reference = model.leader_mode == LeaderMode::kReference;
  const std::size_t entries = 3 * static_cast<std::size_t>(followers);  // h₁..hₙ
  std::vector<double> h(entries), h_dot(entries), h_ddot(entries);
  Jet leader_ref[3];
  References::Scratch scratch;
  json times = json::array();
  json leader = reference ? json::array() : json(nullptr);
  json offsets = with_formation ? json::array() : json(nullptr);
  for (long k = 0; k < samples; ++k) {
    // The last sample is `to` itself, not from + (samples − 1)·step rounded.
    const double t = samples == 1 || k == samples - 1
                         ? (samples == 1 ? from : to)
                         : from + (to - from) * static_cast<double>(k) / (samples - 1);
    model.references.Evaluate(t, scratch, h.data(), h_dot.data(), h_ddot.data(), leader_ref);
    // JSON has no NaN or Inf: a value that is not finite is an answer about the scenario.
    for (int c = 0; reference && c < 3; ++c) {
      if (!std::isfinite(leader_ref[c].v)) return NotFinite(source.base, "/leader/q", 0, c, t);
    }
    for (std::size_t j = 0; with_formation && j < entries; ++j) {
      if (!std::isfinite(h[j])) return NotFinite(source.base, "/formation/h", j / 3, j % 3, t);
    }
    times.push_back(t);
    if (reference) leader.push_back({leader_ref[0].v, leader_ref[1].v, leader_ref[2].v});
    if (with_formation) {
      json row = json::array();
      for (std::size_t j = 0; j < entries; ++j) row.push_back(h[j]);
      offsets.push_back(std::move(row));
    }
  }
  // The graph as the engine expanded it (generators included): the page draws it as arrows.
  json edges = json::array();
  for (const Edge& e : scenario.edges) edges.push_back({e.from, e.to});
  for (const LeaderLink& l : scenario.leader_links) edges.push_back({0, l.to});
  return Json(200, {{"t", std::move(times)},
                    {"edges", std::move(edges)},
                    {"leader", std::move(leader)},
                    {"h", std::move(offsets)},
                    {"followers", followers},
                    {"leader_mode", reference ? "reference" : "network"},
                    {"t_end", scenario.sim.t_end}});
}

}  // namespace guk::api
