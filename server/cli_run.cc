// `guk run S.json|PRESET [--out DIR]`: a scenario to DIR/samples.csv + DIR/summary.json, or a
// sweep to one such folder per point.

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "engine/diagnostics.h"
#include "engine/samples_csv.h"
#include "engine/simulation.h"
#include "engine/summary.h"
#include "engine/sweep.h"
#include "server/cli.h"
#include "server/cli_input.h"

namespace guk::cli {

namespace fs = std::filesystem;

namespace {

struct RunArgs {
  std::string input;
  std::optional<std::string> out;
};

std::optional<RunArgs> ParseRunArgs(const std::vector<std::string>& args) {
  RunArgs out;
  for (std::size_t k = 0; k < args.size(); ++k) {
    if (args[k] == "--out" && k + 1 < args.size()) {
      out.out = args[++k];
    } else if (args[k].starts_with("--out=")) {
      out.out = args[k].substr(6);
    } else if (!args[k].starts_with("-") && out.input.empty()) {
      out.input = args[k];
    } else {
      std::cerr << "error: unexpected argument '" << args[k] << "'\n";
      return std::nullopt;
    }
  }
  if (out.input.empty()) {
    std::cerr << "error: missing scenario: guk run SCENARIO.json|PRESET [--out DIR]\n";
    return std::nullopt;
  }
  return out;
}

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

// Runs one scenario into dir; returns the summary.
nlohmann::json RunToFolder(const Scenario& scenario, const fs::path& dir) {
  fs::create_directories(dir);
  std::ofstream csv(dir / "samples.csv", std::ios::binary);
  std::string buffer;
  buffer.reserve(1 << 20);
  buffer.append(kSamplesCsvHeader);
  buffer += '\n';

  Simulation simulation(scenario);
  Progress progress(scenario.sim.t_end);
  AppendFrameRows(simulation.frame(), buffer);
  while (!simulation.done()) {
    if (simulation.Advance()) AppendFrameRows(simulation.frame(), buffer);
    if (buffer.size() > (1u << 20)) {
      csv << buffer;
      buffer.clear();
    }
    progress.Update(simulation.frame().t);
  }
  csv << buffer;
  const nlohmann::json summary = SummaryJson(simulation, Diagnose(scenario));
  std::ofstream(dir / "summary.json") << summary.dump(2) << '\n';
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

}  // namespace

int RunCommand(const std::vector<std::string>& args) {
  const std::optional<RunArgs> run_args = ParseRunArgs(args);
  if (!run_args) return kExitBadInput;
  LoadedDocument loaded = LoadDocument(run_args->input);
  if (!loaded.doc) {
    PrintErrors(loaded.errors, run_args->input);
    return kExitBadInput;
  }

  if (IsSweep(*loaded.doc)) {
    SweepExpansion sweep = ExpandSweep(*loaded.doc, [&](const std::string& name) {
      // A relative file name is read beside the sweep file first, then as given.
      const fs::path beside = fs::path(run_args->input).parent_path() / name;
      const bool use_beside = fs::path(name).is_relative() && fs::is_regular_file(beside);
      return LoadDocument(use_beside ? beside.string() : name).doc;
    });
    if (!sweep.errors.empty()) {
      PrintErrors(sweep.errors, run_args->input);
      return kExitBadInput;
    }
    const fs::path root = run_args->out.value_or("out/" + sweep.name);
    nlohmann::json index = nlohmann::json::array();
    int exit_code = kExitOk;
    for (const SweepPoint& point : sweep.points) {
      const fs::path dir = root / point.label;
      const nlohmann::json summary = RunToFolder(point.scenario, dir);
      Report(summary, dir);
      index.push_back({{"label", point.label},
                       {"gains", point.gains},
                       {"status", summary["status"]},
                       {"final_e_norm_total", summary["final_e_norm_total"]},
                       {"max_e_norm_total", summary["max_e_norm_total"]},
                       {"settling_time", summary["settling_time"]}});
      if (ExitCodeOf(summary) != kExitOk) exit_code = kExitRunFailed;
    }
    std::ofstream(root / "sweep.json") << index.dump(2) << '\n';
    return exit_code;
  }

  ParseResult parsed = ParseScenario(*loaded.doc);
  if (!parsed.scenario) {
    PrintErrors(parsed.errors, run_args->input);
    return kExitBadInput;
  }
  const fs::path dir = run_args->out.value_or("out/" + parsed.scenario->name);
  const nlohmann::json summary = RunToFolder(*parsed.scenario, dir);
  Report(summary, dir);
  return ExitCodeOf(summary);
}

}  // namespace guk::cli
