// `guk import FOLDER --db DB`: the finished points of a spooled sweep (`guk sweep submit`, or a
// server's DIR/ID) stored as runs of one sweep, exactly as a server importing them would. Run
// again later, it adds the points that have finished since (each point is imported once) and
// tries again the points that failed. A point whose output is not its scenario's (slurm_spool.h,
// LoadPointOutput) is stored failed with the reason; the exit status is then 1.

#include <cctype>
#include <filesystem>
#include <iostream>
#include <set>

#include "engine/scenario/presets.h"
#include "engine/scenario/sweep.h"
#include "server/cli.h"
#include "server/storage/store.h"
#include "server/sweeps/point_import.h"
#include "server/sweeps/slurm_tables.h"

namespace guk::cli {

namespace fs = std::filesystem;

int ImportCommand(const ImportArgs& args) {
  const std::string& folder = args.folder;
  const std::string& db = args.db;
  const fs::path dir = fs::absolute(folder);
  const sweeps::SpoolJsonLimits limits;
  nlohmann::json doc;
  try {
    doc = sweeps::ReadSpoolJson(dir / "sweep.json", {sweeps::kMaxSweepJsonBytes, limits.max_depth});
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << '\n';
    return kExitBadInput;
  }
  // A scenario named by the sweep is a file beside sweep.json or a preset.
  const SweepPlan plan =
      PlanSweep(doc, [&](const std::string& name) -> std::optional<nlohmann::json> {
        const fs::path beside = dir / name;
        std::error_code ec;
        if (fs::path(name).is_relative() && fs::exists(fs::symlink_status(beside, ec))) {
          try {
            return sweeps::ReadSpoolJson(beside, limits);
          } catch (const std::exception&) {
            return std::nullopt;
          }
        }
        return FindPreset(name);
      });
  if (!plan.errors.empty()) {
    std::cerr << "error: " << (dir / "sweep.json").string() << plan.errors.front().path << ": "
              << plan.errors.front().message << '\n';
    return kExitBadInput;
  }
  std::size_t imported = 0, missing = 0, failed = 0, already = 0;
  std::int64_t sweep_id = 0;
  try {
    if (fs::path(db).has_parent_path()) fs::create_directories(fs::path(db).parent_path());
    storage::Store store(db);
    // An earlier `guk import` stopped in the middle of a point: that point starts again.
    if (const std::size_t dropped = sweeps::DropUnfinishedImports(store); dropped > 0) {
      std::cout << dropped << " point import(s) cut short earlier: their partial runs deleted\n";
    }
    if (auto known = sweeps::FindSlurmSweepBySpool(store.db(), dir.string())) {
      sweep_id = known->sweep_id;
    } else {
      // The points' parameters as the server stores a sweep's, whatever form sweep.json gives
      // them in (a list, a grid, a random study).
      const std::string points_text = nlohmann::json(PointParameters(plan)).dump();
      std::string job_id;
      try {
        job_id = sweeps::ReadSpoolFile(dir / "job_id", 64);
        while (!job_id.empty() && std::isspace(static_cast<unsigned char>(job_id.back()))) {
          job_id.pop_back();
        }
      } catch (const std::exception&) {
        job_id.clear();  // not submitted with sbatch (an Indexed Job, say)
      }
      storage::Transaction transaction(store.db());
      sweep_id = store.CreateSweep(plan.name, plan.base.dump(), points_text);
      sweeps::InsertSlurmSweep(store.db(), {sweep_id, job_id, dir.string(),
                                            static_cast<std::int64_t>(plan.count), "finished"});
      transaction.Commit();
    }
    std::set<std::int64_t> done;
    for (const auto& p : sweeps::ListSlurmPoints(store.db(), sweep_id)) {
      if (p.state == "done") done.insert(p.point);
    }
    already = done.size();
    for (std::size_t k = 0; k < plan.count; ++k) {
      const auto index = static_cast<std::int64_t>(k);
      if (done.contains(index)) continue;
      const fs::path point_dir = dir / "points" / std::to_string(k);
      if (!sweeps::PointFinished(point_dir)) {
        ++missing;
        continue;
      }
      // A point whose output cannot be imported is stored failed with the reason, and the
      // import goes on with the next point.
      try {
        PointResult point = MakePoint(plan, k, PointParameters(plan, k));
        if (!point.point) throw std::runtime_error(point.errors.front().message);
        const auto output = sweeps::LoadPointOutput(point_dir, point.point->scenario, limits);
        sweeps::StorePoint(store, sweep_id, *point.point, plan.name + " " + point.point->label,
                           output);
        ++imported;
      } catch (const std::exception& e) {
        const std::string reason =
            std::string("the point's output could not be imported: ") + e.what();
        sweeps::InsertSlurmPoint(store.db(), {sweep_id, index, std::nullopt, "failed", reason});
        std::cerr << "point " << k << " failed: " << reason << '\n';
        ++failed;
      }
    }
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << '\n';
    return kExitBadInput;
  }
  std::cout << "sweep " << sweep_id << ": imported " << imported << " point(s), " << already
            << " already there, " << missing << " not finished, " << failed << " failed\n";
  return failed > 0 ? kExitRunFailed : kExitOk;
}

}  // namespace guk::cli
