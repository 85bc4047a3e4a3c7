#include "server/runs/run_manager.h"

#include <algorithm>
#include <chrono>
#include <iostream>
#include <sstream>
#include <stdexcept>

#include <boost/asio/steady_timer.hpp>

#include "server/process/heap_policy.h"
#include "server/request_log.h"

namespace guk::runs {

using storage::RunStatus;

Reservation::~Reservation() {
  if (manager_ != nullptr && places_ > 0) manager_->Release(places_, live_);
}

RunManager::RunManager(ManagerOptions options, storage::StoreWriter& writer)
    : options_(options),
      writer_(writer),
      pool_(static_cast<std::size_t>(std::max(1, options_.workers))) {}

RunManager::~RunManager() { Shutdown(); }

std::optional<Reservation> RunManager::Reserve(std::size_t places) {
  std::lock_guard lock(mutex_);
  if (stopping_ || queue_.size() + reserved_ + places > options_.max_queued) return std::nullopt;
  reserved_ += places;
  return Reservation(this, places, false);
}

std::variant<Reservation, ReserveRefusal> RunManager::ReserveFor(storage::RunMode mode) {
  if (mode == storage::RunMode::kBatch) {
    auto reservation = Reserve(1);
    if (!reservation) return ReserveRefusal::kQueueFull;
    return std::move(*reservation);
  }
  std::lock_guard lock(mutex_);
  if (stopping_) return ReserveRefusal::kQueueFull;
  if (CountRunning(true) + reserved_live_ + 1 > options_.max_live_runs)
    return ReserveRefusal::kTooManyLiveRuns;
  reserved_live_ += 1;
  return Reservation(this, 1, true);
}

void RunManager::Release(std::size_t places, bool live) {
  std::lock_guard lock(mutex_);
  (live ? reserved_live_ : reserved_) -= places;
}

void RunManager::Submit(Reservation reservation, std::vector<RunSpec> specs,
                        const boost::asio::any_io_executor& where, Created created) {
  if (reservation.places_ < specs.size()) {
    throw std::logic_error("RunManager::Submit: fewer places reserved than runs");
  }
  std::vector<storage::NewRun> rows;
  rows.reserve(specs.size());
  for (RunSpec& spec : specs) {
    spec.row.status = RunStatus::kQueued;
    rows.push_back(spec.row);
  }
  // The reservation and the specs travel with the write: a std::function must be copyable.
  auto held = std::make_shared<std::pair<Reservation, std::vector<RunSpec>>>(std::move(reservation),
                                                                             std::move(specs));
  writer_.Submit(
      [rows = std::move(rows)](storage::Store& s) {
        std::vector<std::int64_t> ids;
        ids.reserve(rows.size());
        for (const storage::NewRun& row : rows) ids.push_back(s.CreateRun(row));
        return ids;
      },
      where,
      [this, held, created = std::move(created)](std::exception_ptr error,
                                                 std::vector<std::int64_t> ids) {
        if (error) return created(error, {});
        created(nullptr, Register(held->first, held->second, ids));
      });
}

std::vector<std::shared_ptr<ActiveRun>> RunManager::Register(Reservation& reservation,
                                                             std::vector<RunSpec>& specs,
                                                             const std::vector<std::int64_t>& ids) {
  std::vector<std::shared_ptr<ActiveRun>> runs;
  for (std::size_t k = 0; k < specs.size(); ++k) {
    RunSpec& spec = specs[k];
    const std::int64_t id = ids.at(k);
    auto run = std::make_shared<ActiveRun>(
        id, spec.row.mode, std::move(spec.scenario), std::move(spec.document), spec.speed,
        std::move(spec.schedule), writer_, pool_.get_executor(), options_.run,
        [this](ActiveRun& finished, const RunEnd& end) { OnFinished(finished, end); });
    std::lock_guard lock(mutex_);
    reservation.places_ -= 1;
    active_[id] = run;
    if (reservation.live_) {
      reserved_live_ -= 1;
      run->Start();
    } else {
      reserved_ -= 1;
      queue_.push_back(run);
      StartQueued();
    }
    runs.push_back(std::move(run));
  }
  return runs;
}

void RunManager::StartQueued() {
  while (!stopping_ && !queue_.empty() &&
         batch_running_ < static_cast<std::size_t>(std::max(1, options_.workers))) {
    ++batch_running_;
    queue_.front()->Start();
    queue_.pop_front();
  }
}

std::shared_ptr<ActiveRun> RunManager::Find(std::int64_t id) const {
  std::lock_guard lock(mutex_);
  const auto it = active_.find(id);
  return it == active_.end() ? nullptr : it->second;
}

CancelOutcome RunManager::Cancel(std::int64_t id) {
  std::shared_ptr<ActiveRun> run;
  bool queued = false;
  {
    std::lock_guard lock(mutex_);
    const auto it = active_.find(id);
    if (it == active_.end()) return CancelOutcome::kNotActive;
    run = it->second;
    const auto place = std::find(queue_.begin(), queue_.end(), run);
    if (place != queue_.end()) {
      queue_.erase(place);
      queued = true;
    }
  }
  if (queued) {
    // Never started: stored as cancelled on its strand, then forgotten.
    run->CancelQueued();
    return CancelOutcome::kCancelled;
  }
  RunCommand stop;
  stop.kind = CommandKind::kStop;
  // Refused only when the run has ended meanwhile (409), or has a stop on its way already.
  const std::optional<Refusal> refusal = run->Submit(stop);
  if (refusal && refusal->http_status == 409) return CancelOutcome::kEnded;
  return CancelOutcome::kStopping;
}

void RunManager::OnFinished(ActiveRun& run, const RunEnd& end) {
  // From the run's final state: its last snapshot can be from before the last slice.
  std::ostringstream line;  // the server log, text or JSON lines (request_log.h)
  line << "run " << run.id() << " (" << storage::RunModeName(run.mode()) << ") "
       << storage::RunStatusName(end.status) << ": " << end.frames << " frames to t = " << end.t;
  log::Message(line.str());
  std::lock_guard lock(mutex_);
  const auto it = active_.find(run.id());
  if (it == active_.end()) return;
  const bool queued = std::find(queue_.begin(), queue_.end(), it->second) != queue_.end();
  if (queued) {
    std::erase(queue_, it->second);
  } else if (!run.live() && run.started()) {
    --batch_running_;
  }
  active_.erase(it);
  StartQueued();
  if (active_.empty()) ReturnFreedHeapOnceSettled();
  finished_cv_.notify_all();
}

void RunManager::ReturnFreedHeapOnceSettled() {
  // After the settling time, once the writer has also done what was queued by then (a run's
  // last frames sealed into a block after its end): what that work freed goes back too.
  auto timer = std::make_shared<boost::asio::steady_timer>(pool_.get_executor(), kHeapSettleTime);
  timer->async_wait([timer, &writer = writer_,
                     where = pool_.get_executor()](const boost::system::error_code& error) {
    if (error) return;
    writer.AfterQueued(where, [] {
      if (HeapInUse::held() == 0) ReturnFreedHeap();
    });
  });
}

std::size_t RunManager::queued() const {
  std::lock_guard lock(mutex_);
  return queue_.size();
}

std::size_t RunManager::running() const {
  std::lock_guard lock(mutex_);
  return CountRunning(false);
}

std::size_t RunManager::live_runs() const {
  std::lock_guard lock(mutex_);
  return CountRunning(true);
}

std::vector<std::shared_ptr<ActiveRun>> RunManager::LiveRuns() const {
  std::lock_guard lock(mutex_);
  std::vector<std::shared_ptr<ActiveRun>> out;
  for (const auto& [id, run] : active_) {
    if (run->live() && run->started() && !run->ending()) out.push_back(run);
  }
  return out;
}

std::size_t RunManager::CountRunning(bool live_only) const {
  return static_cast<std::size_t>(
      std::count_if(active_.begin(), active_.end(), [&](const auto& entry) {
        const ActiveRun& run = *entry.second;
        return run.started() && !run.ending() && (!live_only || run.live());
      }));
}

void RunManager::Shutdown(std::chrono::milliseconds wait) {
  {
    std::unique_lock lock(mutex_);
    if (joined_) return;
    joined_ = true;
    stopping_ = true;
    for (auto& [id, run] : active_) run->Interrupt();
    // Each run ends within a slice: the engine sees the stop flag inside a frame.
    finished_cv_.wait_for(lock, wait, [this] { return active_.empty(); });
    if (!active_.empty()) {
      log::Message(std::to_string(active_.size()) +
                   " run(s) did not end in time; they stay `running` until the next start");
    }
  }
  pool_.stop();
  pool_.join();
  writer_.Flush();
}

}  // namespace guk::runs
