// POST /api/runs, GET /api/runs[?limit&offset], GET|DELETE /api/runs/ID,
// POST /api/runs/ID/control.

#include <cmath>
#include <variant>

#include "engine/scenario/error_format.h"
#include "engine/scenario/json_text.h"
#include "engine/scenario/reader.h"
#include "engine/scenario/scenario_json.h"
#include "engine/scenario/sweep.h"
#include "server/api/handlers.h"
#include "server/api/query.h"

namespace guk::api {

using nlohmann::json;

namespace {

ApiResponse QueueFull(const runs::RunManager& manager, std::size_t places) {
  return Error(503, "queue_full",
               "the run queue is full (" + std::to_string(manager.queued()) + " of " +
                   std::to_string(manager.options().max_queued) + " places taken" +
                   (places > 1 ? ", " + std::to_string(places) + " needed" : "") +
                   "); try again when a run has finished",
               "", {{"max_queued", manager.options().max_queued}});
}

ApiResponse TooManyLiveRuns(const runs::RunManager& manager) {
  return Error(503, "too_many_live_runs",
               "the server runs " + std::to_string(manager.live_runs()) +
                   " live runs, its limit (" + std::to_string(manager.options().max_live_runs) +
                   ", --max-live-runs); stop one or start this one as a batch run",
               "", {{"max_live_runs", manager.options().max_live_runs}});
}

// A replay: the run's exact scenario and its events, each applied at its stored t: a set
// changes the controls, a stop ends the replay where the run ended, a speed paces a live
// replay; pause, resume and step change when frames came, not what they are, and are recorded
// only (ActiveRun::ApplySchedule), so that the replay's events are the original's.
std::variant<ScenarioSource, ApiResponse> ReadReplaySource(
    const Call& call, const json& replay_of, std::vector<runs::ScheduledCommand>& schedule) {
  if (!replay_of.is_number_integer() || replay_of.get<std::int64_t>() <= 0) {
    return Error(400, "invalid_request", "must be the id of a run, got " + Describe(replay_of),
                 "/replay_of");
  }
  const std::int64_t id = replay_of.get<std::int64_t>();
  storage::Store& store = Reader(call.context);
  auto row = store.GetRun(id);
  if (!row) return Error(404, "not_found", "no run " + std::to_string(id), "/replay_of");
  for (const storage::EventRow& event : store.ListEvents(id)) {
    json command = ParseStored(event.params);
    if (!command.is_object()) command = json::object();
    command["cmd"] = event.cmd;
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

  // The other fields: typed reads at their pointers, a misspelt key refused (the first error
  // answers).
  detail::Errors errors;
  const detail::ObjectReader reader(body, "", errors);
  reader.RejectUnknownKeys(
      {"scenario", "preset", "scenario_id", "replay_of", "mode", "speed", "name"});
  const std::optional<std::string> mode_name = reader.String("mode");
  const std::optional<std::string> name = reader.String("name");
  if (!errors.empty()) {
    return Error(400, "invalid_request", errors.front().message, errors.front().path);
  }
  storage::RunMode mode = storage::RunMode::kBatch;
  if (mode_name) {
    const auto parsed = storage::ParseRunMode(*mode_name);
    if (!parsed) {
      return Error(400, "invalid_request",
                   "must be \"batch\" or \"live\", got " + Describe(*reader.Find("mode")), "/mode");
    }
    mode = *parsed;
  }
  // The speed's one message names its range, whatever was wrong with it.
  double speed = 1;
  if (const json* given = reader.Find("speed")) {
    if (!given->is_number() || !(given->get<double>() >= runs::kMinSpeed) ||
        !(given->get<double>() <= runs::kMaxSpeed)) {
      return Error(400, "invalid_request", runs::SpeedRange() + ", got " + Describe(*given),
                   "/speed");
    }
    speed = given->get<double>();
  }
  if (!source.document.is_object()) {
    return Error(400, "invalid_request", "a scenario must be a JSON object", source.base);
  }
  if (IsSweep(source.document)) {
    return Error(400, "invalid_request", "this is a sweep; POST it to /api/sweeps", source.base);
  }
  ParseResult parsed = ParseScenario(source.document, call.context.limits);
  if (!parsed.scenario) return InvalidScenario(parsed.errors, source.base);
  if (auto full =
          CheckStorageRoom(call.context, EstimatedRunBytes(*parsed.scenario), source.base)) {
    return std::move(*full);
  }

  runs::RunManager& manager = *call.context.manager;
  auto reserved = manager.ReserveFor(mode);
  if (const auto* refusal = std::get_if<runs::ReserveRefusal>(&reserved)) {
    return *refusal == runs::ReserveRefusal::kTooManyLiveRuns ? TooManyLiveRuns(manager)
                                                              : QueueFull(manager, 1);
  }
  runs::RunSpec spec;
  spec.row.scenario_id = source.scenario_id;
  spec.row.name = name.value_or(parsed.scenario->name);
  spec.row.mode = mode;
  spec.row.scenario = source.document.dump();
  spec.row.engine_version = GUK_VERSION;
  spec.row.robots = parsed.scenario->nodes();
  spec.scenario = std::move(*parsed.scenario);
  spec.document = std::move(source.document);
  spec.speed = speed;
  spec.schedule = std::move(schedule);
  // Answered once the writer has created the run's row and the manager holds the run.
  auto held = std::make_shared<std::pair<runs::Reservation, runs::RunSpec>>(
      std::get<runs::Reservation>(std::move(reserved)), std::move(spec));
  return Deferred{[&manager, held, mode](const Executor& pool, Answer answer) {
    std::vector<runs::RunSpec> specs;
    specs.push_back(std::move(held->second));
    manager.Submit(std::move(held->first), std::move(specs), pool,
                   [answer, mode](std::exception_ptr error,
                                  std::vector<std::shared_ptr<runs::ActiveRun>> created) {
                     if (error) return answer(Failure(error));
                     answer(Json(201, {{"id", created.front()->id()},
                                       {"status", "queued"},
                                       {"mode", storage::RunModeName(mode)}}));
                   });
  }};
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
  if (!row) return Error(404, "not_found", "no run " + Quote(call.captures[0]), "");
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
  if (!id) return Error(404, "not_found", "no run " + Quote(call.captures[0]), "");
  switch (call.context.manager->Cancel(*id)) {
    case runs::CancelOutcome::kCancelled:
      return Json(200, {{"id", *id}, {"status", "cancelled"}});
    case runs::CancelOutcome::kEnded: {
      // A client that saw it finished deletes it, though the manager forgets it only a moment
      // after its end is stored; before that, it is still ending.
      const auto row = Reader(call.context).GetRun(*id);
      if (row && storage::IsFinished(row->status)) break;
      [[fallthrough]];
    }
    case runs::CancelOutcome::kStopping:
      return Json(202, {{"id", *id}, {"status", "cancelling"}});
    case runs::CancelOutcome::kNotActive:
      break;
  }
  // The writer hides the run at once and frees its samples step by step behind other writes;
  // the answer comes with the first step, and no thread waits for it.
  return Deferred{
      [writer = call.context.writer, run_id = *id](const Executor& pool, Answer answer) {
        writer->DeleteRun(run_id, pool, [answer, run_id](std::exception_ptr error, bool deleted) {
          if (error) return answer(Failure(error));
          if (!deleted) return answer(NoRun(run_id));
          answer(Json(200, {{"id", run_id}, {"deleted", true}}));
        });
      }};
}

// The same object as a WebSocket command. The answer comes when the run has taken it (no
// thread waits for that): a set 200 with the t it was applied at, other commands 202, a
// queued run's 202 (applied when it starts), or the refusal (409 for a region that cannot
// hold the robots, a step on a run not paused, …).
ApiResponse ControlRun(const Call& call) {
  const auto id = ParseId(call.captures.at(0));
  if (!id) return Error(404, "not_found", "no run " + Quote(call.captures[0]), "");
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
  auto shared_command =
      std::make_shared<runs::RunCommand>(std::get<runs::RunCommand>(std::move(command)));
  return Deferred{[active, run_id = *id, shared_command](const Executor&, Answer answer) {
    runs::RunCommand command = std::move(*shared_command);
    const std::string name = runs::CommandName(command.kind);
    auto shared_answer = std::make_shared<Answer>(std::move(answer));
    const auto refusal = active->Submit(
        std::move(command), [shared_answer, run_id, name](const runs::CommandVerdict& verdict) {
          if (verdict.refusal) {
            return (*shared_answer)(Error(verdict.refusal->http_status, verdict.refusal->code,
                                          verdict.refusal->message, verdict.refusal->path));
          }
          // A set tells the t it took effect at (200); the others, and anything a queued
          // run holds until it starts, are accepted (202).
          if (name != "set" || verdict.pending) {
            json accepted = {{"id", run_id}, {"cmd", name}, {"accepted", true}};
            if (!verdict.pending) accepted["t"] = verdict.t;
            return (*shared_answer)(Json(202, accepted));
          }
          (*shared_answer)(
              Json(200, {{"id", run_id}, {"cmd", name}, {"applied", true}, {"t", verdict.t}}));
        });
    if (refusal) {
      (*shared_answer)(Error(refusal->http_status, refusal->code, refusal->message, refusal->path));
    }
  }};
}

}  // namespace guk::api
