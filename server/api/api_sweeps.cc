// POST|GET /api/sweeps and GET /api/sweeps/ID: a scenario and a grid of gain points (the paper's
// Fig. 9), each point a batch run; the sweep lists its runs with their summaries.

#include "engine/presets.h"
#include "engine/scenario_reader.h"
#include "engine/sweep.h"
#include "server/api/handlers.h"
#include "server/api/query.h"

namespace guk::api {

using nlohmann::json;

namespace {

std::optional<json> ResolvePreset(const std::string& name) { return FindPreset(name); }

}  // namespace

// {"scenario" | "preset" | "scenario_id", "points": [{"alpha": 2, "beta": 1}, …], "name"?}, or
// a sweep document {"kind": "sweep", "scenario": NAME | {…}, "points": […]}, or
// {"preset": "paper-fig9"} naming a sweep preset.
ApiResponse CreateSweep(const Call& call) {
  auto body_or = ParseBody(call);
  if (auto* error = std::get_if<ApiResponse>(&body_or)) return std::move(*error);
  json body = std::move(std::get<json>(body_or));
  if (!body.is_object()) {
    return Error(400, "invalid_request",
                 "the body must be a JSON object, got " + detail::Describe(body), "");
  }
  if (body.contains("preset") && body["preset"].is_string()) {
    auto preset = FindPreset(body["preset"].get<std::string>());
    if (preset && IsSweep(*preset)) body = std::move(*preset);
  }

  SweepExpansion sweep;
  std::optional<std::int64_t> scenario_id;
  if (IsSweep(body)) {
    sweep = ExpandSweep(body, ResolvePreset);
  } else {
    auto source_or = ReadScenarioSource(call, body);
    if (auto* error = std::get_if<ApiResponse>(&source_or)) return std::move(*error);
    ScenarioSource& source = std::get<ScenarioSource>(source_or);
    scenario_id = source.scenario_id;
    if (!body.contains("points")) {
      return Error(400, "invalid_request", "a sweep needs \"points\": [{\"alpha\": …}, …]",
                   "/points");
    }
    // The server's limits first: ExpandPoints parses each point with the default ones.
    if (ParseResult parsed = ParseScenario(source.document, call.context.limits);
        !parsed.scenario) {
      return InvalidScenario(parsed.errors, source.base);
    }
    sweep = ExpandPoints(source.document, body["points"]);
    if (body.contains("name") && body["name"].is_string()) {
      sweep.name = body["name"].get<std::string>();
    }
  }
  if (!sweep.errors.empty()) return InvalidScenario(sweep.errors, "");
  if (sweep.points.empty()) {
    return Error(400, "invalid_request", "a sweep needs at least one point", "/points");
  }

  runs::RunManager& manager = *call.context.manager;
  auto reservation = manager.Reserve(sweep.points.size());
  if (!reservation) {
    return Error(503, "queue_full",
                 "the run queue has no room for " + std::to_string(sweep.points.size()) +
                     " runs (" + std::to_string(manager.queued()) + " of " +
                     std::to_string(manager.options().max_queued) +
                     " places taken); try again when runs have finished",
                 "");
  }
  json points = json::array();
  for (const SweepPoint& point : sweep.points) points.push_back(point.gains);
  const json scenario = sweep.points.front().document;
  const std::string name = sweep.name.empty() ? "sweep" : sweep.name;
  const std::string scenario_text = scenario.dump();
  const std::string points_text = points.dump();
  const std::int64_t sweep_id = call.context.writer
                                    ->Submit([&](storage::Store& s) {
                                      return s.CreateSweep(name, scenario_text, points_text);
                                    })
                                    .get();
  json run_ids = json::array();
  for (SweepPoint& point : sweep.points) {
    runs::RunSpec spec;
    spec.row.scenario_id = scenario_id;
    spec.row.sweep_id = sweep_id;
    spec.row.name = name + " " + point.label;
    spec.row.mode = storage::RunMode::kBatch;
    spec.row.scenario = point.document.dump();
    spec.row.engine_version = GUK_VERSION;
    spec.row.robots = point.scenario.nodes();
    spec.scenario = std::move(point.scenario);
    spec.document = std::move(point.document);
    run_ids.push_back(manager.Submit(*reservation, std::move(spec))->id());
  }
  return Json(201, {{"id", sweep_id}, {"name", name}, {"runs", std::move(run_ids)}});
}

// Newest first: {"sweeps": [{"id", "name", "created_at", "points", "runs": [ids]}], "total"}.
ApiResponse ListSweeps(const Call& call) {
  auto paging = ReadPaging(call.target);
  if (auto* error = std::get_if<ApiResponse>(&paging)) return std::move(*error);
  const Paging& page = std::get<Paging>(paging);
  storage::Store& store = Reader(call.context);
  json list = json::array();
  for (const storage::SweepRow& sweep : store.ListSweeps(page.limit, page.offset)) {
    json run_ids = json::array();
    for (const storage::RunRow& run : store.ListSweepRuns(sweep.id)) run_ids.push_back(run.id);
    list.push_back({{"id", sweep.id},
                    {"name", sweep.name},
                    {"created_at", sweep.created_at},
                    {"points", ParseStored(sweep.points)},
                    {"runs", std::move(run_ids)}});
  }
  return Json(200, {{"sweeps", std::move(list)}, {"total", store.CountSweeps()}});
}

ApiResponse GetSweep(const Call& call) {
  const auto id = ParseId(call.captures.at(0));
  storage::Store& store = Reader(call.context);
  auto sweep = id ? store.GetSweep(*id) : std::nullopt;
  if (!sweep) return Error(404, "not_found", "no sweep " + detail::Quote(call.captures[0]), "");
  const json points = ParseStored(sweep->points);
  json runs = json::array();
  std::size_t k = 0;
  for (const storage::RunRow& row : store.ListSweepRuns(*id)) {
    json run = RunJson(row, false, call.context);
    run["gains"] = points.is_array() && k < points.size() ? points[k] : json(nullptr);
    ++k;
    runs.push_back(std::move(run));
  }
  return Json(200, {{"id", sweep->id},
                    {"name", sweep->name},
                    {"created_at", sweep->created_at},
                    {"scenario", ParseStored(sweep->scenario)},
                    {"points", points},
                    {"runs", std::move(runs)}});
}

}  // namespace guk::api
