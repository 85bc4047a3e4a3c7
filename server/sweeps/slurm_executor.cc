#include "server/sweeps/slurm_executor.h"

#include <iostream>

#include "server/storage/write_and_wait.h"
#include "server/sweeps/point_import.h"
#include "server/sweeps/slurm_tables.h"

namespace guk::sweeps {

namespace fs = std::filesystem;

namespace {

std::optional<SweepPlan> LoadPlan(const fs::path& spool, const SpoolJsonLimits& limits,
                                  std::string& error) {
  try {
    const nlohmann::json doc =
        ReadSpoolJson(spool / "sweep.json", {kMaxSweepJsonBytes, limits.max_depth});
    SweepPlan plan = PlanSweep(doc, [](const std::string&) { return std::nullopt; });
    if (!plan.errors.empty()) {
      error = (spool / "sweep.json").string() + plan.errors.front().path + ": " +
              plan.errors.front().message;
      return std::nullopt;
    }
    return plan;
  } catch (const std::exception& e) {
    error = e.what();
    return std::nullopt;
  }
}

bool Resolved(const PointState& p) {
  return p.state == "done" || p.state == "failed" || p.state == "cancelled";
}

}  // namespace

SlurmExecutor::SlurmExecutor(SlurmSettings settings, storage::StoreWriter& writer,
                             std::chrono::milliseconds poll_interval)
    : settings_(std::move(settings)), writer_(writer), poll_interval_(poll_interval) {
  if (settings_.guk_binary.empty()) settings_.guk_binary = SelfExecutable();
  // Points whose import a stop cut short: their partial runs go, and they import again.
  if (const std::size_t dropped = DropUnfinishedImports(writer_); dropped > 0) {
    std::cerr << "guk serve: " << dropped << " Slurm point import(s) cut short; importing again\n";
  }
  // Every Slurm sweep the database knows, with the ends of its points.
  auto known = storage::SubmitAndWait(writer_, [](storage::Store& s) {
    std::vector<std::pair<SlurmSweepRow, std::vector<SlurmPointRow>>> out;
    for (const char* state : {"running", "finished", "cancelled"}) {
      for (SlurmSweepRow& row : ListSlurmSweeps(s.db(), state)) {
        auto points = ListSlurmPoints(s.db(), row.sweep_id);
        out.emplace_back(std::move(row), std::move(points));
      }
    }
    return out;
  });
  for (auto& [row, points] : known) {
    auto watched = std::make_shared<Watched>();
    watched->status = {row.sweep_id, row.job_id, row.spool, row.state,
                       std::vector<PointState>(static_cast<std::size_t>(row.points))};
    watched->missing.assign(static_cast<std::size_t>(row.points), 0);
    for (const SlurmPointRow& p : points) {
      if (p.point < row.points) {
        watched->status.points[static_cast<std::size_t>(p.point)] = {p.state, p.run_id, p.error};
      }
    }
    if (row.state == "running") {
      std::string error;
      watched->plan = LoadPlan(row.spool, settings_.json, error);
      if (!watched->plan) {
        std::cerr << "guk serve: sweep " << row.sweep_id
                  << ": its points cannot be imported: " << error << '\n';
      }
    }
    sweeps_[row.sweep_id] = std::move(watched);
  }
  thread_ = std::thread([this] { Loop(); });
}

SlurmExecutor::~SlurmExecutor() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  thread_.join();
}

void SlurmExecutor::Submit(std::int64_t sweep_id, const nlohmann::json& expanded_sweep,
                           std::size_t points, const boost::asio::any_io_executor& where,
                           std::function<void(std::exception_ptr error, std::string job_id)> done) {
  // A folder of this sweep's own: SPOOL/ID, or SPOOL/ID-TOKEN when SPOOL/ID is taken (by a
  // sweep of another database on the same spool, say), so no earlier output is taken for it.
  const fs::path dir = CreateSpoolFolder(settings_.spool, std::to_string(sweep_id));
  WriteSpool(dir, expanded_sweep, settings_.guk_binary);
  auto watched = std::make_shared<Watched>();
  std::string error;
  watched->plan = LoadPlan(dir, settings_.json, error);
  if (!watched->plan)
    throw std::runtime_error("the spool's sweep.json does not read back: " + error);
  const std::string job_id =
      SubmitArray(dir, points, settings_, "guk-sweep-" + std::to_string(sweep_id));
  watched->status = {sweep_id, job_id, dir.string(), "running", std::vector<PointState>(points)};
  watched->missing.assign(points, 0);
  const SlurmSweepRow row{sweep_id, job_id, dir.string(), static_cast<std::int64_t>(points),
                          "running"};
  // Watched once its row is stored, so that a restart finds every sweep it was told of.
  writer_.Submit(
      [row](storage::Store& s) { InsertSlurmSweep(s.db(), row); }, where,
      [this, sweep_id, watched, job_id, done = std::move(done)](std::exception_ptr error) {
        if (!error) {
          {
            std::lock_guard lock(mutex_);
            sweeps_[sweep_id] = watched;
          }
          wake_.notify_all();
        }
        done(error, job_id);
      });
}

std::optional<SlurmSweepStatus> SlurmExecutor::Status(std::int64_t sweep_id) const {
  std::lock_guard lock(mutex_);
  const auto it = sweeps_.find(sweep_id);
  if (it == sweeps_.end()) return std::nullopt;
  return it->second->status;
}

bool SlurmExecutor::Cancel(std::int64_t sweep_id, std::string& error) {
  std::string job_id;
  {
    std::lock_guard lock(mutex_);
    const auto it = sweeps_.find(sweep_id);
    if (it == sweeps_.end() || it->second->status.state != "running") {
      error = "sweep " + std::to_string(sweep_id) + " is not a running Slurm sweep";
      return false;
    }
    it->second->cancelling = true;
    job_id = it->second->status.job_id;
  }
  const bool ok = CancelArray(job_id, error);
  wake_.notify_all();
  return ok;
}

void SlurmExecutor::Loop() {
  std::unique_lock lock(mutex_);
  while (!stop_) {
    lock.unlock();
    try {
      PollOnce();
    } catch (const std::exception& e) {
      std::cerr << "guk serve: the Slurm watcher failed a round: " << e.what() << '\n';
    }
    lock.lock();
    wake_.wait_for(lock, poll_interval_, [this] { return stop_; });
  }
}

void SlurmExecutor::PollOnce() {
  std::vector<std::int64_t> running;
  {
    std::lock_guard lock(mutex_);
    for (const auto& [id, w] : sweeps_) {
      if (w->status.state == "running") running.push_back(id);
    }
  }
  for (std::int64_t id : running) PollSweep(id);
}

void SlurmExecutor::PollSweep(std::int64_t sweep_id) {
  std::shared_ptr<Watched> w;
  {
    std::lock_guard lock(mutex_);
    w = sweeps_.at(sweep_id);
  }
  // squeue first, the spool second: a task squeue no longer lists has finished before we look
  // at its folder, so a missing summary.json then means it ended without one.
  std::string error;
  const auto queued = QueryArray(w->status.job_id, error);
  if (!queued) {
    std::cerr << "guk serve: sweep " << sweep_id << ": " << error << '\n';
    return;
  }
  const fs::path spool(w->status.spool);
  bool all_resolved = true;
  for (std::size_t k = 0; k < w->status.points.size(); ++k) {
    PointState current;
    {
      std::lock_guard lock(mutex_);
      current = w->status.points[k];
    }
    if (Resolved(current)) continue;
    const fs::path dir = spool / "points" / std::to_string(k);
    if (PointFinished(dir) && w->plan) {
      PointState next;
      try {
        PointResult point = MakePoint(*w->plan, k, PointParameters(*w->plan, k));
        if (!point.point) throw std::runtime_error(point.errors.front().message);
        const PointOutput output = LoadPointOutput(dir, point.point->scenario, settings_.json);
        const std::string name = w->plan->name + " " + point.point->label;
        const SweepPoint& p = *point.point;
        const ImportedPoint imported = ImportPoint(writer_, sweep_id, p, name, output);
        next.run_id = imported.run_id;
        next.state = imported.fault ? "failed" : "done";
        if (imported.fault) next.error = "storage: " + *imported.fault;
      } catch (const std::exception& e) {
        next.state = "failed";
        next.error = std::string("the point's output could not be imported: ") + e.what();
      }
      Resolve(sweep_id, k, next);
      continue;
    }
    const auto task = queued->find(static_cast<long>(k));
    if (task != queued->end()) {
      std::lock_guard lock(mutex_);
      w->status.points[k].state = task->second == TaskState::kPending ? "pending" : "running";
      w->missing[k] = 0;
      all_resolved = false;
      continue;
    }
    // Neither queued nor finished: twice in a row, so that a slow shared file system gets a
    // second look before the point is called failed.
    bool give_up = false;
    {
      std::lock_guard lock(mutex_);
      give_up = ++w->missing[k] >= 2 || w->cancelling;
    }
    if (!give_up) {
      all_resolved = false;
      continue;
    }
    if (w->cancelling) {
      Resolve(sweep_id, k, {"cancelled", std::nullopt, "cancelled with scancel"});
    } else {
      Resolve(sweep_id, k, {"failed", std::nullopt, LogTail(spool, k)});
    }
  }
  if (!all_resolved) return;
  const std::string state = w->cancelling ? "cancelled" : "finished";
  storage::SubmitAndWait(writer_,
                         [&](storage::Store& s) { SetSlurmSweepState(s.db(), sweep_id, state); });
  std::lock_guard lock(mutex_);
  w->status.state = state;
}

void SlurmExecutor::Resolve(std::int64_t sweep_id, std::size_t point, PointState state) {
  // An imported point (done, or failed storing its frames) has its row from the import.
  if (!state.run_id) {
    const SlurmPointRow row{sweep_id, static_cast<std::int64_t>(point), std::nullopt, state.state,
                            state.error};
    storage::SubmitAndWait(writer_, [row](storage::Store& s) { InsertSlurmPoint(s.db(), row); });
  }
  std::shared_ptr<Watched> w;
  std::lock_guard lock(mutex_);
  sweeps_.at(sweep_id)->status.points[point] = std::move(state);
}

}  // namespace guk::sweeps
