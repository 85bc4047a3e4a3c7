#include "server/api/api_common.h"

#include <charconv>
#include <cmath>
#include <filesystem>
#include <limits>
#include <memory>

#include "engine/frame_fields.h"
#include "engine/scenario/error_format.h"
#include "engine/scenario/json_text.h"
#include "engine/scenario/presets.h"
#include "server/storage/stored_summary.h"

namespace guk::api {

using nlohmann::json;

storage::Store& Reader(const ApiContext& context) {
  thread_local std::unique_ptr<storage::Store> store;
  thread_local std::string path;
  if (!store || path != context.db_path) {
    storage::StoreOptions options;
    options.db.create = false;
    options.read_only = true;
    store = std::make_unique<storage::Store>(context.db_path, options);
    path = context.db_path;
  }
  return *store;
}

std::variant<json, ApiResponse> ParseBody(const Call& call) {
  if (call.request.body.empty()) {
    return Error(400, "invalid_json", "the request needs a JSON body", "");
  }
  auto parsed = ParseJsonText(call.request.body, call.context.max_json_depth);
  if (auto* error = std::get_if<JsonTextError>(&parsed)) {
    const bool deep = error->code == JsonTextErrorCode::kTooDeep;
    return Error(400, deep ? "json_too_deep" : "invalid_json", error->message, error->path);
  }
  return std::move(std::get<json>(parsed));
}

std::optional<std::int64_t> ParseId(const std::string& text) {
  std::int64_t id = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), id);
  if (ec != std::errc() || end != text.data() + text.size() || id <= 0) return std::nullopt;
  return id;
}

std::variant<ScenarioSource, ApiResponse> ReadScenarioSource(const Call& call, const json& body) {
  if (!body.is_object()) {
    return Error(400, "invalid_request", "the body must be a JSON object, got " + Describe(body),
                 "");
  }
  const auto preset = [](const std::string& name,
                         const std::string& path) -> std::variant<ScenarioSource, ApiResponse> {
    auto doc = FindPreset(name);
    if (!doc) {
      std::string names;
      for (const PresetInfo& p : ListPresets()) names += (names.empty() ? "" : ", ") + p.name;
      return Error(404, "not_found", "no preset " + Quote(name) + " (presets: " + names + ")",
                   path);
    }
    return ScenarioSource{std::move(*doc), std::nullopt, ""};
  };
  if (const auto it = body.find("scenario"); it != body.end()) {
    if (it->is_string()) return preset(it->get<std::string>(), "/scenario");
    if (!it->is_object()) {
      return Error(400, "invalid_request",
                   "must be a scenario object or a preset name, got " + Describe(*it), "/scenario");
    }
    return ScenarioSource{*it, std::nullopt, "/scenario"};
  }
  if (const auto it = body.find("preset"); it != body.end()) {
    if (!it->is_string()) {
      return Error(400, "invalid_request", "must be a preset name, got " + Describe(*it),
                   "/preset");
    }
    return preset(it->get<std::string>(), "/preset");
  }
  if (const auto it = body.find("scenario_id"); it != body.end()) {
    if (!it->is_number_integer() || it->get<std::int64_t>() <= 0) {
      return Error(400, "invalid_request",
                   "must be the id of a saved scenario, got " + Describe(*it), "/scenario_id");
    }
    const std::int64_t id = it->get<std::int64_t>();
    auto row = Reader(call.context).GetScenario(id);
    if (!row) return Error(404, "not_found", "no scenario " + std::to_string(id), "/scenario_id");
    auto doc = json::parse(row->document, nullptr, false);
    return ScenarioSource{std::move(doc), id, ""};
  }
  return Error(400, "missing_scenario",
               "give the scenario as \"scenario\" (an object or a preset name), \"preset\" or "
               "\"scenario_id\"",
               "/scenario");
}

ApiResponse InvalidScenario(const std::vector<ValidationError>& errors, const std::string& base) {
  json list = json::array();
  for (const ValidationError& e : errors) {
    list.push_back({{"path", base + e.path}, {"message", e.message}});
  }
  const std::string first_path = errors.empty() ? base : base + errors.front().path;
  const std::string first = errors.empty() ? "invalid scenario" : errors.front().message;
  const std::string more =
      errors.size() > 1 ? " (and " + std::to_string(errors.size() - 1) + " more)" : "";
  return Error(400, "invalid_scenario",
               (first_path.empty() ? "" : first_path + ": ") + first + more, first_path,
               {{"errors", std::move(list)}});
}

json ParseStored(const std::optional<std::string>& text) {
  if (!text) return nullptr;
  json out = json::parse(*text, nullptr, false);
  return out.is_discarded() ? json(nullptr) : out;
}

json RunJson(const storage::RunRow& row, bool with_scenario, const ApiContext& context) {
  const auto opt = [](const auto& value) { return value ? json(*value) : json(nullptr); };
  json out = {{"id", row.id},
              {"name", row.name},
              {"status", storage::RunStatusName(row.status)},
              {"mode", storage::RunModeName(row.mode)},
              {"created_at", row.created_at},
              {"started_at", opt(row.started_at)},
              {"finished_at", opt(row.finished_at)},
              {"scenario_id", opt(row.scenario_id)},
              {"sweep_id", opt(row.sweep_id)},
              {"engine_version", row.engine_version},
              {"frames", row.frames},
              {"robots", row.robots},
              {"summary", storage::ServedSummary(ParseStored(row.summary), row.status)},
              {"error", opt(row.error)}};
  if (with_scenario) out["scenario"] = ParseStored(row.scenario);
  // Why a run ended when the status alone does not say (a live run nobody watched: abandoned).
  const json& summary = out["summary"];
  out["reason"] = summary.is_object() && summary.contains("reason") ? summary["reason"] : json();
  // While the run is active its snapshot is the one source of its state; the row is what the
  // run stored, and is the source once it has finished: its end (status, frames, summary) is
  // stored before the run publishes its last snapshot, and a reader between the two must not
  // see a finished summary beside a running status.
  if (auto active = storage::IsFinished(row.status) ? nullptr : context.manager->Find(row.id)) {
    const std::shared_ptr<const runs::RunSnapshot> s = active->Snapshot();
    out["status"] = storage::RunStatusName(s->status);
    out["frames"] = s->frames;
    out["live"] = {{"t", s->t},
                   {"frames", s->frames},
                   {"speed", s->speed},
                   {"viewers", s->viewers},
                   {"controls", s->controls ? *s->controls : json()}};
  }
  return out;
}

ApiResponse NoRun(std::int64_t id) {
  return Error(404, "not_found", "no run " + std::to_string(id), "");
}

ApiResponse StorageError(const storage::DbError& error) {
  if (error.full()) {
    return Error(507, "insufficient_storage",
                 "the database is full (the disk, or --max-db-bytes); delete runs to free space",
                 "");
  }
  return Error(503, "storage_error", "the database cannot be used now: " + error.reason(), "");
}

ApiResponse Failure(std::exception_ptr error) {
  try {
    std::rethrow_exception(error);
  } catch (const storage::DbError& e) {
    return StorageError(e);
  } catch (const std::exception& e) {
    return Error(500, "internal_error", std::string("the server failed: ") + e.what(), "");
  } catch (...) {
    return Error(500, "internal_error", "the server failed", "");
  }
}

std::int64_t EstimatedRunBytes(const Scenario& scenario) {
  // A frame row: robots × kFrameFieldCount doubles of blob plus ~64 bytes of key, time, flag and
  // index entry, in 4 KiB pages that hold whole rows: a row of 2.1 KiB takes a page of its own.
  constexpr double kPage = 4096, kUsable = 4000;
  const double frames = std::floor(scenario.sim.t_end / scenario.sim.dt_out + 1e-9) + 1;
  const double row = static_cast<double>(scenario.nodes()) * kFrameFieldCount * 8 + 64;
  const double per_frame =
      row < kUsable ? kPage / std::floor(kUsable / row) : std::ceil(row / kUsable) * kPage;
  const double bytes = frames * per_frame;
  return bytes > 9e18 ? std::numeric_limits<std::int64_t>::max() : static_cast<std::int64_t>(bytes);
}

std::optional<ApiResponse> CheckStorageRoom(const ApiContext& context, std::int64_t bytes,
                                            const std::string& path) {
  const auto refuse = [&](const std::string& why, std::int64_t limit) {
    return Error(507, "insufficient_storage",
                 "the run's frames may take " + std::to_string(bytes) + " bytes, " + why, path,
                 {{"bytes", bytes}, {"limit", limit}});
  };
  if (context.max_run_bytes > 0 && bytes > context.max_run_bytes) {
    return refuse("more than --max-run-bytes " + std::to_string(context.max_run_bytes) +
                      "; shorten t_end, raise dt_out or use fewer robots",
                  context.max_run_bytes);
  }
  if (context.max_db_bytes > 0) {
    const std::int64_t used = Reader(context).UsedBytes();
    if (used + bytes > context.max_db_bytes) {
      return refuse("and the database holds " + std::to_string(used) + " of its --max-db-bytes " +
                        std::to_string(context.max_db_bytes) + "; delete runs to make room",
                    context.max_db_bytes);
    }
  }
  std::error_code ec;
  const auto space =
      std::filesystem::space(std::filesystem::path(context.db_path).parent_path().empty()
                                 ? std::filesystem::path(".")
                                 : std::filesystem::path(context.db_path).parent_path(),
                             ec);
  if (!ec && space.available < static_cast<std::uintmax_t>(bytes)) {
    return refuse(
        "more than the " + std::to_string(space.available) + " bytes free on the database's disk",
        static_cast<std::int64_t>(space.available));
  }
  return std::nullopt;
}

}  // namespace guk::api
