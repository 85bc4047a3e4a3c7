#include "server/runs/run_manager.h"

#include <algorithm>
#include <chrono>
#include <iostream>
#include <sstream>

#include "server/request_log.h"

namespace guk::runs {

using storage::RunStatus;

Reservation::~Reservation() {
  if (manager_ != nullptr && places_ > 0) manager_->Release(places_);
}

RunManager::RunManager(ManagerOptions options, storage::StoreWriter& writer)
    : options_(options), writer_(writer) {
  for (int k = 0; k < options_.workers; ++k) workers_.emplace_back([this] { WorkerLoop(); });
}

RunManager::~RunManager() { Shutdown(); }

std::optional<Reservation> RunManager::Reserve(std::size_t places) {
  std::lock_guard lock(mutex_);
  if (stopping_ || queue_.size() + reserved_ + places > options_.max_queued) return std::nullopt;
  reserved_ += places;
  return Reservation(this, places);
}

void RunManager::Release(std::size_t places) {
  std::lock_guard lock(mutex_);
  reserved_ -= places;
}

std::shared_ptr<ActiveRun> RunManager::Submit(Reservation& reservation, RunSpec spec) {
  if (reservation.places_ == 0) throw std::logic_error("RunManager::Submit: no place reserved");
  spec.row.status = RunStatus::kQueued;
  const storage::NewRun row = spec.row;
  const std::int64_t id =
      writer_.Submit([row](storage::Store& s) { return s.CreateRun(row); }).get();
  auto run =
      std::make_shared<ActiveRun>(id, spec.row.mode, std::move(spec.scenario),
                                  std::move(spec.document), spec.speed, std::move(spec.schedule));
  {
    std::lock_guard lock(mutex_);
    reservation.places_ -= 1;
    reserved_ -= 1;
    active_[id] = run;
    queue_.push_back(run);
  }
  work_cv_.notify_one();
  return run;
}

std::shared_ptr<ActiveRun> RunManager::Find(std::int64_t id) const {
  std::lock_guard lock(mutex_);
  const auto it = active_.find(id);
  return it == active_.end() ? nullptr : it->second;
}

CancelOutcome RunManager::Cancel(std::int64_t id) {
  std::shared_ptr<ActiveRun> run;
  {
    std::lock_guard lock(mutex_);
    const auto it = active_.find(id);
    if (it == active_.end()) return CancelOutcome::kNotActive;
    run = it->second;
    const auto queued = std::find(queue_.begin(), queue_.end(), run);
    if (queued != queue_.end())
      queue_.erase(queued);
    else
      run = nullptr;
  }
  if (run) {
    // Never started: stored as cancelled at once, then forgotten.
    writer_.FinishRun(id, RunStatus::kCancelled, std::nullopt, "cancelled before it started");
    writer_.Flush();
    run->Finish(RunStatus::kCancelled, 0,
                std::make_shared<const std::string>(
                    R"({"type":"end","status":"cancelled","summary":null})"));
    Forget(id);
    return CancelOutcome::kCancelled;
  }
  RunCommand stop;
  stop.kind = CommandKind::kStop;
  if (auto active = Find(id)) active->Submit(stop);  // refused only when already stopping
  return CancelOutcome::kStopping;
}

std::size_t RunManager::queued() const {
  std::lock_guard lock(mutex_);
  return queue_.size();
}

std::size_t RunManager::running() const {
  std::lock_guard lock(mutex_);
  return running_;
}

void RunManager::Forget(std::int64_t id) {
  std::lock_guard lock(mutex_);
  active_.erase(id);
}

void RunManager::WorkerLoop() {
  for (;;) {
    std::shared_ptr<ActiveRun> run;
    {
      std::unique_lock lock(mutex_);
      work_cv_.wait(lock, [this] { return stopping_ || !queue_.empty(); });
      if (stopping_) return;
      run = queue_.front();
      queue_.pop_front();
      ++running_;
    }
    const auto started = std::chrono::steady_clock::now();
    Execute(run);
    const RunSnapshot end = run->Snapshot();
    std::ostringstream line;  // the server log, text or JSON lines (request_log.h)
    line << "run " << run->id() << " (" << storage::RunModeName(run->mode()) << ") "
         << storage::RunStatusName(end.status) << ": " << end.frames << " frames to t = " << end.t
         << " in "
         << std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count()
         << " s";
    log::Message(line.str());
    Forget(run->id());
    std::lock_guard lock(mutex_);
    --running_;
  }
}

void RunManager::Shutdown() {
  std::deque<std::shared_ptr<ActiveRun>> queued;
  {
    std::lock_guard lock(mutex_);
    if (stopping_) return;
    stopping_ = true;
    queued.swap(queue_);
    for (auto& [id, run] : active_) run->Interrupt();
  }
  work_cv_.notify_all();
  for (std::thread& worker : workers_) worker.join();
  workers_.clear();
  for (const auto& run : queued) {
    writer_.FinishRun(run->id(), RunStatus::kInterrupted, std::nullopt,
                      "the server stopped before the run started");
  }
  writer_.Flush();
}

}  // namespace guk::runs
