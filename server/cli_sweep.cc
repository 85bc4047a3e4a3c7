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

int SweepSubmitCommand(const SweepSubmitArgs& args) {
  const std::string& input = args.input;
  const std::string& spool = args.spool;
  sweeps::SlurmSettings settings;
  settings.max_parallel = args.max_parallel;
  settings.sbatch_options = sweeps::SplitOptions(args.slurm_options);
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
  if (plan.errors.empty() && plan.kind == SweepKind::kOptimize) {
    std::cerr << "error: /optimize: an optimisation study chooses its points as it runs, so it "
                 "is not one job array; run it with guk run "
              << input << " or POST it to /api/sweeps\n";
    return kExitBadInput;
  }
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
