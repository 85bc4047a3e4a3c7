#pragma once

// The slurm executor (`guk serve --slurm-spool DIR`): a sweep becomes DIR/ID (slurm_spool.h)
// and one job array; a watcher thread polls squeue and the spool, imports each finished point
// into SQLite through the StoreWriter (point_import.h), records points that ended without a
// summary as failed, and cancels with scancel. Its job ids and point ends are in SQLite
// (slurm_tables.h), so a restarted server picks every sweep up where it stands. The watcher
// waits for its writes on its own thread (write_and_wait.h); the API's Submit does not wait.

#include <condition_variable>
#include <cstdint>
#include <exception>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <boost/asio/any_io_executor.hpp>
#include <nlohmann/json.hpp>

#include "engine/scenario/sweep.h"
#include "server/storage/writer.h"
#include "server/sweeps/slurm_spool.h"

namespace guk::sweeps {

struct PointState {
  std::string state = "pending";  // pending, running, done, failed, cancelled
  std::optional<std::int64_t> run_id;
  std::string error;
};

struct SlurmSweepStatus {
  std::int64_t sweep_id = 0;
  std::string job_id;
  std::string spool;
  std::string state;  // running, finished, cancelled
  std::vector<PointState> points;
};

class SlurmExecutor {
 public:
  // Loads the Slurm sweeps the database knows and starts watching those still running.
  SlurmExecutor(SlurmSettings settings, storage::StoreWriter& writer,
                std::chrono::milliseconds poll_interval = std::chrono::milliseconds(500));
  ~SlurmExecutor();
  SlurmExecutor(const SlurmExecutor&) = delete;
  SlurmExecutor& operator=(const SlurmExecutor&) = delete;

  const SlurmSettings& settings() const { return settings_; }

  // Writes DIR/ID and submits the array (sbatch, a blocking call: on the blocking pool), then
  // stores the job id: done(error, job_id) is posted to `where` once it is stored, and the sweep
  // is watched from then on. Throws std::runtime_error with sbatch's message when Slurm
  // refused the array.
  void Submit(std::int64_t sweep_id, const nlohmann::json& expanded_sweep, std::size_t points,
              const boost::asio::any_io_executor& where,
              std::function<void(std::exception_ptr error, std::string job_id)> done);
  std::optional<SlurmSweepStatus> Status(std::int64_t sweep_id) const;
  // scancel; the points not finished end cancelled. False with error when scancel failed or
  // the sweep is not a running Slurm sweep.
  bool Cancel(std::int64_t sweep_id, std::string& error);

 private:
  struct Watched {
    SlurmSweepStatus status;
    std::optional<SweepPlan> plan;  // of DIR/ID/sweep.json, for the points' documents
    std::vector<int> missing;       // polls a point was neither queued nor finished
    bool cancelling = false;
  };
  void Loop();
  void PollOnce();
  void PollSweep(std::int64_t sweep_id);
  void Resolve(std::int64_t sweep_id, std::size_t point, PointState state);

  SlurmSettings settings_;
  storage::StoreWriter& writer_;
  std::chrono::milliseconds poll_interval_;

  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::map<std::int64_t, std::shared_ptr<Watched>> sweeps_;
  bool stop_ = false;
  std::thread thread_;  // last: starts after everything above exists
};

}  // namespace guk::sweeps
