// `guk import FOLDER --db DB`: the finished points of a spooled sweep (`guk sweep submit`, or a
// server's DIR/ID) stored as runs of one sweep, exactly as a server importing them would. Run
// again later, it adds the points that have finished since (each point is imported once).

#include <filesystem>
#include <fstream>
#include <iostream>
#include <set>
#include <sstream>

#include "engine/scenario/sweep.h"
#include "server/cli.h"
#include "server/storage/store.h"
#include "server/sweeps/point_import.h"
#include "server/sweeps/slurm_tables.h"

namespace guk::cli {

namespace fs = std::filesystem;

int ImportCommand(const std::vector<std::string>& args) {
  std::string folder, db = "./data/guk.db";
  for (std::size_t k = 0; k < args.size(); ++k) {
    if (args[k] == "--db" && k + 1 < args.size()) {
      db = args[++k];
    } else if (!args[k].starts_with("-") && folder.empty()) {
      folder = args[k];
    } else {
      std::cerr << "error: unexpected argument '" << args[k] << "'\n"
                << "usage: guk import SPOOL/SWEEP --db DB\n";
      return kExitBadInput;
    }
  }
  if (folder.empty()) {
    std::cerr << "error: missing folder: guk import SPOOL/SWEEP --db DB\n";
    return kExitBadInput;
  }
  const fs::path dir = fs::absolute(folder);
  std::ifstream in(dir / "sweep.json", std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  const nlohmann::json doc = nlohmann::json::parse(text.str(), nullptr, false);
  if (!in || doc.is_discarded()) {
    std::cerr << "error: " << (dir / "sweep.json").string() << ": missing or not JSON\n";
    return kExitBadInput;
  }
  const SweepPlan plan = PlanSweep(doc, [](const std::string&) { return std::nullopt; });
  if (!plan.errors.empty()) {
    std::cerr << "error: " << (dir / "sweep.json").string() << plan.errors.front().path << ": "
              << plan.errors.front().message << '\n';
    return kExitBadInput;
  }
  try {
    if (fs::path(db).has_parent_path()) fs::create_directories(fs::path(db).parent_path());
    storage::Store store(db);
    sweeps::EnsureSlurmTables(store.db());
    // An earlier `guk import` stopped in the middle of a point: that point starts again.
    if (const std::size_t dropped = sweeps::DropUnfinishedImports(store); dropped > 0) {
      std::cout << dropped << " point import(s) cut short earlier: their partial runs deleted\n";
    }
    std::int64_t sweep_id = 0;
    if (auto known = sweeps::FindSlurmSweepBySpool(store.db(), dir.string())) {
      sweep_id = known->sweep_id;
    } else {
      storage::Transaction transaction(store.db());
      sweep_id = store.CreateSweep(plan.name, plan.base.dump(), doc["points"].dump());
      std::string job_id;
      std::ifstream(dir / "job_id") >> job_id;
      sweeps::InsertSlurmSweep(store.db(), {sweep_id, job_id, dir.string(),
                                            static_cast<std::int64_t>(plan.count), "finished"});
      transaction.Commit();
    }
    std::set<std::int64_t> done;
    for (const auto& p : sweeps::ListSlurmPoints(store.db(), sweep_id)) {
      if (p.state == "done") done.insert(p.point);
    }
    std::size_t imported = 0, missing = 0;
    for (std::size_t k = 0; k < plan.count; ++k) {
      if (done.contains(static_cast<std::int64_t>(k))) continue;
      const fs::path point_dir = dir / "points" / std::to_string(k);
      if (!sweeps::PointFinished(point_dir)) {
        ++missing;
        continue;
      }
      PointResult point = MakePoint(plan, k, PointParameters(plan, k));
      if (!point.point) throw std::runtime_error(point.errors.front().message);
      const auto output = sweeps::LoadPointOutput(point_dir, point.point->scenario.nodes());
      sweeps::StorePoint(store, sweep_id, *point.point, plan.name + " " + point.point->label,
                         output);
      ++imported;
    }
    std::cout << "sweep " << sweep_id << ": imported " << imported << " point(s), " << done.size()
              << " already there, " << missing << " not finished\n";
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << '\n';
    return kExitBadInput;
  }
  return kExitOk;
}

}  // namespace guk::cli
