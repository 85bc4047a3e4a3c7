#include "server/storage/writer.h"

#include <algorithm>
#include <iostream>
#include <map>
#include <set>
#include <span>
#include <stdexcept>
#include <utility>

namespace guk::storage {

namespace {

std::size_t EstimatedBytes(const std::vector<FrameRow>& frames) {
  std::size_t bytes = 0;
  for (const FrameRow& frame : frames) bytes += sizeof(FrameRow) + 8 * frame.values.size();
  return bytes;
}

constexpr std::size_t kCallBytes = 256;
// How often a run's end that found no room is tried again while nothing else frees any.
constexpr std::chrono::seconds kEndRetryInterval{1};
// Room under --max-db-bytes that still takes the writes a server makes all the time (a run's
// row, an end, a batch of frames of a few hundred robots): with at least this much left, a write
// refused for lack of room was refused for its own size.
constexpr std::int64_t kOrdinaryWriteBytes = std::int64_t{1} << 20;

// What a user may read of a storage failure: the library's words, never the SQL.
std::string StorageReason(const std::exception& e) {
  if (const auto* db = dynamic_cast<const DbError*>(&e)) {
    if (db->full()) return "the database is full (the disk, or its --max-db-bytes)";
    return "the database failed: " + db->reason();
  }
  return e.what();
}

bool IsStorageFault(const std::exception& e) {
  const auto* db = dynamic_cast<const DbError*>(&e);
  return db != nullptr && db->storage_fault();
}

}  // namespace

std::int64_t StoreWriter::FramesPerDeleteStep(std::int64_t robots) const {
  const auto frame_bytes = static_cast<std::size_t>(std::max<std::int64_t>(robots, 1)) * 8 *
                           static_cast<std::size_t>(kValuesPerRobot);
  return static_cast<std::int64_t>(
      std::clamp<std::size_t>(options_.delete_step_bytes / frame_bytes, 1, 65536));
}

StoreWriter::StoreWriter(const std::string& path, WriterOptions options)
    : options_(std::move(options)) {
  StoreOptions store_options = options_.store;
  store_options.read_only = false;
  store_ = std::make_unique<Store>(path, store_options);
  if (!options_.on_error) {
    options_.on_error = [](const std::string& message) {
      std::cerr << "guk: storage: " << message << '\n';
    };
  }
  options_.max_batch_frames = std::max<std::size_t>(options_.max_batch_frames, 1);
  options_.max_queued_jobs = std::max<std::size_t>(options_.max_queued_jobs, 1);
  if (options_.max_db_bytes > 0) store_->LimitBytes(options_.max_db_bytes);
  // Deletions a stopped server left half-done go on.
  for (const auto& [run_id, robots] : store_->DeletedRuns()) {
    QueueDeleteStep(run_id, FramesPerDeleteStep(robots));
  }
  thread_ = std::thread([this] { Loop(); });
}

StoreWriter::~StoreWriter() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  work_cv_.notify_all();
  space_cv_.notify_all();
  thread_.join();
}

// ---------------------------------------------------------------------------------------------
// Producers

void StoreWriter::AppendFrame(std::int64_t run_id, FrameRow frame) {
  std::vector<FrameRow> frames;
  frames.push_back(std::move(frame));
  AppendFrames(run_id, std::move(frames));
}

void StoreWriter::AppendFrames(std::int64_t run_id, std::vector<FrameRow> frames) {
  if (frames.empty()) return;
  const std::size_t bytes = EstimatedBytes(frames);
  Enqueue(Frames{run_id, std::move(frames)}, bytes, /*urgent=*/false);
}

void StoreWriter::UpdateRunStatus(std::int64_t run_id, RunStatus status) {
  Call call;
  call.apply = [run_id, status, at = UtcTimestamp()](Store& store) {
    if (!store.UpdateRunStatus(run_id, status, at)) throw RunNotFound(run_id);
  };
  call.describe = [run_id, status] {
    return "status '" + std::string(RunStatusName(status)) + "' of run " + std::to_string(run_id);
  };
  EnqueueCall(std::move(call), /*urgent=*/false);
}

void StoreWriter::FinishRun(std::int64_t run_id, RunStatus status,
                            std::optional<std::string> summary, std::optional<std::string> error) {
  if (!IsFinished(status)) {
    throw std::invalid_argument("FinishRun needs a finished status, got '" +
                                std::string(RunStatusName(status)) + "'");
  }
  Call call;
  call.apply = [this, run_id, status, summary = std::move(summary), error = std::move(error),
                at = UtcTimestamp()](Store& store) {
    // A run whose frames could not all be stored did not complete, whatever the engine says.
    if (auto fault = RunFault(run_id)) {
      if (!store.FinishRun(run_id, RunStatus::kFailed, std::nullopt, "storage: " + *fault, at)) {
        throw RunNotFound(run_id);
      }
      return;
    }
    if (!store.FinishRun(run_id, status, summary, error, at)) throw RunNotFound(run_id);
  };
  call.describe = [run_id] { return "the end of run " + std::to_string(run_id); };
  // No room for the end: kept, and stored as failed as soon as it fits.
  call.on_fault = [this, run_id, status, at = UtcTimestamp()](const std::string& reason) {
    unstored_ends_[run_id] =
        UnstoredEnd{"storage: the end of the run (" + std::string(RunStatusName(status)) +
                        ") could not be stored: " + reason,
                    at};
    Fault(run_id, "its end could not be stored: " + reason);
  };
  EnqueueCall(std::move(call), /*urgent=*/false);
  // Its last frames in a block of their own: a write apart, so that its failure (no room)
  // leaves the end stored and the frames readable as they are.
  Call seal;
  seal.apply = [run_id](Store& store) { store.SealFrames(run_id); };
  seal.describe = [run_id] { return "the last block of run " + std::to_string(run_id); };
  EnqueueCall(std::move(seal), /*urgent=*/false);
}

void StoreWriter::AddEvent(std::int64_t run_id, double t, std::string cmd, std::string params) {
  Call call;
  call.describe = [run_id, cmd] { return "event '" + cmd + "' of run " + std::to_string(run_id); };
  call.apply = [run_id, t, cmd = std::move(cmd), params = std::move(params),
                at = UtcTimestamp()](Store& store) { store.AddEvent(run_id, t, cmd, params, at); };
  EnqueueCall(std::move(call), /*urgent=*/false);
}

void StoreWriter::DeleteRun(std::int64_t run_id, const boost::asio::any_io_executor& where,
                            std::function<void(std::exception_ptr error, bool found)> done) {
  DeleteRun(run_id, [where, done = std::move(done)](std::exception_ptr error, bool found) {
    boost::asio::post(where, [done, error, found] { done(error, found); });
  });
}

void StoreWriter::DeleteRun(std::int64_t run_id,
                            std::function<void(std::exception_ptr error, bool found)> done) {
  auto found = std::make_shared<std::optional<std::int64_t>>();  // the run's robots
  Call call;
  call.describe = [run_id] { return "the deletion of run " + std::to_string(run_id); };
  call.apply = [run_id, found](Store& store) {
    found->reset();
    if (auto robots = store.RunRobots(run_id); robots && store.MarkRunDeleted(run_id)) {
      *found = robots;
    }
  };
  call.done = [this, run_id, done = std::move(done), found](std::exception_ptr error) {
    if (error) return done(error, false);
    // Committed: the run is hidden; its samples go step by step from here, or once the last
    // reader that holds them has let go.
    if (*found) {
      const std::int64_t frames_per_step = FramesPerDeleteStep(**found);
      if (!DeferWhileHeld(run_id, frames_per_step)) QueueDeleteStep(run_id, frames_per_step);
    }
    done(nullptr, found->has_value());
  };
  EnqueueCall(std::move(call), /*urgent=*/true);
}

std::shared_ptr<const void> StoreWriter::HoldSamples(std::int64_t run_id) {
  {
    std::lock_guard lock(mutex_);
    if (deleting_.contains(run_id)) return nullptr;
    ++sample_holds_[run_id];
  }
  // Only the deleter matters: it ends the hold.
  return std::shared_ptr<const void>(
      this, [run_id](StoreWriter* writer) { writer->ReleaseSamples(run_id); });
}

void StoreWriter::ReleaseSamples(std::int64_t run_id) {
  std::int64_t frames_per_step = 0;
  {
    std::lock_guard lock(mutex_);
    const auto hold = sample_holds_.find(run_id);
    if (hold == sample_holds_.end() || --hold->second > 0) return;
    sample_holds_.erase(hold);
    const auto deletion = held_deletions_.find(run_id);
    if (deletion == held_deletions_.end()) return;
    frames_per_step = deletion->second;
    held_deletions_.erase(deletion);
  }
  QueueDeleteStep(run_id, frames_per_step);
}

bool StoreWriter::DeferWhileHeld(std::int64_t run_id, std::int64_t frames_per_step) {
  std::lock_guard lock(mutex_);
  if (!sample_holds_.contains(run_id)) return false;
  held_deletions_[run_id] = frames_per_step;
  return true;
}

bool StoreWriter::DeleteUnlessHeld(Store& store, std::int64_t run_id) {
  const std::optional<std::int64_t> robots = store.RunRobots(run_id);
  if (!robots) return false;
  bool held = false;
  {
    // Decided under the lock that HoldSamples takes: a reader holds the samples now (and the
    // deletion waits for it) or holds none before this batch has committed.
    std::lock_guard lock(mutex_);
    held = sample_holds_.contains(run_id);
    if (held) {
      held_deletions_[run_id] = FramesPerDeleteStep(*robots);
    } else {
      deleting_.insert(run_id);
    }
  }
  return held ? store.MarkRunDeleted(run_id) : store.DeleteRun(run_id);
}

void StoreWriter::QueueDeleteStep(std::int64_t run_id, std::int64_t frames_per_step) {
  auto left = std::make_shared<std::int64_t>(0);
  Call call;
  call.describe = [run_id] { return "a step of deleting run " + std::to_string(run_id); };
  call.apply = [run_id, frames_per_step, left](Store& store) {
    *left = store.DeleteSamplesPiece(run_id, frames_per_step);
    if (*left == 0) store.PurgeRun(run_id);
  };
  call.done = [this, run_id, frames_per_step, left](std::exception_ptr error) {
    if (error) return;    // reported; the next start takes the deletion up again
    space_freed_ = true;  // an end waiting for room may fit now
    if (*left > 0) return QueueDeleteStep(run_id, frames_per_step);
    std::lock_guard lock(mutex_);
    health_ = Health{};  // space was freed: the next write may well succeed
  };
  // Behind everything queued, so other writes go between the steps; never waits for room, as
  // the writer thread queues it itself. A stopping writer leaves the rest to the next start.
  EnqueueCall(std::move(call), /*urgent=*/true, /*wait=*/false);
}

std::optional<std::string> StoreWriter::RunFault(std::int64_t run_id) const {
  std::lock_guard lock(mutex_);
  const auto it = run_faults_.find(run_id);
  if (it == run_faults_.end()) return std::nullopt;
  return it->second;
}

std::size_t StoreWriter::UnstoredEnds() const {
  std::lock_guard lock(mutex_);
  return unstored_count_;
}

StoreWriter::Health StoreWriter::health() const {
  std::lock_guard lock(mutex_);
  return health_;
}

void StoreWriter::Fault(std::int64_t run_id, const std::string& reason) {
  std::lock_guard lock(mutex_);
  run_faults_.emplace(run_id, reason);
}

void StoreWriter::EnqueueCall(Call call, bool urgent, bool wait) {
  Enqueue(std::move(call), kCallBytes, urgent, wait);
}

void StoreWriter::Enqueue(std::variant<Frames, Call> work, std::size_t bytes, bool urgent,
                          bool wait) {
  const std::size_t frames =
      std::holds_alternative<Frames>(work) ? std::get<Frames>(work).frames.size() : 0;
  std::unique_lock lock(mutex_);
  // Back-pressure: wait for room, but never refuse a job an empty queue could take.
  if (wait) {
    space_cv_.wait(lock, [&] {
      return stop_ || queue_.empty() ||
             (queued_bytes_ + bytes <= options_.max_queued_bytes &&
              queue_.size() < options_.max_queued_jobs);
    });
  }
  if (stop_ && !wait) return;  // the writer's own follow-up while stopping: left for later
  if (stop_) throw std::logic_error("StoreWriter: a write was queued after shutdown began");
  const bool was_empty = queue_.empty();
  queue_.push_back(
      Job{next_seq_++, std::chrono::steady_clock::now(), bytes, frames, urgent, std::move(work)});
  queued_bytes_ += bytes;
  queued_frames_ += frames;
  queued_urgent_ += urgent ? 1 : 0;
  if (was_empty || BatchReady()) work_cv_.notify_one();
}

void StoreWriter::Flush() {
  std::unique_lock lock(mutex_);
  const std::uint64_t target = next_seq_ - 1;
  if (written_seq_ >= target) return;
  flush_seq_ = std::max(flush_seq_, target);
  work_cv_.notify_one();
  done_cv_.wait(lock, [&] { return written_seq_ >= target; });
}

void StoreWriter::AfterQueued(const boost::asio::any_io_executor& where,
                              std::function<void()> then) {
  auto post = [where, then = std::move(then)] { boost::asio::post(where, then); };
  std::lock_guard lock(mutex_);
  const std::uint64_t target = next_seq_ - 1;
  if (written_seq_ >= target) return post();
  flush_seq_ = std::max(flush_seq_, target);  // the batch does not wait for its delay
  flush_waiters_.emplace_back(target, std::move(post));
  work_cv_.notify_one();
}

StoreWriter::Stats StoreWriter::stats() const {
  std::lock_guard lock(mutex_);
  return stats_;
}

// ---------------------------------------------------------------------------------------------
// The writer thread

bool StoreWriter::BatchReady() const {
  return stop_ || queued_urgent_ > 0 || flush_seq_ > written_seq_ ||
         queued_frames_ >= options_.max_batch_frames ||
         queued_bytes_ >= options_.max_queued_bytes / 2 ||
         queue_.size() >= options_.max_queued_jobs / 2 + 1;
}

void StoreWriter::Loop() {
  std::unique_lock lock(mutex_);
  for (;;) {
    const auto has_work = [&] { return stop_ || !queue_.empty(); };
    // Ends waiting for room are tried again now and then, even when nothing else is written.
    const bool waiting_ends = !unstored_ends_.empty();
    if (waiting_ends) {
      work_cv_.wait_for(lock, kEndRetryInterval, has_work);
    } else {
      work_cv_.wait(lock, has_work);
    }
    if (queue_.empty()) {
      if (waiting_ends || stop_) {
        lock.unlock();
        RetryUnstoredEnds(/*force=*/true);  // a last try when stopping
        lock.lock();
      }
      if (stop_ && queue_.empty()) return;  // stopping, and everything is written
      continue;
    }

    // Let a batch fill up, but no write waits longer than max_delay.
    const auto deadline = queue_.front().queued_at + options_.max_delay;
    work_cv_.wait_until(lock, deadline, [&] { return BatchReady(); });

    // Take up to max_batch_frames frames, and every other job queued between them.
    std::vector<Job> batch;
    std::size_t frames = 0;
    while (!queue_.empty()) {
      Job& next = queue_.front();
      if (!batch.empty() && next.frames > 0 && frames + next.frames > options_.max_batch_frames) {
        break;
      }
      frames += next.frames;
      queued_frames_ -= next.frames;
      queued_bytes_ -= next.bytes;
      queued_urgent_ -= next.urgent ? 1 : 0;
      batch.push_back(std::move(next));
      queue_.pop_front();
    }
    space_cv_.notify_all();
    const std::uint64_t last = batch.back().seq;

    lock.unlock();
    WriteBatch(batch);
    batch.clear();
    lock.lock();

    written_seq_ = last;
    deleting_.clear();  // committed (or failed): a run it deleted is gone for every reader
    done_cv_.notify_all();
    std::erase_if(flush_waiters_, [&](const auto& waiter) {
      if (waiter.first > written_seq_) return false;
      waiter.second();  // posts: nothing runs here
      return true;
    });
  }
}

void StoreWriter::WriteBatch(std::vector<Job>& batch) {
  Grouped grouped = GroupJobs(batch);
  const std::uint64_t transactions = WriteGroups(grouped.groups);
  PublishResults(grouped.groups, transactions, grouped.dropped);
}

StoreWriter::Grouped StoreWriter::GroupJobs(std::vector<Job>& batch) {
  std::map<std::int64_t, std::string> faults;
  {
    std::lock_guard lock(mutex_);
    faults = run_faults_;
  }
  Grouped grouped;
  std::vector<Group>& groups = grouped.groups;
  for (Job& job : batch) {
    if (auto* call = std::get_if<Call>(&job.work)) {
      groups.push_back(Group{0, {}, call, {Part{}}});
      continue;
    }
    auto& frames = std::get<Frames>(job.work);
    // After a failed write of its frames a run stores no more: what is stored stays a prefix.
    if (faults.contains(frames.run_id)) {
      grouped.dropped += frames.frames.size();
      continue;
    }
    if (groups.empty() || groups.back().call || groups.back().run_id != frames.run_id) {
      groups.push_back(Group{frames.run_id, {}, nullptr, {}});
    }
    Group& group = groups.back();
    group.parts.push_back(Part{group.frames.size(), frames.frames.size(), nullptr});
    group.frames.insert(group.frames.end(), std::make_move_iterator(frames.frames.begin()),
                        std::make_move_iterator(frames.frames.end()));
  }
  return grouped;
}

std::uint64_t StoreWriter::WriteGroups(std::vector<Group>& groups) {
  Db& db = store_->db();
  bool in_batch = false;
  // An I/O or disk-full error makes SQLite drop the whole batch transaction; then nothing more
  // may run outside it (it would commit on its own and be written twice by the retry below).
  auto check_batch = [&] {
    if (in_batch && !db.InTransaction()) throw std::runtime_error("batch transaction lost");
  };
  // Each write in a transaction of its own (a savepoint inside the batch), so a failure undoes
  // exactly that write.
  auto append = [&](Group& group, Part& part) {
    check_batch();
    try {
      Transaction transaction(db);
      store_->AppendFrames(group.run_id,
                           std::span<const FrameRow>(group.frames).subspan(part.begin, part.count));
      transaction.Commit();
      part.error = nullptr;
    } catch (...) {
      part.error = std::current_exception();
    }
  };
  auto apply = [&](Group& group) {
    if (group.call) {
      check_batch();
      try {
        Transaction transaction(db);
        group.call->apply(*store_);
        transaction.Commit();
        group.parts[0].error = nullptr;
      } catch (...) {
        group.parts[0].error = std::current_exception();
      }
      return;
    }
    Part whole{0, group.frames.size(), nullptr};
    append(group, whole);
    if (!whole.error || group.parts.size() == 1) {
      for (Part& part : group.parts) part.error = whole.error;
      return;
    }
    for (Part& part : group.parts) append(group, part);  // one bad job spares its neighbours
  };

  try {
    in_batch = true;
    Transaction transaction(db);
    for (Group& group : groups) apply(group);
    check_batch();
    transaction.Commit();
    return 1;
  } catch (...) {
    // BEGIN or COMMIT failed, so nothing of the batch is in the file: one write at a time.
    in_batch = false;
    for (Group& group : groups) apply(group);
    return groups.size();
  }
}

void StoreWriter::PublishResults(std::vector<Group>& groups, std::uint64_t transactions,
                                 std::uint64_t dropped) {
  std::uint64_t frames_written = 0;
  bool wrote = false;  // some write of the batch went in
  bool new_unstored_end = false;
  bool fault = false;  // a write failed on the file itself
  std::string fault_reason;
  for (Group& group : groups) {
    if (group.call && group.call->done) {
      if (group.parts[0].error) {
        try {
          std::rethrow_exception(group.parts[0].error);
        } catch (const std::exception& e) {
          // One write larger than the room the quota leaves is refused to its caller; the
          // database still takes ordinary writes.
          if (IsStorageFault(e) && !RoomForOrdinaryWrites()) {
            fault = true;
            fault_reason = StorageReason(e);
          }
        } catch (...) {
        }
      } else {
        wrote = true;
      }
      group.call->done(group.parts[0].error);
      continue;
    }
    for (const Part& part : group.parts) {
      if (!part.error) {
        frames_written += part.count;
        continue;
      }
      try {
        std::rethrow_exception(part.error);
      } catch (const RunNotFound&) {
        ++dropped;  // the run was deleted while its writes were queued
      } catch (const EventLimitReached&) {
        ++dropped;  // a run past its events cap: the first refusal is logged below
        if (event_capped_.insert(group.run_id).second) {
          Report(group.call->describe() + " not stored: the run has " +
                 std::to_string(options_.store.max_events_per_run) +
                 " events, the most a run keeps");
        }
      } catch (const std::exception& e) {
        const std::string what =
            group.call ? group.call->describe()
                       : "frames " + std::to_string(group.frames[part.begin].index) + ".." +
                             std::to_string(group.frames[part.begin + part.count - 1].index) +
                             " of run " + std::to_string(group.run_id);
        if (IsStorageFault(e)) {
          fault = true;
          fault_reason = "cannot write " + what + ": " + StorageReason(e);
          if (!group.call) Fault(group.run_id, fault_reason);
          if (group.call && group.call->on_fault) {
            group.call->on_fault(StorageReason(e));
            new_unstored_end = true;
          }
        }
        Report("cannot write " + what + ": " + e.what());
      } catch (...) {
        Report("cannot write: unknown error");
      }
    }
  }

  // Before the batch counts as written, so that a Flush() after a FinishRun sees its end.
  RetryUnstoredEnds(/*force=*/new_unstored_end);

  std::lock_guard lock(mutex_);
  stats_.frames_written += frames_written;
  stats_.transactions += transactions;
  stats_.dropped += dropped;
  if (fault) {
    health_ = Health{true, fault_reason};
  } else if (wrote || frames_written > 0) {
    health_ = Health{};  // writes go in again
  }
}

bool StoreWriter::RoomForOrdinaryWrites() {
  if (options_.max_db_bytes <= 0) return false;  // the disk itself is full
  try {
    return options_.max_db_bytes - store_->UsedBytes() >= kOrdinaryWriteBytes;
  } catch (const std::exception&) {
    return false;
  }
}

void StoreWriter::RetryUnstoredEnds(bool force) {
  if (unstored_ends_.empty()) return;
  const auto now = std::chrono::steady_clock::now();
  if (!force && !space_freed_ && now - last_end_retry_ < kEndRetryInterval) return;
  last_end_retry_ = now;
  space_freed_ = false;
  for (auto it = unstored_ends_.begin(); it != unstored_ends_.end();) {
    // Named, not a structured binding: clang 14 cannot capture a binding in the lambda.
    const std::int64_t run_id = it->first;
    const auto& end = it->second;
    // The smallest write that ends the run: no summary (it may be what did not fit).
    const auto store_end = [&] {
      Transaction transaction(store_->db());
      store_->FinishRun(run_id, RunStatus::kFailed, std::nullopt, end.error, end.at);
      transaction.Commit();
    };
    try {
      try {
        store_end();
      } catch (const DbError& e) {
        // Past our own quota (not the disk's), a run's end may take the room of its row: a
        // bounded write, better than a run that stays `running`.
        if (!e.full() || options_.max_db_bytes <= 0) throw;
        store_->LimitBytes(0);
        try {
          store_end();
        } catch (...) {
          store_->LimitBytes(options_.max_db_bytes);
          throw;
        }
        store_->LimitBytes(options_.max_db_bytes);
      }
      it = unstored_ends_.erase(it);  // stored (or the run was deleted meanwhile)
    } catch (const std::exception& e) {
      if (IsStorageFault(e)) {
        ++it;  // still no room: later
        continue;
      }
      Report("cannot store the end of run " + std::to_string(run_id) + ": " + e.what());
      it = unstored_ends_.erase(it);
    }
  }
  std::lock_guard lock(mutex_);
  unstored_count_ = unstored_ends_.size();
}

void StoreWriter::Report(const std::string& message) {
  {
    std::lock_guard lock(mutex_);
    ++stats_.errors;
    stats_.last_error = message;
  }
  try {
    options_.on_error(message);
  } catch (...) {
    // The writer thread must outlive a failing error handler.
  }
}

}  // namespace guk::storage
