#pragma once

// The one writer of DESIGN §4: a thread that owns its own connection and applies queued writes
// in order, batching them into transactions (up to max_batch_frames frames, or whatever is
// queued once the oldest job has waited max_delay). Producers (simulation threads, the run
// manager) never wait for the disk, only for room in a bounded queue. Readers open their own
// Store on the same file and see a write once its batch has committed.
//
// One way to wait for a write (Asio's model): Submit and DeleteRun take a completion handler,
// posted to the caller's executor once the write's batch has committed; nothing in the server
// waits for the writer on a worker or I/O thread. A thread of its own (the CLI's start, the Slurm
// watcher, tests) runs an executor of its own for the handler (write_and_wait.h); Flush() is
// for the shutdown.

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
#include <set>
#include <string>
#include <thread>
#include <type_traits>
#include <variant>
#include <vector>

#include <boost/asio/any_io_executor.hpp>
#include <boost/asio/post.hpp>

#include "server/storage/store.h"

namespace guk::storage {

struct WriterOptions {
  StoreOptions store;                       // read_only is ignored
  std::size_t max_batch_frames = 512;       // frames per transaction at most
  std::chrono::milliseconds max_delay{50};  // how long a queued write may wait for a batch
  // Producers block while the queue holds this many bytes of frames (or max_queued_jobs
  // jobs); a single larger job is still accepted into an empty queue.
  std::size_t max_queued_bytes = std::size_t{64} << 20;
  std::size_t max_queued_jobs = 4096;
  // --max-db-bytes: the file may not grow past this (Store::LimitBytes); 0: no limit.
  std::int64_t max_db_bytes = 0;
  // A run's samples are deleted in steps of about this many bytes of frames, each a write job
  // of its own, so that deleting a large run holds the writer for one step at a time.
  std::size_t delete_step_bytes = std::size_t{8} << 20;
  // Called on the writer thread for a queued write that failed (not for Submit(), whose
  // completion handler gets the error, nor for writes to a run deleted meanwhile, which are
  // dropped).
  // Default: a line on stderr.
  std::function<void(const std::string& message)> on_error;
};

class StoreWriter {
 public:
  // Opens the file (creating and migrating it) on the calling thread, so a bad path throws
  // here; from then on only the writer thread uses the connection.
  explicit StoreWriter(const std::string& path, WriterOptions options = {});
  // Writes everything queued, then stops the thread.
  ~StoreWriter();
  StoreWriter(const StoreWriter&) = delete;
  StoreWriter& operator=(const StoreWriter&) = delete;

  // Queued writes, applied in the order they were queued (across all producers).
  void AppendFrame(std::int64_t run_id, FrameRow frame);
  void AppendFrames(std::int64_t run_id, std::vector<FrameRow> frames);
  void UpdateRunStatus(std::int64_t run_id, RunStatus status);  // at = when queued
  // Throws std::invalid_argument at once for a status that is not finished.
  void FinishRun(std::int64_t run_id, RunStatus status, std::optional<std::string> summary,
                 std::optional<std::string> error);
  void AddEvent(std::int64_t run_id, double t, std::string cmd, std::string params);

  // Hides the run from every read at once, then deletes its samples in steps queued one after
  // the other behind other writes, then its row; `done(error, found)` is posted to `where` once
  // the run is hidden (found: whether there was such a run). A server stopped half-way
  // finishes the deletion when it starts again.
  void DeleteRun(std::int64_t run_id, const boost::asio::any_io_executor& where,
                 std::function<void(std::exception_ptr error, bool found)> done);

  // A reader's hold on a run's samples (a samples answer being sent piece by piece): while one
  // is held, a deletion of the run (DeleteRun, DeleteUnlessHeld) hides the run at once but
  // deletes its samples only after the last hold has ended, so the answer is sent whole. The
  // hold ends when the returned object is destroyed, which must happen before the writer is.
  // nullptr when a write being committed deletes the run (the reader answers as if it were
  // gone, which it is a moment later).
  std::shared_ptr<const void> HoldSamples(std::int64_t run_id);
  // For a job on the writer thread (Submit): deletes the run within the job, as
  // Store::DeleteRun does, unless a reader holds its samples; then it is hidden within the job
  // and its samples go step by step once the last hold has ended. False when there is no such
  // run.
  bool DeleteUnlessHeld(Store& store, std::int64_t run_id);

  // What went wrong with storing a run's frames: once one write of a run's
  // frames has failed, its later frames are not written (the stored ones stay a prefix of the
  // run), its FinishRun is stored as `failed` with this reason, and the run should stop.
  std::optional<std::string> RunFault(std::int64_t run_id) const;

  // Runs whose end could not be stored for a storage fault, waiting to be
  // stored as `failed` with the reason: tried at once in the smallest form (no summary), then
  // after a deletion freed room, about once a second, and a last time when the writer stops.
  // What is still waiting then is `interrupted` at the next start (Store::MarkInterrupted).
  std::size_t UnstoredEnds() const;

  // Whether the database takes writes. degraded after a write failed on the file itself (full,
  // I/O error, read-only), until a later write succeeds again.
  struct Health {
    bool degraded = false;
    std::string reason;  // what failed, for /api/health
  };
  Health health() const;

  // Runs fn(store) on the writer thread, in queue order, and posts the completion handler to
  // `where` once the batch has committed (or the write has failed): a reader that opens in the
  // handler sees the write. done(error, result), or done(error) when fn returns nothing; on an
  // error the result is value-initialised. The handler never runs on the writer thread.
  // Submitted jobs skip the batching delay.
  //   writer.Submit([row](Store& s) { return s.CreateRun(row); }, strand,
  //                 [](std::exception_ptr error, std::int64_t id) { … });
  template <class F, class Handler>
  void Submit(F fn, const boost::asio::any_io_executor& where, Handler done);

  // Waits until every write queued before the call has been committed (or has failed).
  void Flush();
  // The same without waiting: `then` is posted to `where` once every write queued before the
  // call has been committed (or has failed). Queues no write of its own.
  void AfterQueued(const boost::asio::any_io_executor& where, std::function<void()> then);

  struct Stats {
    std::uint64_t frames_written = 0;
    std::uint64_t transactions = 0;
    std::uint64_t dropped = 0;  // writes for runs that no longer exist
    std::uint64_t errors = 0;   // failed writes, each reported to on_error
    std::string last_error;
  };
  Stats stats() const;

 private:
  struct Frames {
    std::int64_t run_id;
    std::vector<FrameRow> frames;
  };
  struct Call {
    std::function<void(Store&)> apply;                 // may throw; may run twice
    std::function<void(std::exception_ptr)> done;      // Submit(): publishes the result
    std::function<std::string()> describe;             // for error messages
    std::function<void(const std::string&)> on_fault;  // it failed for a storage fault: why
  };
  // A run's end waiting for room: stored as failed with this error, finished at `at`.
  struct UnstoredEnd {
    std::string error;
    std::string at;
  };
  struct Job {
    std::uint64_t seq = 0;
    std::chrono::steady_clock::time_point queued_at;
    std::size_t bytes = 0;   // counted against max_queued_bytes
    std::size_t frames = 0;  // counted against max_batch_frames
    bool urgent = false;     // a submitted call: somebody waits for its handler
    std::variant<Frames, Call> work;
  };

  // wait: block for room (producers); the writer thread itself queues its follow-ups without.
  void Enqueue(std::variant<Frames, Call> work, std::size_t bytes, bool urgent, bool wait = true);
  void EnqueueCall(Call call, bool urgent, bool wait = true);
  // Submit's queueing: fn on the writer thread, then done(error[, value]) on the writer thread
  // once the batch has committed (value empty on an error).
  template <class F, class Done>
  void SubmitThen(F fn, Done done);
  // DeleteRun with `done` called on the writer thread once the run is hidden.
  void DeleteRun(std::int64_t run_id,
                 std::function<void(std::exception_ptr error, bool found)> done);
  // The next step of deleting a hidden run, queued by the writer thread.
  void QueueDeleteStep(std::int64_t run_id, std::int64_t frames_per_step);
  void Fault(std::int64_t run_id, const std::string& reason);
  std::int64_t FramesPerDeleteStep(std::int64_t robots) const;
  // Whether the run's samples are held; if so, their deletion is queued when the last hold
  // ends, in steps of frames_per_step.
  bool DeferWhileHeld(std::int64_t run_id, std::int64_t frames_per_step);
  void ReleaseSamples(std::int64_t run_id);
  bool BatchReady() const;  // with mutex_ held
  void Loop();
  // A batch written in three steps: its jobs grouped, the groups written in one transaction,
  // and the results published once it has committed.
  void WriteBatch(std::vector<Job>& batch);
  // Consecutive frames of one run become one group (one AppendFrames: one check of the run, one
  // UPDATE); each queued job stays a part of its group, so a bad one can be retried alone. A
  // call is a group of its own.
  struct Part {
    std::size_t begin = 0;  // in the group's frames
    std::size_t count = 0;
    std::exception_ptr error;
  };
  struct Group {
    std::int64_t run_id = 0;
    std::vector<FrameRow> frames;
    Call* call = nullptr;  // the batch's job
    std::vector<Part> parts;
  };
  struct Grouped {
    std::vector<Group> groups;
    std::uint64_t dropped = 0;  // frames of runs that store no more (RunFault)
  };
  Grouped GroupJobs(std::vector<Job>& batch);
  // Every group in one transaction, each write in a savepoint of its own; when the batch cannot
  // begin or commit, every write on its own. Leaves each part's error; returns the transactions.
  std::uint64_t WriteGroups(std::vector<Group>& groups);
  // After the commit, so that a reader opened in a completion handler sees its write: the
  // handlers, the faults and reports, the stats and the health.
  void PublishResults(std::vector<Group>& groups, std::uint64_t transactions,
                      std::uint64_t dropped);
  void Report(const std::string& message);
  // Tries to store the ends waiting for room; unless forced, only after a deletion freed room
  // or kEndRetryInterval after the last try. Writer thread, outside a batch.
  void RetryUnstoredEnds(bool force);
  // Whether the quota leaves room for ordinary writes after one was refused. Writer thread.
  bool RoomForOrdinaryWrites();

  WriterOptions options_;
  std::unique_ptr<Store> store_;  // used by the writer thread only

  mutable std::mutex mutex_;
  std::condition_variable work_cv_;   // the writer waits for jobs
  std::condition_variable space_cv_;  // producers wait for room
  std::condition_variable done_cv_;   // Flush() waits for written_seq_
  std::deque<Job> queue_;
  std::size_t queued_bytes_ = 0;
  std::size_t queued_frames_ = 0;
  std::size_t queued_urgent_ = 0;
  std::uint64_t next_seq_ = 1;
  std::uint64_t written_seq_ = 0;  // every job with seq <= this is done
  std::uint64_t flush_seq_ = 0;    // a Flush() waits for this seq
  // AfterQueued's: each posted once written_seq_ reaches its seq.
  std::vector<std::pair<std::uint64_t, std::function<void()>>> flush_waiters_;
  bool stop_ = false;
  Stats stats_;
  std::map<std::int64_t, std::string> run_faults_;
  Health health_;
  std::set<std::int64_t> event_capped_;                  // writer thread only
  std::map<std::int64_t, int> sample_holds_;             // run → holds (HoldSamples)
  std::map<std::int64_t, std::int64_t> held_deletions_;  // run → frames per step, once unheld
  std::set<std::int64_t> deleting_;  // runs the batch being written deletes: no new hold
  std::size_t unstored_count_ = 0;   // unstored_ends_.size(), for other threads
  // Writer thread only:
  std::map<std::int64_t, UnstoredEnd> unstored_ends_;
  std::chrono::steady_clock::time_point last_end_retry_{};
  bool space_freed_ = false;  // a deletion step committed since the last retry

  std::thread thread_;  // last: starts after everything above exists
};

namespace detail {
// A submitted call's result between the write and its completion.
template <class R>
struct CallResult {
  std::optional<R> value;
};
template <>
struct CallResult<void> {};
}  // namespace detail

template <class F, class Done>
void StoreWriter::SubmitThen(F fn, Done done) {
  using R = std::invoke_result_t<F&, Store&>;
  auto result = std::make_shared<detail::CallResult<R>>();
  auto shared_fn = std::make_shared<F>(std::move(fn));  // std::function needs a copyable target
  auto shared_done = std::make_shared<Done>(std::move(done));
  Call call;
  call.apply = [result, shared_fn](Store& store) {
    if constexpr (std::is_void_v<R>) {
      (*shared_fn)(store);
    } else {
      result->value.emplace((*shared_fn)(store));
    }
  };
  call.done = [result, shared_done](std::exception_ptr error) {
    if constexpr (std::is_void_v<R>) {
      (*shared_done)(error);
    } else {
      (*shared_done)(error, error ? std::optional<R>() : std::move(result->value));
    }
  };
  call.describe = [] { return std::string("a submitted write"); };
  EnqueueCall(std::move(call), /*urgent=*/true);
}

template <class F, class Handler>
void StoreWriter::Submit(F fn, const boost::asio::any_io_executor& where, Handler done) {
  using R = std::invoke_result_t<F&, Store&>;
  auto shared_done = std::make_shared<Handler>(std::move(done));
  if constexpr (std::is_void_v<R>) {
    SubmitThen(std::move(fn), [where, shared_done](std::exception_ptr error) {
      boost::asio::post(where, [shared_done, error] { (*shared_done)(error); });
    });
  } else {
    SubmitThen(std::move(fn),
               [where, shared_done](std::exception_ptr error, std::optional<R> value) {
                 auto shared_value = std::make_shared<std::optional<R>>(std::move(value));
                 boost::asio::post(where, [shared_done, error, shared_value] {
                   (*shared_done)(error, *shared_value ? std::move(**shared_value) : R{});
                 });
               });
  }
}

}  // namespace guk::storage
