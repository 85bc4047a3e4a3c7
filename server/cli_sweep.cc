// `guk sweep submit SWEEP --slurm --spool DIR [--max-parallel P] [--slurm-options "…"]`: a
// sweep submitted to Slurm from a login node without a server. The points land in the spool
// folder; `guk import FOLDER --db DB` brings them into a database later.

#include <ctime>
#include <filesystem>
#include <iostream>

#include "engine/scenario/sweep.h"
#include "server/cli.h"
#include "server/cli_input.h"
#include "server/sweeps/slurm_spool.h"

namespace guk::cli {

namespace fs = std::filesystem;

namespace {

constexpr const char* kSweepUsage =
    "usage: guk sweep submit SWEEP.json|PRESET --slurm --spool DIR [--max-parallel P]\n"
    "                        [--slurm-options \"--partition=x ...\"]\n"
    "  writes DIR/cli-N/ (sweep.json with every point, job.sh) and submits one job array;\n"
    "  then guk import DIR/cli-N --db DB\n";

}  // namespace

int SweepCommand(const std::vector<std::string>& args) {
  if (args.empty() || args[0] != "submit") {
    std::cerr << (args.empty() ? "error: missing subcommand\n"
                               : "error: unknown subcommand '" + args[0] + "'\n")
              << kSweepUsage;
    return kExitBadInput;
  }
  std::string input, spool;
  bool slurm = false;
  sweeps::SlurmSettings settings;
  for (std::size_t k = 1; k < args.size(); ++k) {
    const std::string& a = args[k];
    const bool has_value = k + 1 < args.size();
    if (a == "--slurm") {
      slurm = true;
    } else if (a == "--spool" && has_value) {
      spool = args[++k];
    } else if (a == "--max-parallel" && has_value) {
      try {
        settings.max_parallel = std::stoi(args[++k]);
      } catch (const std::exception&) {
        settings.max_parallel = -1;
      }
      if (settings.max_parallel < 0) {
        std::cerr << "error: --max-parallel must be an integer >= 0\n";
        return kExitBadInput;
      }
    } else if (a == "--slurm-options" && has_value) {
      settings.sbatch_options = sweeps::SplitOptions(args[++k]);
    } else if (!a.starts_with("-") && input.empty()) {
      input = a;
    } else {
      std::cerr << "error: unexpected argument '" << a << "'\n" << kSweepUsage;
      return kExitBadInput;
    }
  }
  if (input.empty() || spool.empty() || !slurm) {
    std::cerr << "error: guk sweep submit needs a sweep, --slurm and --spool DIR\n" << kSweepUsage;
    return kExitBadInput;
  }
  LoadedDocument loaded = LoadDocument(input);
  if (!loaded.doc) {
    PrintErrors(loaded.errors, input);
    return kExitBadInput;
  }
  if (!IsSweep(*loaded.doc)) {
    std::cerr << "error: " << input << " is not a sweep ({\"kind\": \"sweep\", …})\n";
    return kExitBadInput;
  }
  const SweepPlan plan = PlanSweep(*loaded.doc, [&](const std::string& name) {
    const fs::path beside = fs::path(input).parent_path() / name;
    const bool use_beside = fs::path(name).is_relative() && fs::is_regular_file(beside);
    return LoadDocument(use_beside ? beside.string() : name).doc;
  });
  const std::vector<nlohmann::json> params =
      plan.errors.empty() ? PointParameters(plan) : std::vector<nlohmann::json>{};
  const std::vector<ValidationError> errors = CheckEveryPoint(plan, params);
  if (!errors.empty()) {
    PrintErrors(errors, input);
    return kExitBadInput;
  }
  // The first free DIR/cli-N: a server sharing the spool uses DIR/ID.
  fs::create_directories(spool);
  fs::path dir;
  for (int n = 1;; ++n) {
    dir = fs::absolute(fs::path(spool) / ("cli-" + std::to_string(n)));
    std::error_code ec;
    if (fs::create_directory(dir, ec)) break;
    if (ec) {
      std::cerr << "error: cannot create " << dir.string() << ": " << ec.message() << '\n';
      return kExitBadInput;
    }
  }
  try {
    sweeps::WriteSpool(dir, ExpandedSweepDocument(plan, params), sweeps::SelfExecutable());
    const std::string job_id =
        sweeps::SubmitArray(dir, params.size(), settings, "guk-" + dir.filename().string());
    std::cout << "submitted " << params.size() << " points as Slurm job " << job_id << " -> "
              << dir.string() << "\n  when it has run: guk import " << dir.string() << " --db DB\n";
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << '\n';
    return kExitRunFailed;
  }
  return kExitOk;
}

}  // namespace guk::cli
