// GET /api/health, GET /api/presets[/NAME], POST /api/scenarios/validate.

#include "engine/diagnostics.h"
#include "engine/scenario/diagnostics_json.h"
#include "engine/scenario/error_format.h"
#include "engine/scenario/presets.h"
#include "server/api/handlers.h"

namespace guk::api {

using nlohmann::json;

// Answered on the I/O thread (http_session.cc): it reads counters, never the database. A
// database that refuses writes (full, I/O errors) makes it "degraded" with the reason, still
// 200: reads keep working and a client decides what to do.
ApiResponse Health(const Call& call) {
  const runs::RunManager& manager = *call.context.manager;
  json out = {{"status", "ok"},
              {"version", GUK_VERSION},
              {"workers", manager.options().workers},
              {"running", manager.running()},
              {"queued", manager.queued()},
              {"max_queued", manager.options().max_queued}};
  if (call.context.writer != nullptr) {
    const storage::StoreWriter::Health storage = call.context.writer->health();
    if (storage.degraded) {
      out["status"] = "degraded";
      out["storage"] = {{"ok", false}, {"reason", storage.reason}};
    }
  }
  return Json(200, out);
}

ApiResponse ListPresetsHandler(const Call&) {
  json out = json::array();
  for (const PresetInfo& p : ListPresets()) {
    out.push_back({{"name", p.name}, {"title", p.title}, {"kind", p.kind}});
  }
  return Json(200, out);
}

ApiResponse GetPreset(const Call& call) {
  auto doc = FindPreset(call.captures.at(0));
  if (!doc) {
    return Error(404, "not_found", "no preset " + Quote(call.captures.at(0)), "");
  }
  return Json(200, *doc);
}

// The body is the scenario document itself (or {"scenario": {…}}); the answer is always the
// diagnostics JSON, 200 with "valid": false and the errors when the scenario is invalid, so a
// client shows errors[].path in its editor. Only a body that is not JSON is a 400.
ApiResponse ValidateScenario(const Call& call) {
  auto body = ParseBody(call);
  if (auto* error = std::get_if<ApiResponse>(&body)) return std::move(*error);
  json& doc = std::get<json>(body);
  if (doc.is_object() && !doc.contains("version") && doc.contains("scenario") &&
      doc["scenario"].is_object()) {
    json inner = std::move(doc["scenario"]);
    doc = std::move(inner);
  }
  return Json(200, ToJson(Diagnose(doc, call.context.limits)));
}

}  // namespace guk::api
