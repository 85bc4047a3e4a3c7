// POST|GET /api/sweeps, GET /api/sweeps/ID[/summary], POST /api/sweeps/ID/cancel: a base
// scenario and its points (a list, a grid or a Monte Carlo study, engine/scenario/sweep.h), each
// point a batch run, on the local worker pool or as one Slurm job array (server/sweeps/).

#include "engine/scenario/error_format.h"
#include "engine/scenario/presets.h"
#include "engine/scenario/sweep.h"
#include "engine/scenario/sweep_summary.h"
#include "server/api/handlers.h"
#include "server/api/query.h"
#include "server/sweeps/slurm_executor.h"

namespace guk::api {

using nlohmann::json;

namespace {

// A local sweep holds every point's document and parsed scenario until it runs: points ×
// scenario text beyond this is refused before any point is made (a 986 KB scenario at 300
// points reached 3.3 GB). The slurm executor keeps one point at a time and is not bound by it.
constexpr std::size_t kMaxLocalSweepBytes = std::size_t{64} << 20;

std::optional<json> ResolvePreset(const std::string& name) { return FindPreset(name); }

std::string Bytes(std::size_t n) {
  return n >= (1u << 20) ? std::to_string(n >> 20) + " MiB" : std::to_string(n >> 10) + " KiB";
}

ApiResponse CreateSlurmSweep(const Call& call, const SweepPlan& plan, const std::string& name) {
  sweeps::SlurmExecutor* slurm = call.context.slurm;
  // Every point is checked, one at a time, before anything is written or submitted.
  const std::vector<json> params = PointParameters(plan);
  const std::vector<ValidationError> errors = CheckEveryPoint(plan, params);
  if (!errors.empty()) return InvalidScenario(errors, "");
  std::string scenario_text = plan.base.dump();
  std::string points_text = json(params).dump();
  // The sweep's row first; the job is submitted (sbatch, a blocking call) on the blocking pool
  // once the row exists.
  auto document = std::make_shared<const json>(ExpandedSweepDocument(plan, params));
  const std::size_t points = params.size();
  return Deferred{[writer = call.context.writer, slurm, name, scenario_text, points_text, document,
                   points](const Executor& pool, Answer answer) {
    writer->Submit(
        [name, scenario_text, points_text](storage::Store& s) {
          return s.CreateSweep(name, scenario_text, points_text);
        },
        pool,
        [slurm, name, document, points, answer, pool](std::exception_ptr error,
                                                      std::int64_t sweep_id) {
          if (error) return answer(Failure(error));
          const auto not_submitted = [answer, sweep_id](const std::string& why) {
            answer(Error(502, "slurm_error",
                         "sweep " + std::to_string(sweep_id) + " was not submitted: " + why, ""));
          };
          const auto submitted = [slurm, name, points, answer, sweep_id, not_submitted](
                                     std::exception_ptr error, const std::string& job_id) {
            try {
              if (error) std::rethrow_exception(error);
            } catch (const std::exception& e) {
              return not_submitted(e.what());
            }
            answer(Json(201, {{"id", sweep_id},
                              {"name", name},
                              {"executor", "slurm"},
                              {"job_id", job_id},
                              {"points", points},
                              {"spool", slurm->Status(sweep_id)->spool},
                              {"runs", json::array()}}));
          };
          try {
            slurm->Submit(sweep_id, *document, points, pool, submitted);
          } catch (const std::exception& e) {
            not_submitted(e.what());
          }
        });
  }};
}

ApiResponse CreateLocalSweep(const Call& call, const SweepPlan& plan, const std::string& name,
                             std::optional<std::int64_t> scenario_id) {
  // Bounded before the expansion: the bytes it would hold, then places in the queue.
  if (plan.count > kMaxLocalSweepBytes / std::max<std::size_t>(plan.base_bytes, 1)) {
    return Error(413, "sweep_too_large",
                 "the sweep expands to " + std::to_string(plan.count) + " points of a " +
                     Bytes(plan.base_bytes) + " scenario, more than the " +
                     Bytes(kMaxLocalSweepBytes) +
                     " a local sweep may hold; use fewer points or \"executor\": \"slurm\"",
                 "");
  }
  runs::RunManager& manager = *call.context.manager;
  auto reservation = manager.Reserve(plan.count);
  if (!reservation) {
    return Error(503, "queue_full",
                 "the run queue has no room for " + std::to_string(plan.count) + " runs (" +
                     std::to_string(manager.queued()) + " of " +
                     std::to_string(manager.options().max_queued) +
                     " places taken); try again when runs have finished",
                 "");
  }
  SweepExpansion sweep = ExpandSweep(plan);
  if (!sweep.errors.empty()) return InvalidScenario(sweep.errors, "");
  json points = json::array();
  for (const SweepPoint& point : sweep.points) points.push_back(point.params);
  std::string scenario_text = plan.base.dump();
  std::string points_text = points.dump();
  std::vector<runs::RunSpec> specs;
  specs.reserve(sweep.points.size());
  for (SweepPoint& point : sweep.points) {
    runs::RunSpec spec;
    spec.row.scenario_id = scenario_id;
    spec.row.sweep_point = static_cast<std::int64_t>(point.index);
    spec.row.name = name + " " + point.label;
    spec.row.mode = storage::RunMode::kBatch;
    spec.row.scenario = point.document.dump();
    spec.row.engine_version = GUK_VERSION;
    spec.row.robots = point.scenario.nodes();
    spec.scenario = std::move(point.scenario);
    spec.document = std::move(point.document);
    specs.push_back(std::move(spec));
  }
  // The sweep's row, then its runs' rows (each write answered by a completion handler on the
  // blocking pool), then the answer.
  auto held = std::make_shared<std::pair<runs::Reservation, std::vector<runs::RunSpec>>>(
      std::move(*reservation), std::move(specs));
  return Deferred{[writer = call.context.writer, &manager, held, name, scenario_text, points_text](
                      const Executor& pool, Answer answer) {
    writer->Submit(
        [name, scenario_text, points_text](storage::Store& s) {
          return s.CreateSweep(name, scenario_text, points_text);
        },
        pool,
        [&manager, held, name, pool, answer](std::exception_ptr error, std::int64_t sweep_id) {
          if (error) return answer(Failure(error));
          for (runs::RunSpec& spec : held->second) spec.row.sweep_id = sweep_id;
          manager.Submit(
              std::move(held->first), std::move(held->second), pool,
              [answer, name, sweep_id](std::exception_ptr error,
                                       std::vector<std::shared_ptr<runs::ActiveRun>> created) {
                if (error) return answer(Failure(error));
                json run_ids = json::array();
                for (const auto& run : created) run_ids.push_back(run->id());
                answer(Json(201, {{"id", sweep_id},
                                  {"name", name},
                                  {"executor", "local"},
                                  {"points", run_ids.size()},
                                  {"runs", std::move(run_ids)}}));
              });
        });
  }};
}

// The rows of the summary table, joined on the point each run stores: a local sweep's runs
// are all made when it is created, so a point without one had its run deleted; a Slurm sweep's
// points come from the executor (or, without one, from its tables), with the runs imported.
std::vector<SweepSummaryRow> SummaryRows(const Call& call, std::int64_t id, const json& points,
                                         const std::optional<sweeps::SlurmSweepStatus>& slurm) {
  storage::Store& store = Reader(call.context);
  std::map<std::int64_t, storage::RunRow> runs;       // by run id
  std::map<std::int64_t, const storage::RunRow*> at;  // by point
  for (storage::RunRow& row : store.ListSweepRuns(id)) {
    const std::int64_t run_id = row.id;
    const storage::RunRow& stored = runs[run_id] = std::move(row);
    if (stored.sweep_point) at[*stored.sweep_point] = &stored;
  }
  std::vector<SweepSummaryRow> rows;
  const std::size_t n = points.is_array() ? points.size() : 0;
  for (std::size_t k = 0; k < n; ++k) {
    SweepSummaryRow row{k, points[k], std::nullopt, "deleted", nullptr};
    const storage::RunRow* run = nullptr;
    if (slurm) {
      const sweeps::PointState& p = slurm->points.at(k);
      if (!p.run_id) {
        row.status = p.state;
      } else if (const auto it = runs.find(*p.run_id); it != runs.end()) {
        run = &it->second;
      }
    } else if (const auto it = at.find(static_cast<std::int64_t>(k)); it != at.end()) {
      run = it->second;
    }
    if (run) {
      row.run = run->id;
      row.status = RunJson(*run, false, call.context)["status"];
      row.summary = ParseStored(run->summary);
    }
    rows.push_back(std::move(row));
  }
  return rows;
}

std::optional<sweeps::SlurmSweepStatus> SlurmStatus(const Call& call, std::int64_t id) {
  if (call.context.slurm) return call.context.slurm->Status(id);
  return std::nullopt;
}

}  // namespace

// {"scenario" | "preset" | "scenario_id", "points" | "grid" | "random", "name"?, "executor"?},
// or a sweep document {"kind": "sweep", "scenario": NAME | {…}, …}, or {"preset": "paper-fig9"}
// naming a sweep preset. "executor": "local" (the default) or "slurm".
ApiResponse CreateSweep(const Call& call) {
  auto body_or = ParseBody(call);
  if (auto* error = std::get_if<ApiResponse>(&body_or)) return std::move(*error);
  json body = std::move(std::get<json>(body_or));
  if (!body.is_object()) {
    return Error(400, "invalid_request", "the body must be a JSON object, got " + Describe(body),
                 "");
  }
  std::string executor = "local";
  if (const auto it = body.find("executor"); it != body.end()) {
    if (!it->is_string() || (*it != "local" && *it != "slurm")) {
      return Error(400, "invalid_request", "must be \"local\" or \"slurm\", got " + Describe(*it),
                   "/executor");
    }
    executor = it->get<std::string>();
  }
  if (executor == "slurm" && !call.context.slurm) {
    return Error(400, "slurm_unavailable",
                 "this server has no Slurm spool: start it with guk serve --slurm-spool DIR",
                 "/executor");
  }
  if (body.contains("preset") && body["preset"].is_string()) {
    auto preset = FindPreset(body["preset"].get<std::string>());
    if (preset && IsSweep(*preset)) {
      body = std::move(*preset);
      body["executor"] = executor;
    }
  }

  // The server's own limits (--max-robots, …) for the base and every point.
  SweepLimits limits;
  limits.scenario = call.context.limits;
  SweepPlan plan;
  std::optional<std::int64_t> scenario_id;
  if (IsSweep(body)) {
    plan = PlanSweep(body, ResolvePreset, limits);
  } else {
    auto source_or = ReadScenarioSource(call, body);
    if (auto* error = std::get_if<ApiResponse>(&source_or)) return std::move(*error);
    ScenarioSource& source = std::get<ScenarioSource>(source_or);
    scenario_id = source.scenario_id;
    plan =
        PlanSweepOf(source.document, body, limits, source.base.empty() ? "/scenario" : source.base);
  }
  if (!plan.errors.empty()) return InvalidScenario(plan.errors, "");
  if (plan.kind == SweepKind::kOptimize) {
    return Error(400, "optimize_unavailable",
                 "this server runs lists, grids and random studies; an optimisation study "
                 "runs with guk run SWEEP.json (docs/sweeps.md, Optimisation)",
                 "/optimize");
  }
  if (body.contains("name") && body["name"].is_string()) plan.name = body["name"];
  const std::string name = plan.name.empty() ? "sweep" : plan.name;
  if (executor == "slurm") return CreateSlurmSweep(call, plan, name);
  return CreateLocalSweep(call, plan, name, scenario_id);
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
                    {"executor", SlurmStatus(call, sweep.id) ? "slurm" : "local"},
                    {"points", ParseStored(sweep.points)},
                    {"runs", std::move(run_ids)}});
  }
  return Json(200, {{"sweeps", std::move(list)}, {"total", store.CountSweeps()}});
}

ApiResponse GetSweep(const Call& call) {
  const auto id = ParseId(call.captures.at(0));
  storage::Store& store = Reader(call.context);
  auto sweep = id ? store.GetSweep(*id) : std::nullopt;
  if (!sweep) return Error(404, "not_found", "no sweep " + Quote(call.captures[0]), "");
  const json points = ParseStored(sweep->points);
  const auto slurm = SlurmStatus(call, *id);
  json runs = json::array();
  std::map<std::int64_t, std::size_t> point_of;  // run id → point (a Slurm sweep's import order)
  if (slurm) {
    for (std::size_t k = 0; k < slurm->points.size(); ++k) {
      if (slurm->points[k].run_id) point_of[*slurm->points[k].run_id] = k;
    }
  }
  for (const storage::RunRow& row : store.ListSweepRuns(*id)) {
    // A Slurm point's run is listed once its import has ended: before, it holds only the
    // batches written so far (point_import.h) and belongs to no point yet.
    if (slurm && !point_of.contains(row.id)) continue;
    if (!slurm && !row.sweep_point) continue;
    json run = RunJson(row, false, call.context);
    const std::size_t point = slurm ? point_of[row.id] : static_cast<std::size_t>(*row.sweep_point);
    run["point"] = point;
    run["gains"] = points.is_array() && point < points.size() ? points[point] : json(nullptr);
    runs.push_back(std::move(run));
  }
  json out = {{"id", sweep->id},
              {"name", sweep->name},
              {"created_at", sweep->created_at},
              {"executor", slurm ? "slurm" : "local"},
              {"scenario", ParseStored(sweep->scenario)},
              {"points", points},
              {"runs", std::move(runs)}};
  if (slurm) {
    json states = json::array();
    for (const sweeps::PointState& p : slurm->points) {
      states.push_back({{"state", p.state},
                        {"run", p.run_id ? json(*p.run_id) : json(nullptr)},
                        {"error", p.error.empty() ? json(nullptr) : json(p.error)}});
    }
    out["slurm"] = {{"job_id", slurm->job_id},
                    {"spool", slurm->spool},
                    {"state", slurm->state},
                    {"points", std::move(states)}};
  }
  return Json(200, out);
}

// ?format=json (default) | csv: one row per point (engine/scenario/sweep_summary.h).
ApiResponse GetSweepSummary(const Call& call) {
  const auto id = ParseId(call.captures.at(0));
  storage::Store& store = Reader(call.context);
  auto sweep = id ? store.GetSweep(*id) : std::nullopt;
  if (!sweep) return Error(404, "not_found", "no sweep " + Quote(call.captures[0]), "");
  const auto format = QueryFormat(call.target);
  if (auto* error = std::get_if<ApiResponse>(&format)) return std::move(*error);
  const auto slurm = SlurmStatus(call, *id);
  const std::vector<SweepSummaryRow> rows =
      SummaryRows(call, *id, ParseStored(sweep->points), slurm);
  if (std::get<TableFormat>(format) == TableFormat::kCsv) {
    Ready response;
    response.content_type = "text/csv; charset=utf-8";
    response.body = SweepSummaryCsv(rows);
    return response;
  }
  json out = SweepSummaryJson(rows);
  out["id"] = *id;
  out["name"] = sweep->name;
  out["executor"] = slurm ? "slurm" : "local";
  return Json(200, out);
}

// A local sweep's unfinished runs are cancelled one by one; a Slurm sweep's array with scancel.
ApiResponse CancelSweep(const Call& call) {
  const auto id = ParseId(call.captures.at(0));
  storage::Store& store = Reader(call.context);
  auto sweep = id ? store.GetSweep(*id) : std::nullopt;
  if (!sweep) return Error(404, "not_found", "no sweep " + Quote(call.captures[0]), "");
  if (SlurmStatus(call, *id)) {
    std::string error;
    if (!call.context.slurm->Cancel(*id, error)) return Error(409, "not_running", error, "");
    return Json(202, {{"id", *id}, {"executor", "slurm"}, {"status", "cancelling"}});
  }
  std::size_t cancelled = 0;
  for (const storage::RunRow& row : store.ListSweepRuns(*id)) {
    const runs::CancelOutcome outcome = call.context.manager->Cancel(row.id);
    if (outcome == runs::CancelOutcome::kCancelled || outcome == runs::CancelOutcome::kStopping) {
      ++cancelled;
    }
  }
  return Json(202, {{"id", *id}, {"executor", "local"}, {"cancelled", cancelled}});
}

}  // namespace guk::api
