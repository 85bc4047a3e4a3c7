#pragma once

// The run manager of DESIGN §4: a bounded pool of worker threads, a queue with a limit, the
// registry of runs that have not finished yet, and cancellation. Simulations run only on the
// workers; every database write goes through the StoreWriter.

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/scenario.h"
#include "server/runs/active_run.h"
#include "server/storage/writer.h"

namespace guk::runs {

struct ManagerOptions {
  int workers = 2;
  std::size_t max_queued = 64;
  std::size_t batch_frames = 256;  // frames per hand-over to the writer in a batch run
};

struct RunSpec {
  storage::NewRun row;  // status is set to queued
  Scenario scenario;
  nlohmann::json document;
  double speed = 1;                        // live runs: × real time
  std::vector<ScheduledCommand> schedule;  // a replay's `set` events, by t
};

class RunManager;

// Queue places held for runs about to be created (a sweep takes all of its places at once).
class Reservation {
 public:
  Reservation(RunManager* manager, std::size_t places) : manager_(manager), places_(places) {}
  Reservation(Reservation&& other) noexcept
      : manager_(std::exchange(other.manager_, nullptr)), places_(other.places_) {}
  Reservation(const Reservation&) = delete;
  Reservation& operator=(const Reservation&) = delete;
  Reservation& operator=(Reservation&&) = delete;
  ~Reservation();

 private:
  friend class RunManager;
  RunManager* manager_;
  std::size_t places_;
};

enum class CancelOutcome { kNotActive, kCancelled, kStopping };

class RunManager {
 public:
  RunManager(ManagerOptions options, storage::StoreWriter& writer);
  ~RunManager();
  RunManager(const RunManager&) = delete;
  RunManager& operator=(const RunManager&) = delete;

  // Places in the queue for `places` new runs, or nullopt when the queue is full.
  std::optional<Reservation> Reserve(std::size_t places);
  // Creates the run row (queued) and queues the run on one reserved place. Returns the run.
  std::shared_ptr<ActiveRun> Submit(Reservation& reservation, RunSpec spec);

  // The run while it is queued, running or paused (and until its end is stored).
  std::shared_ptr<ActiveRun> Find(std::int64_t id) const;
  // A queued run is taken out of the queue and stored as cancelled; a running one is asked to
  // stop and ends cancelled at its next frame.
  CancelOutcome Cancel(std::int64_t id);

  std::size_t queued() const;
  std::size_t running() const;
  const ManagerOptions& options() const { return options_; }

  // Stops accepting runs; queued and running runs end `interrupted`; joins the workers.
  void Shutdown();

 private:
  friend class Reservation;
  void Release(std::size_t places);
  void WorkerLoop();
  void Execute(const std::shared_ptr<ActiveRun>& run);
  void Forget(std::int64_t id);

  ManagerOptions options_;
  storage::StoreWriter& writer_;

  mutable std::mutex mutex_;
  std::condition_variable work_cv_;
  std::deque<std::shared_ptr<ActiveRun>> queue_;
  std::map<std::int64_t, std::shared_ptr<ActiveRun>> active_;
  std::size_t reserved_ = 0;
  std::size_t running_ = 0;
  bool stopping_ = false;
  std::vector<std::thread> workers_;
};

}  // namespace guk::runs
