// POST /api/scenarios, GET /api/scenarios[?limit&offset], GET /api/scenarios/ID.

#include "engine/scenario/error_format.h"
#include "engine/scenario/scenario_json.h"
#include "engine/scenario/sweep.h"
#include "server/api/handlers.h"
#include "server/api/query.h"

namespace guk::api {

using nlohmann::json;

// The body is {"scenario": {…}, "name"?} or the scenario document itself. Only a valid
// scenario is saved: a run started from it later cannot fail on its input.
ApiResponse CreateScenario(const Call& call) {
  auto body = ParseBody(call);
  if (auto* error = std::get_if<ApiResponse>(&body)) return std::move(*error);
  json& doc = std::get<json>(body);
  std::string base;
  std::optional<std::string> name;
  if (doc.is_object() && !doc.contains("version") && doc.contains("scenario")) {
    if (doc.contains("name") && doc["name"].is_string()) name = doc["name"].get<std::string>();
    json inner = std::move(doc["scenario"]);
    doc = std::move(inner);
    base = "/scenario";
  }
  if (!doc.is_object()) {
    return Error(400, "invalid_request", "a scenario must be a JSON object, got " + Describe(doc),
                 base);
  }
  if (IsSweep(doc)) {
    return Error(400, "invalid_request", "this is a sweep; POST it to /api/sweeps", base);
  }
  ParseResult parsed = ParseScenario(doc, call.context.limits);
  if (!parsed.scenario) return InvalidScenario(parsed.errors, base);
  const std::string final_name = name.value_or(parsed.scenario->name);
  const std::string text = doc.dump();
  return Deferred{[writer = call.context.writer, final_name, text](const Executor& pool,
                                                                   Answer answer) {
    writer->Submit(
        [final_name, text](storage::Store& s) { return s.CreateScenario(final_name, text); }, pool,
        [final_name, answer](std::exception_ptr error, std::int64_t id) {
          if (error) return answer(Failure(error));
          answer(Json(201, {{"id", id}, {"name", final_name}}));
        });
  }};
}

ApiResponse ListScenarios(const Call& call) {
  auto paging = ReadPaging(call.target);
  if (auto* error = std::get_if<ApiResponse>(&paging)) return std::move(*error);
  const Paging& page = std::get<Paging>(paging);
  storage::Store& store = Reader(call.context);
  json list = json::array();
  for (const storage::ScenarioRow& row : store.ListScenarios(page.limit, page.offset)) {
    list.push_back({{"id", row.id}, {"name", row.name}, {"created_at", row.created_at}});
  }
  return Json(200, {{"scenarios", std::move(list)}, {"total", store.CountScenarios()}});
}

ApiResponse GetScenario(const Call& call) {
  const auto id = ParseId(call.captures.at(0));
  auto row = id ? Reader(call.context).GetScenario(*id) : std::nullopt;
  if (!row) return Error(404, "not_found", "no scenario " + Quote(call.captures[0]), "");
  return Json(200, {{"id", row->id},
                    {"name", row->name},
                    {"created_at", row->created_at},
                    {"scenario", ParseStored(row->document)}});
}

}  // namespace guk::api
