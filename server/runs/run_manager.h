#pragma once

// The run manager of DESIGN §4: the worker pool every run's tasks share, the registry of runs
// that have not finished, a queue with a limit for batch runs waiting for a place, a limit on
// live runs, and cancellation. A batch run takes one of `workers` places while it computes
// (its tasks yield after each slice); a live run takes none: it costs a task per frame, and
// nothing while paused. Every database write goes through the StoreWriter.

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <exception>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <variant>
#include <vector>

#include <boost/asio/thread_pool.hpp>
#include <nlohmann/json.hpp>

#include "engine/scenario_config.h"
#include "server/runs/active_run.h"
#include "server/storage/writer.h"

namespace guk::runs {

struct ManagerOptions {
  int workers = 2;
  std::size_t max_queued = 64;
  std::size_t max_live_runs = 1000;
  RunOptions run;
};

struct RunSpec {
  storage::NewRun row;  // status is set to queued
  Scenario scenario;
  nlohmann::json document;
  double speed = 1;                        // live runs: × real time
  std::vector<ScheduledCommand> schedule;  // a replay's events, by t
};

class RunManager;

// Places held for runs about to be created (a sweep takes all of its places at once): queue
// places for batch runs, live places for live ones.
class Reservation {
 public:
  Reservation(RunManager* manager, std::size_t places, bool live)
      : manager_(manager), places_(places), live_(live) {}
  Reservation(Reservation&& other) noexcept
      : manager_(std::exchange(other.manager_, nullptr)),
        places_(other.places_),
        live_(other.live_) {}
  Reservation(const Reservation&) = delete;
  Reservation& operator=(const Reservation&) = delete;
  Reservation& operator=(Reservation&&) = delete;
  ~Reservation();

 private:
  friend class RunManager;
  RunManager* manager_;
  std::size_t places_;
  bool live_;
};

// kNotActive: finished and forgotten, or unknown; kStopping: asked to stop; kEnded: it ended on
// its own before the stop, and the manager has not forgotten it yet (its end may or may not be
// stored: the store tells).
enum class CancelOutcome { kNotActive, kCancelled, kStopping, kEnded };
enum class ReserveRefusal { kQueueFull, kTooManyLiveRuns };

class RunManager {
 public:
  RunManager(ManagerOptions options, storage::StoreWriter& writer);
  ~RunManager();
  RunManager(const RunManager&) = delete;
  RunManager& operator=(const RunManager&) = delete;

  // Places for `places` new batch runs, or nullopt when the queue is full.
  std::optional<Reservation> Reserve(std::size_t places);
  // A place for one run of that mode, or why not.
  std::variant<Reservation, ReserveRefusal> ReserveFor(storage::RunMode mode);
  // Creates the rows (queued) of `specs` in one write of the writer, then starts or queues each
  // run on a place of `reservation` (one each) and calls created(nullptr, runs), in the order of
  // `specs`; or created(error, {}) when the rows could not be written. `created` is posted to
  // `where`, and nothing waits for the write meanwhile.
  using Created =
      std::function<void(std::exception_ptr error, std::vector<std::shared_ptr<ActiveRun>> runs)>;
  void Submit(Reservation reservation, std::vector<RunSpec> specs,
              const boost::asio::any_io_executor& where, Created created);

  // The run while it is queued, running or paused (and until its end is stored).
  std::shared_ptr<ActiveRun> Find(std::int64_t id) const;
  // A queued run is taken out of the queue and stored as cancelled; a running one is asked to
  // stop and ends cancelled within a slice.
  CancelOutcome Cancel(std::int64_t id);

  std::size_t queued() const;
  std::size_t running() const;
  std::size_t live_runs() const;
  // The live runs that have started and whose end is not decided, by id (the Foxglove
  // WebSocket advertises a channel set for each).
  std::vector<std::shared_ptr<ActiveRun>> LiveRuns() const;
  const ManagerOptions& options() const { return options_; }

  // Stops accepting runs; queued and running runs end `interrupted`; waits for them (at most
  // `wait`), then joins the pool.
  void Shutdown(std::chrono::milliseconds wait = std::chrono::seconds(3));

 private:
  friend class Reservation;
  void Release(std::size_t places, bool live);
  // Submit's second half, once the rows exist: the runs on their reserved places.
  std::vector<std::shared_ptr<ActiveRun>> Register(Reservation& reservation,
                                                   std::vector<RunSpec>& specs,
                                                   const std::vector<std::int64_t>& ids);
  void OnFinished(ActiveRun& run, const RunEnd& end);
  // The last run's HeapInUse gives its freed heap back as it ends (server/process/heap_policy.h);
  // what the threads that served it let go of a moment later (a reader's last snapshot of it,
  // the writer's last batch of its frames) would stay with the process. With no run left, the
  // freed heap is given back once more after kHeapSettleTime and what the writer had queued by
  // then, unless a run has started since.
  void ReturnFreedHeapOnceSettled();
  static constexpr std::chrono::milliseconds kHeapSettleTime{2000};
  void StartQueued();  // with mutex_ held
  // Started runs whose end is not decided yet (with mutex_ held); `live` alone, if asked. A run
  // being finished stays in active_ until its end is stored, but a client that has seen that
  // end must not count it.
  std::size_t CountRunning(bool live_only) const;

  ManagerOptions options_;
  storage::StoreWriter& writer_;
  boost::asio::thread_pool pool_;

  mutable std::mutex mutex_;
  std::condition_variable finished_cv_;
  std::deque<std::shared_ptr<ActiveRun>> queue_;  // batch runs waiting for a place
  std::map<std::int64_t, std::shared_ptr<ActiveRun>> active_;
  std::size_t reserved_ = 0;       // queue places held by reservations
  std::size_t reserved_live_ = 0;  // live places held by reservations
  std::size_t batch_running_ = 0;  // pool places taken, until a run is forgotten
  bool stopping_ = false;
  bool joined_ = false;
};

}  // namespace guk::runs
