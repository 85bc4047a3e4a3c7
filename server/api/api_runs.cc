// POST /api/runs, GET /api/runs[?limit&offset], GET|DELETE /api/runs/ID,
// POST /api/runs/ID/control.

#include <chrono>
#include <cmath>
#include <future>

#include "engine/json_text.h"
#include "engine/scenario_reader.h"
#include "engine/sweep.h"
#include "server/api/handlers.h"
#include "server/api/query.h"

namespace guk::api {

using nlohmann::json;

namespace {

// How long POST …/control waits for the worker to apply or refuse a set.
constexpr std::chrono::seconds kSetVerdictWait{2};

ApiResponse QueueFull(const runs::RunManager& manager, std::size_t places) {
  return Error(503, "queue_full",
               "the run queue is full (" + std::to_string(manager.queued()) + " of " +
                   std::to_string(manager.options().max_queued) + " places taken" +
                   (places > 1 ? ", " + std::to_string(places) + " needed" : "") +
                   "); try again when a run has finished",
               "", {{"max_queued", manager.options().max_queued}});
}

// A replay: the run's exact scenario and its `set` events, each applied at its stored t, so the
// replay computes the same frames as the run did.
std::variant<ScenarioSource, ApiResponse> ReadReplaySource(
    const Call& call, const json& replay_of, std::vector<runs::ScheduledCommand>& schedule) {
  if (!replay_of.is_number_integer() || replay_of.get<std::int64_t>() <= 0) {
    return Error(400, "invalid_request",
                 "must be the id of a run, got " + detail::Describe(replay_of), "/replay_of");
  }
  const std::int64_t id = replay_of.get<std::int64_t>();
  storage::Store& store = Reader(call.context);
  auto row = store.GetRun(id);
  if (!row) return Error(404, "not_found", "no run " + std::to_string(id), "/replay_of");
  for (const storage::EventRow& event : store.ListEvents(id)) {
    if (event.cmd != "set") continue;
    json command = ParseStored(event.params);
    if (!command.is_object()) continue;
    command["cmd"] = "set";
    auto parsed = runs::ParseCommand(command);
    if (auto* set = std::get_if<runs::RunCommand>(&parsed)) {
      schedule.push_back({event.t, std::move(*set)});
    }
  }
  return ScenarioSource{ParseStored(row->scenario), row->scenario_id, ""};
}

}  // namespace

// {"scenario" | "preset" | "scenario_id" | "replay_of", "mode": "batch"|"live", "speed"?,
//  "name"?}
ApiResponse CreateRun(const Call& call) {
  auto body_or = ParseBody(call);
  if (auto* error = std::get_if<ApiResponse>(&body_or)) return std::move(*error);
  const json& body = std::get<json>(body_or);
  std::vector<runs::ScheduledCommand> schedule;
  auto source_or = body.is_object() && body.contains("replay_of")
                       ? ReadReplaySource(call, body["replay_of"], schedule)
                       : ReadScenarioSource(call, body);
  if (auto* error = std::get_if<ApiResponse>(&source_or)) return std::move(*error);
  ScenarioSource& source = std::get<ScenarioSource>(source_or);

  storage::RunMode mode = storage::RunMode::kBatch;
  if (const auto it = body.find("mode"); it != body.end()) {
    const auto parsed =
        it->is_string() ? storage::ParseRunMode(it->get<std::string>()) : std::nullopt;
    if (!parsed) {
      return Error(400, "invalid_request",
                   "must be \"batch\" or \"live\", got " + detail::Describe(*it), "/mode");
    }
    mode = *parsed;
  }
  double speed = 1;
  if (const auto it = body.find("speed"); it != body.end()) {
    if (!it->is_number() || !(it->get<double>() > 0) || it->get<double>() > runs::kMaxSpeed) {
      return Error(400, "invalid_request",
                   "must be a number in (0, 1000] (× real time), got " + detail::Describe(*it),
                   "/speed");
    }
    speed = it->get<double>();
  }
  if (!source.document.is_object()) {
    return Error(400, "invalid_request", "a scenario must be a JSON object", source.base);
  }
  if (IsSweep(source.document)) {
    return Error(400, "invalid_request", "this is a sweep; POST it to /api/sweeps", source.base);
  }
  ParseResult parsed = ParseScenario(source.document, call.context.limits);
  if (!parsed.scenario) return InvalidScenario(parsed.errors, source.base);

  runs::RunManager& manager = *call.context.manager;
  auto reservation = manager.Reserve(1);
  if (!reservation) return QueueFull(manager, 1);
  runs::RunSpec spec;
  spec.row.scenario_id = source.scenario_id;
  spec.row.name = body.contains("name") && body["name"].is_string()
                      ? body["name"].get<std::string>()
                      : parsed.scenario->name;
  spec.row.mode = mode;
  spec.row.scenario = source.document.dump();
  spec.row.engine_version = GUK_VERSION;
  spec.row.robots = parsed.scenario->nodes();
  spec.scenario = std::move(*parsed.scenario);
  spec.document = std::move(source.document);
  spec.speed = speed;
  spec.schedule = std::move(schedule);
  auto run = manager.Submit(*reservation, std::move(spec));
  return Json(201, {{"id", run->id()}, {"status", "queued"}, {"mode", storage::RunModeName(mode)}});
}

ApiResponse ListRuns(const Call& call) {
  auto paging = ReadPaging(call.target);
  if (auto* error = std::get_if<ApiResponse>(&paging)) return std::move(*error);
  const Paging& page = std::get<Paging>(paging);
  const storage::RunPage runs = Reader(call.context).ListRuns(page.limit, page.offset);
  json list = json::array();
  for (const storage::RunRow& row : runs.runs) {
    json run = RunJson(row, false, call.context);
    if (run["summary"].is_object()) run["summary"].erase("diagnostics");
    list.push_back(std::move(run));
  }
  return Json(200, {{"runs", std::move(list)}, {"total", runs.total}});
}

ApiResponse GetRun(const Call& call) {
  const auto id = ParseId(call.captures.at(0));
  auto row = id ? Reader(call.context).GetRun(*id) : std::nullopt;
  if (!row) return Error(404, "not_found", "no run " + detail::Quote(call.captures[0]), "");
  json run = RunJson(*row, true, call.context);
  // ?expanded=true: the scenario in its explicit v1 form, generators expanded; without it, the
  // document as it was given (stored as given).
  if (const auto it = call.target.query.find("expanded"); it != call.target.query.end()) {
    if (it->second != "true" && it->second != "false") {
      return Error(400, "invalid_parameter", "must be true or false, got " + Quote(it->second),
                   "?expanded");
    }
    if (it->second == "true") {
      const ParseResult parsed = ParseScenario(run["scenario"]);
      if (!parsed.scenario) {
        return Error(500, "internal_error",
                     "the stored scenario no longer parses: " + parsed.errors.front().path + ": " +
                         parsed.errors.front().message,
                     "");
      }
      run["scenario"] = ScenarioToJson(*parsed.scenario);
    }
  }
  return Json(200, std::move(run));
}

// Cancels a run that has not finished; deletes a finished one with its samples and events.
ApiResponse DeleteRun(const Call& call) {
  const auto id = ParseId(call.captures.at(0));
  if (!id) return Error(404, "not_found", "no run " + detail::Quote(call.captures[0]), "");
  switch (call.context.manager->Cancel(*id)) {
    case runs::CancelOutcome::kCancelled:
      return Json(200, {{"id", *id}, {"status", "cancelled"}});
    case runs::CancelOutcome::kStopping:
      return Json(202, {{"id", *id}, {"status", "cancelling"}});
    case runs::CancelOutcome::kNotActive:
      break;
  }
  const std::int64_t run_id = *id;
  const bool deleted =
      call.context.writer->Submit([run_id](storage::Store& s) { return s.DeleteRun(run_id); })
          .get();
  if (!deleted) return NoRun(run_id);
  return Json(200, {{"id", run_id}, {"deleted", true}});
}

// The same object as a WebSocket command: 202 when the worker has it, applied between frames.
ApiResponse ControlRun(const Call& call) {
  const auto id = ParseId(call.captures.at(0));
  if (!id) return Error(404, "not_found", "no run " + detail::Quote(call.captures[0]), "");
  auto body = ParseBody(call);
  if (auto* error = std::get_if<ApiResponse>(&body)) return std::move(*error);
  auto command = runs::ParseCommand(std::get<json>(body));
  if (auto* error = std::get_if<runs::CommandError>(&command)) {
    return Error(400, error->code, error->message, error->path);
  }
  auto active = call.context.manager->Find(*id);
  if (!active) {
    auto row = Reader(call.context).GetRun(*id);
    if (!row) return NoRun(*id);
    return Error(409, "run_finished",
                 "run " + std::to_string(*id) + " is " +
                     std::string(storage::RunStatusName(row->status)) +
                     "; it takes no more commands",
                 "");
  }
  runs::RunCommand& run_command = std::get<runs::RunCommand>(command);
  const std::string name = runs::CommandName(run_command.kind);
  // A set can still be refused by the worker (a region that does not hold the robots where
  // they are): wait a little for its verdict so that a script learns it from the answer.
  std::future<runs::SetOutcome> outcome;
  if (run_command.kind == runs::CommandKind::kSet) {
    run_command.outcome = std::make_shared<std::promise<runs::SetOutcome>>();
    outcome = run_command.outcome->get_future();
  }
  if (auto refusal = active->Submit(std::move(run_command))) {
    return Error(refusal->http_status, refusal->code, refusal->message, "");
  }
  if (outcome.valid() && outcome.wait_for(kSetVerdictWait) == std::future_status::ready) {
    try {
      const runs::SetOutcome verdict = outcome.get();
      if (verdict.refusal) {
        return Error(
            409, "invalid_command",
            "set not applied at t = " + detail::FormatNumber(verdict.t) + ": " + *verdict.refusal,
            "/region/outer");
      }
      return Json(200, {{"id", *id}, {"cmd", name}, {"applied", true}, {"t", verdict.t}});
    } catch (const std::future_error&) {
      return Error(409, "run_finished", "run " + std::to_string(*id) + " ended before the set", "");
    }
  }
  // Not taken yet (a queued run): it will be, between two frames.
  return Json(202, {{"id", *id}, {"cmd", name}, {"accepted", true}});
}

}  // namespace guk::api
