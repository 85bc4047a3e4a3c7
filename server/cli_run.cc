// `guk run S.json|PRESET [--out DIR]`: a scenario to DIR/samples.csv + DIR/summary.json, or a
// sweep to one such folder per point.

#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <future>
#include <iostream>
#include <stdexcept>
#include <thread>

#include "engine/diagnostics.h"
#include "engine/scenario/diagnostics_json.h"
#include "engine/scenario/samples_csv.h"
#include "engine/scenario/scenario_json.h"
#include "engine/scenario/summary.h"
#include "engine/scenario/sweep.h"
#include "engine/scenario/sweep_summary.h"
#include "engine/simulation.h"
#include "server/cli.h"
#include "server/cli_input.h"
#include "server/foxglove/run_export.h"
#include "server/samples_csv_writer.h"
#include "server/sweeps/optimizer.h"

namespace guk::cli {

namespace fs = std::filesystem;

namespace {

// Shows "t = 120.0 / 470 s" on a terminal, at most a few times a second.
class Progress {
 public:
  explicit Progress(double t_end) : t_end_(t_end), enabled_(isatty(STDERR_FILENO) == 1) {}
  void Update(double t) {
    if (!enabled_) return;
    const auto now = std::chrono::steady_clock::now();
    if (now - last_ < std::chrono::milliseconds(200)) return;
    last_ = now;
    std::fprintf(stderr, "\r  t = %.1f / %g s (%3.0f%%)", t, t_end_, 100.0 * t / t_end_);
    std::fflush(stderr);
    shown_ = true;
  }
  ~Progress() {
    if (shown_) std::fprintf(stderr, "\r%60s\r", "");
  }

 private:
  double t_end_;
  bool enabled_;
  bool shown_ = false;
  std::chrono::steady_clock::time_point last_{};
};

// The run's MCAP file, written as the frames come (foxglove/run_export.h); written aside and
// renamed once whole, so that a file at the path is a complete one.
class McapFile {
 public:
  McapFile(const fs::path& path, const Scenario& scenario)
      : path_(path), partial_(path.string() + ".partial"), recorder_(scenario.name, scenario) {
    out_.open(partial_, std::ios::binary | std::ios::trunc);
    if (!out_) {
      throw std::runtime_error("cannot write " + partial_.string() + ": " + std::strerror(errno));
    }
  }
  void Add(const Frame& frame) {
    recorder_.Add(frame);
    out_ << recorder_.TakeOutput();
  }
  void Finish() {
    recorder_.Finish();
    out_ << recorder_.TakeOutput();
    out_.close();
    if (!out_) {
      fs::remove(partial_);
      throw std::runtime_error("cannot write " + partial_.string() + ": " + std::strerror(errno));
    }
    fs::rename(partial_, path_);
  }

 private:
  fs::path path_, partial_;
  foxglove::McapRunRecorder recorder_;
  std::ofstream out_;
};

// Runs one scenario into dir (and the MCAP file, if asked); returns the summary.
// `constraint_columns`: samples.csv gains the per-constraint columns (ConstraintCsvColumns);
// a sweep point's keeps the fixed columns that `guk import` and the spool watcher read.
nlohmann::json RunToFolder(const Scenario& scenario, const fs::path& dir,
                           const std::optional<std::string>& mcap = std::nullopt,
                           bool constraint_columns = false) {
  fs::create_directories(dir);
  // A summary.json of an earlier run is gone before samples.csv is rewritten, so that one that
  // exists always belongs to the samples beside it, and the rename below replaces nothing
  // (ext4 flushes a file renamed over another before rename returns).
  RemoveEarlierRunsFile(dir / "summary.json");
  // The diagnostics depend on the scenario alone: computed beside the run, not after it.
  std::future<Diagnostics> diagnostics =
      std::async(std::launch::async, [&scenario] { return Diagnose(scenario); });
  SamplesCsvWriter csv(
      dir / "samples.csv", scenario.robots.size(), scenario.actuation.torque_limit.has_value(),
      constraint_columns ? ConstraintCsvColumns(scenario.constraints) : std::string());
  std::optional<McapFile> mcap_file;
  if (mcap) mcap_file.emplace(*mcap, scenario);
  Simulation simulation(scenario);
  Progress progress(scenario.sim.t_end);
  csv.Add(simulation.frame());
  if (mcap_file) mcap_file->Add(simulation.frame());
  while (!simulation.done()) {
    if (simulation.Advance()) {
      csv.Add(simulation.frame());
      if (mcap_file) mcap_file->Add(simulation.frame());
    }
    progress.Update(simulation.frame().t);
  }
  csv.Finish();
  if (mcap_file) mcap_file->Finish();
  const nlohmann::json summary = SummaryJson(simulation, diagnostics.get());
  // Written aside and renamed: a summary.json that exists is whole, and samples.csv beside it
  // is complete (the Slurm spool watcher imports a point when its summary.json appears).
  const fs::path partial = dir / "summary.json.partial";
  std::ofstream out(partial);
  out << summary.dump(2) << '\n';
  out.close();
  if (!out) {
    fs::remove(partial);
    throw std::runtime_error("cannot write " + partial.string() + ": " + std::strerror(errno));
  }
  fs::rename(partial, dir / "summary.json");
  return summary;
}

void Report(const nlohmann::json& summary, const fs::path& dir) {
  std::cout << summary["status"].get<std::string>() << ": " << summary["frames"] << " frames, "
            << summary["steps"] << " steps, max ‖e‖ " << summary["max_e_norm_total"]
            << ", final ‖e‖ " << summary["final_e_norm_total"] << " -> " << dir.string() << '\n';
  if (!summary["error"].is_null()) std::cout << "  " << summary["error"].get<std::string>() << '\n';
}

int ExitCodeOf(const nlohmann::json& summary) {
  return summary["status"] == "completed" ? kExitOk : kExitRunFailed;
}

// An optimisation study: NLopt picks the points (server/sweeps/optimizer.h); each round's points
// run side by side, at most as many at once as the machine has cores, each to DIR/K/; then
// DIR/summary.csv (the evaluations in order with the incumbent) and DIR/optimize.json.
int RunOptimize(const RunArgs& args, const SweepPlan& plan) {
  const OptimizeSpec& spec = *plan.optimize;
  // The middle of the box first, alone: a parameter no point can take is refused before a run.
  const std::vector<double> middle = StartPoints(spec).front();
  if (PointResult check = MakePoint(plan, 0, OptimizePointParameters(spec, middle)); !check.point) {
    PrintErrors(check.errors, args.input);
    return kExitBadInput;
  }
  const fs::path root = args.out.value_or("out/" + plan.name);
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  std::vector<SweepSummaryRow> rows;
  const auto run_round = [&](std::size_t first, const std::vector<nlohmann::json>& params) {
    std::vector<nlohmann::json> summaries(params.size());
    std::vector<std::vector<ValidationError>> errors(params.size());
    for (std::size_t from = 0; from < params.size(); from += cores) {
      std::vector<std::thread> threads;
      for (std::size_t i = from; i < std::min(params.size(), from + cores); ++i) {
        threads.emplace_back([&, i] {
          PointResult point = MakePoint(plan, first + i, params[i]);
          if (!point.point) {
            errors[i] = std::move(point.errors);
            return;
          }
          summaries[i] = RunToFolder(point.point->scenario, root / std::to_string(first + i));
        });
      }
      for (std::thread& t : threads) t.join();
    }
    for (std::size_t i = 0; i < params.size(); ++i) {
      if (!errors[i].empty()) {
        std::cout << "point " << first + i << " is not a scenario:\n";
        PrintErrors(errors[i], args.input);
      } else {
        Report(summaries[i], root / std::to_string(first + i));
      }
    }
    return summaries;
  };
  sweeps::OptimizeOutcome outcome;
  try {
    outcome = sweeps::RunOptimization(spec, run_round);
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << '\n';
    return kExitRunFailed;
  }
  for (const sweeps::OptimizeEvaluation& e : outcome.evaluations) {
    SweepSummaryRow row{e.point, e.params, std::nullopt,
                        e.summary.is_object() ? e.summary["status"].get<std::string>() : "invalid",
                        e.summary};
    row.optimize = OptimizeRowJson(e.start, e.figures.objective, e.figures.feasible,
                                   e.incumbent ? nlohmann::json(*e.incumbent) : nullptr);
    rows.push_back(std::move(row));
  }
  const nlohmann::json result = sweeps::OptimizeOutcomeJson(spec, outcome);
  std::ofstream(root / "optimize.json") << result.dump(2) << '\n';
  std::ofstream(root / "summary.csv", std::ios::binary) << SweepSummaryCsv(rows);
  std::cout << outcome.evaluations.size() << " evaluations, stopped: " << outcome.stop;
  if (outcome.best) {
    std::cout << "; best: point " << *outcome.best << ' ' << result["best"]["params"].dump()
              << ", objective " << result["best"]["objective"].dump();
  }
  std::cout << " -> " << root.string() << '\n';
  return outcome.best ? kExitOk : kExitRunFailed;
}

// A sweep: every point (one folder each, summary.csv beside them), point K alone, or the list.
int RunSweep(const RunArgs& args, const nlohmann::json& doc) {
  const SweepPlan plan = PlanSweep(doc, [&](const std::string& name) {
    // A relative file name is read beside the sweep file first, then as given.
    const fs::path beside = fs::path(args.input).parent_path() / name;
    const bool use_beside = fs::path(name).is_relative() && fs::is_regular_file(beside);
    return LoadDocument(use_beside ? beside.string() : name).doc;
  });
  if (!plan.errors.empty()) {
    PrintErrors(plan.errors, args.input);
    return kExitBadInput;
  }
  if (plan.kind == SweepKind::kOptimize) {
    if (args.point || args.list) {
      std::cerr << "error: an optimisation study's points are chosen as it runs; --point and "
                   "--list are for points, grids and random studies\n";
      return kExitBadInput;
    }
    return RunOptimize(args, plan);
  }
  if (args.point) {
    if (*args.point >= plan.count) {
      std::cerr << "error: --point " << *args.point << " is not in the sweep: it has " << plan.count
                << " points (0 to " << plan.count - 1 << ")\n";
      return kExitBadInput;
    }
    PointResult point = MakePoint(plan, *args.point, PointParameters(plan, *args.point));
    if (!point.point) {
      PrintErrors(point.errors, args.input);
      return kExitBadInput;
    }
    const fs::path dir = args.out.value_or("out/" + plan.name + "/" + std::to_string(*args.point));
    const nlohmann::json summary = RunToFolder(point.point->scenario, dir);
    Report(summary, dir);
    return ExitCodeOf(summary);
  }
  if (args.list) {
    const std::vector<nlohmann::json> params = PointParameters(plan);
    for (std::size_t k = 0; k < params.size(); ++k) {
      PointResult point = MakePoint(plan, k, params[k]);
      if (!point.point) {
        PrintErrors(point.errors, args.input);
        return kExitBadInput;
      }
      std::cout << nlohmann::json{{"point", k},
                                  {"label", point.point->label},
                                  {"params", params[k]},
                                  {"scenario", point.point->document}}
                       .dump()
                << '\n';
    }
    return kExitOk;
  }
  SweepExpansion sweep = ExpandSweep(plan);
  if (!sweep.errors.empty()) {
    PrintErrors(sweep.errors, args.input);
    return kExitBadInput;
  }
  const fs::path root = args.out.value_or("out/" + sweep.name);
  nlohmann::json index = nlohmann::json::array();
  std::vector<SweepSummaryRow> rows;
  int exit_code = kExitOk;
  for (const SweepPoint& point : sweep.points) {
    // A listed point's folder is its label (alpha=2,beta=1); a grid's or a draw's its number.
    const fs::path dir =
        root / (plan.kind == SweepKind::kPoints ? point.label : std::to_string(point.index));
    const nlohmann::json summary = RunToFolder(point.scenario, dir);
    Report(summary, dir);
    index.push_back({{"point", point.index},
                     {"label", point.label},
                     {"gains", point.params},
                     {"folder", dir.filename().string()},
                     {"status", summary["status"]},
                     {"final_e_norm_total", summary["final_e_norm_total"]},
                     {"max_e_norm_total", summary["max_e_norm_total"]},
                     {"settling_time", summary["settling_time"]}});
    rows.push_back({point.index, point.params, std::nullopt, summary["status"], summary});
    if (ExitCodeOf(summary) != kExitOk) exit_code = kExitRunFailed;
  }
  std::ofstream(root / "sweep.json") << index.dump(2) << '\n';
  std::ofstream(root / "summary.csv", std::ios::binary) << SweepSummaryCsv(rows);
  return exit_code;
}

}  // namespace

int RunCommand(const RunArgs& args) {
  LoadedDocument loaded = LoadDocument(args.input);
  if (!loaded.doc) {
    PrintErrors(loaded.errors, args.input);
    return kExitBadInput;
  }

  if (IsSweep(*loaded.doc)) {
    if (args.mcap) {
      std::cerr << "error: --mcap writes the file of one scenario's run; " << args.input
                << " is a sweep\n";
      return kExitBadInput;
    }
    return RunSweep(args, *loaded.doc);
  }
  if (args.point || args.list) {
    std::cerr << "error: --point and --list are for sweeps ({\"kind\": \"sweep\", …}); "
              << args.input << " is a scenario\n";
    return kExitBadInput;
  }

  ParseResult parsed = ParseScenario(*loaded.doc);
  if (!parsed.scenario) {
    PrintErrors(parsed.errors, args.input);
    return kExitBadInput;
  }
  const fs::path dir = args.out.value_or("out/" + parsed.scenario->name);
  const nlohmann::json summary = RunToFolder(*parsed.scenario, dir, args.mcap, true);
  Report(summary, dir);
  return ExitCodeOf(summary);
}

}  // namespace guk::cli
