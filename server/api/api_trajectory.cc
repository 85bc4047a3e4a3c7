// POST /api/scenarios/trajectory: the leader's reference q₀ʳ(t) and the formation offsets
// hᵢ(t) of a scenario over a time window, evaluated with the engine's own compiled expressions
// (engine/trajectory_sampling.h), so that the page draws exactly what the engine tracks instead
// of re-implementing the expression language.
//
// Body: {"scenario" | "preset" | "scenario_id", "from"?: 0, "to"?: t_end, "samples"?: 1001,
//        "formation"?: true, "initial"?: false}. Answer: {"t": [...], "leader": [[x, y, θ], ...] or
//        null (network
// mode: the leader follows no path), "h": [[x₁, y₁, θ₁, x₂, …], ...] per sample or null,
// "edges": [[j, i], ...] (i hears j; leader links from 0) as the generators expanded them, and
// with "initial": true "initial": [[x, y, θ], ...] of robots 0..n (a generator's placement)}.
// With "level_sets": {"t", "x": [x0, x1], "y": [y0, y1], "n"?: 201}, the answer adds
// "level_sets": [{"constraint", "name", "curves": [{"bound", "level", "segments":
// [[xa, ya, xb, yb], ...]}]}]: the bounds at t of the constraints that are regions in the
// plane (engine/constraint_level_sets.h), traced on n × n points of that rectangle. The page
// draws them from the engine's g rather than evaluating g itself, as it does the paths.

#include <cmath>
#include <optional>
#include <string>
#include <utility>
#include <variant>

#include "engine/constraint_level_sets.h"
#include "engine/model.h"
#include "engine/scenario/error_format.h"
#include "engine/scenario/reader.h"
#include "engine/scenario/scenario_json.h"
#include "engine/trajectory_sampling.h"
#include "server/api/handlers.h"

namespace guk::api {

using nlohmann::json;

namespace {

constexpr long kMaxSamples = 20001;
// Numbers in one answer at most (samples × 3 per follower): about 40 MB of JSON text.
constexpr double kMaxValues = 3e6;

// 422: the expression at base + /leader/q/column or /formation/h/row/column (h's rows are
// h_1..h_n, one per follower) has no finite value at t.
ApiResponse NotFinite(const std::string& base, const NonFiniteSample& bad) {
  std::string path = base;
  path += bad.leader ? "/leader/q" : "/formation/h";
  if (!bad.leader) {
    path += '/';
    path += std::to_string(bad.row);
  }
  path += '/';
  path += std::to_string(bad.column);
  return Error(422, "not_finite", "has no finite value at t = " + FormatNumber(bad.t), path);
}

constexpr long long kMaxLevelSetPoints = 501;  // per side of the grid: 2.5e5 evaluations of g

// The "level_sets" request at /level_sets: the grid, or the first error.
std::variant<std::pair<double, PlaneGrid>, ApiResponse> ReadLevelSetRequest(const json& request) {
  detail::Errors errors;
  if (!detail::ExpectObject(request, "/level_sets", "with t, x and y", errors)) {
    return Error(400, "invalid_request", errors.front().message, errors.front().path);
  }
  const detail::ObjectReader reader(request, "/level_sets", errors);
  reader.RejectUnknownKeys({"t", "x", "y", "n"});
  const std::optional<double> t = reader.RequiredNumber("t");
  const std::optional<long long> n = reader.Integer("n");
  PlaneGrid grid;
  for (const char* axis : {"x", "y"}) {
    const json* range = reader.Require(axis);
    const std::string path = reader.PathOf(axis);
    if (range == nullptr) continue;
    if (!range->is_array() || range->size() != 2 || !(*range)[0].is_number() ||
        !(*range)[1].is_number() || !((*range)[0].get<double>() < (*range)[1].get<double>()) ||
        !std::isfinite((*range)[1].get<double>() - (*range)[0].get<double>())) {
      errors.push_back({path, "must be [low, high] with low < high, got " + range->dump()});
      continue;
    }
    (axis[0] == 'x' ? grid.x0 : grid.y0) = (*range)[0].get<double>();
    (axis[0] == 'x' ? grid.x1 : grid.y1) = (*range)[1].get<double>();
  }
  if (n && (*n < 2 || *n > kMaxLevelSetPoints)) {
    errors.push_back({reader.PathOf("n"), "must be an integer from 2 to " +
                                              std::to_string(kMaxLevelSetPoints) + ", got " +
                                              std::to_string(*n)});
  }
  if (!errors.empty()) {
    return Error(400, "invalid_request", errors.front().message, errors.front().path);
  }
  grid.nx = grid.ny = static_cast<int>(n.value_or(201));
  return std::pair{*t, grid};
}

json LevelSetsJson(const std::vector<ConstraintLevelSet>& sets) {
  json out = json::array();
  for (const ConstraintLevelSet& set : sets) {
    json curves = json::array();
    for (const LevelSetCurve& curve : set.curves) {
      curves.push_back(
          {{"bound", curve.bound}, {"level", curve.level}, {"segments", curve.segments}});
    }
    out.push_back(
        {{"constraint", set.constraint}, {"name", set.name}, {"curves", std::move(curves)}});
  }
  return out;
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

  // The window: typed reads at their pointers, a misspelt key refused (the first error answers).
  detail::Errors errors;
  const detail::ObjectReader reader(body, "", errors);
  reader.RejectUnknownKeys({"scenario", "preset", "scenario_id", "from", "to", "samples",
                            "formation", "initial", "level_sets"});
  const std::optional<double> from_read = reader.Number("from");
  const std::optional<double> to_read = reader.Number("to");
  const std::optional<long long> samples_read = reader.Integer("samples");
  const std::optional<bool> formation_read = reader.Bool("formation");
  const std::optional<bool> initial_read = reader.Bool("initial");
  if (!errors.empty()) {
    return Error(400, "invalid_request", errors.front().message, errors.front().path);
  }
  const double from = from_read.value_or(0.0);
  const double to = to_read.value_or(scenario.sim.t_end);
  if (to < from) {
    return Error(400, "invalid_request",
                 "must not be before from (" + FormatNumber(from) + "), got " + FormatNumber(to),
                 "/to");
  }
  const long samples = static_cast<long>(samples_read.value_or(1001));
  if (samples_read && (*samples_read < 1 || *samples_read > kMaxSamples)) {
    return Error(400, "invalid_request",
                 "must be an integer from 1 to " + std::to_string(kMaxSamples) + ", got " +
                     Describe(*reader.Find("samples")),
                 "/samples");
  }
  // The sample times are from + (to − from)·k/(samples − 1): a window that wide overflows.
  if (!std::isfinite(to - from) || !std::isfinite((to - from) * static_cast<double>(samples - 1))) {
    return Error(400, "invalid_request",
                 "the window from " + FormatNumber(from) + " to " + FormatNumber(to) +
                     " s is too wide to sample in double precision",
                 "/from");
  }
  const bool with_formation = formation_read.value_or(true);
  const int followers = scenario.followers();
  if (with_formation && static_cast<double>(samples) * 3.0 * followers > kMaxValues) {
    return Error(400, "too_large",
                 std::to_string(samples) + " samples of " + std::to_string(followers) +
                     " formation offsets are more than " + FormatNumber(kMaxValues) +
                     " numbers; ask for fewer samples or \"formation\": false",
                 "/samples");
  }

  std::optional<std::pair<double, PlaneGrid>> level_sets;
  if (const json* request = reader.Find("level_sets")) {
    auto read = ReadLevelSetRequest(*request);
    if (auto* error = std::get_if<ApiResponse>(&read)) return std::move(*error);
    level_sets = std::get<std::pair<double, PlaneGrid>>(read);
  }

  const Model model = BuildModel(scenario);
  const bool reference = model.leader_mode == LeaderMode::kReference;
  auto sampled = SampleTrajectory(model, {from, to, samples, with_formation});
  // JSON has no NaN or Inf: a value that is not finite is an answer about the scenario.
  if (const auto* bad = std::get_if<NonFiniteSample>(&sampled)) {
    return NotFinite(source.base, *bad);
  }
  const TrajectorySamples& out = std::get<TrajectorySamples>(sampled);
  json times = out.t;
  json leader = reference ? json::array() : json(nullptr);
  for (const auto& q : out.leader) leader.push_back({q[0], q[1], q[2]});
  json offsets = with_formation ? json::array() : json(nullptr);
  const std::size_t entries = 3 * static_cast<std::size_t>(followers);  // h₁..hₙ
  for (std::size_t k = 0; with_formation && k < out.t.size(); ++k) {
    offsets.push_back(
        std::vector<double>(out.h.begin() + static_cast<std::ptrdiff_t>(k * entries),
                            out.h.begin() + static_cast<std::ptrdiff_t>((k + 1) * entries)));
  }
  // The graph as the engine expanded it (generators included): the page draws it as arrows.
  json edges = json::array();
  for (const Edge& e : scenario.edges) edges.push_back({e.from, e.to});
  for (const LeaderLink& l : scenario.leader_links) edges.push_back({0, l.to});
  json answer = {
      {"t", std::move(times)},       {"edges", std::move(edges)},
      {"leader", std::move(leader)}, {"h", std::move(offsets)},
      {"followers", followers},      {"leader_mode", reference ? "reference" : "network"},
      {"t_end", scenario.sim.t_end}};
  // Where the robots start, as the engine placed them (the page draws a generator's circle).
  if (initial_read.value_or(false)) {
    json initial = json::array();
    for (const RobotInitial& q : scenario.robots) initial.push_back({q.x, q.y, q.theta});
    answer["initial"] = std::move(initial);
  }
  if (level_sets) {
    answer["level_sets"] =
        LevelSetsJson(SampleConstraintLevelSets(scenario, level_sets->first, level_sets->second));
  }
  return Json(200, std::move(answer));
}

}  // namespace guk::api
