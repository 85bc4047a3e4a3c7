#include "server/samples_csv_writer.h"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <utility>

#include "engine/scenario/samples_csv.h"

namespace guk::cli {

namespace {

// A batch holds this many rows (frames × robots), at most kMaxFrames frames and at least one: large
// enough that handing over costs little (two dozen times for Fig. 3), small enough that the last
// batch, which the run waits for, is formatted in a fraction of a millisecond (Fig. 3's process:
// 34.6 ms at 2048 rows, 34.0 at 1024, 34.8 at 512), and that two batches of a 10⁵-robot run
// stay a frame or two.
constexpr std::size_t kBatchRows = 1024;
constexpr std::size_t kMaxFrames = 512;
// A row's bytes, generously (Fig. 3's are 250 at most: 14 numbers of up to 17 digits).
constexpr std::size_t kRowBytes = 320;

}  // namespace

void RemoveEarlierRunsFile(const std::filesystem::path& path) {
  std::error_code ignored;
  if (std::filesystem::symlink_status(path, ignored).type() ==
      std::filesystem::file_type::regular) {
    std::filesystem::remove(path, ignored);
  }
}

SamplesCsvWriter::SamplesCsvWriter(const std::filesystem::path& path, std::size_t robots,
                                   bool torque_limit, std::string constraint_columns)
    : path_(path),
      robots_(robots),
      batch_frames_(
          std::clamp<std::size_t>(kBatchRows / std::max<std::size_t>(robots, 1), 1, kMaxFrames)),
      torque_limit_(torque_limit),
      constraint_columns_(std::move(constraint_columns)),
      // Two columns per constraint, none of whose names has a comma.
      constraints_(static_cast<std::size_t>(
                       std::count(constraint_columns_.begin(), constraint_columns_.end(), ',')) /
                   2) {
  thread_ = std::thread([this] { Write(); });
}

SamplesCsvWriter::~SamplesCsvWriter() {
  if (!thread_.joinable()) return;
  try {
    Finish();
  } catch (const std::exception&) {
    // A destructor cannot report it; Finish() called by the owner does.
  }
}

void SamplesCsvWriter::Add(const Frame& frame) {
  if (filling_.frames.empty()) filling_.frames.emplace_back();  // the first frame's batch
  filling_.frames[filling_.count++] = frame;  // a copy into a sized slot: no allocation
  if (filling_.count == filling_.frames.size()) HandOver();
}

void SamplesCsvWriter::HandOver() {
  std::unique_lock lock(mutex_);
  changed_.wait(lock, [this] { return !pending_; });
  std::swap(filling_, handed_);
  filling_.count = 0;
  pending_ = true;
  changed_.notify_all();
}

void SamplesCsvWriter::Finish() {
  if (!thread_.joinable()) return;
  if (filling_.count > 0) HandOver();
  {
    std::lock_guard lock(mutex_);
    finished_ = true;
    changed_.notify_all();
  }
  thread_.join();
  errno = 0;
  out_.close();
  if (failure_.empty() && !out_) failure_ = errno != 0 ? std::strerror(errno) : "write failed";
  if (!failure_.empty()) {
    throw std::runtime_error("cannot write " + path_.string() + ": " + failure_);
  }
}

void SamplesCsvWriter::Size(Batch& batch) const {
  batch.frames.resize(batch_frames_);
  for (Frame& frame : batch.frames) {
    frame.robots.resize(robots_);
    frame.constraints.resize(constraints_);
  }
}

void SamplesCsvWriter::Write() {
  Size(handed_);  // pending_ until then: the first hand-over waits for it
  {
    std::lock_guard lock(mutex_);
    pending_ = false;
    changed_.notify_all();
  }
  // The samples of an earlier run into the same folder are removed, here and not by the
  // caller: freeing Fig. 3's 5.5 MB takes milliseconds that the simulation need not wait for,
  // and a file written anew is closed at once, where ext4 flushes one that was truncated and
  // rewritten (auto_da_alloc) before close returns.
  RemoveEarlierRunsFile(path_);
  out_.open(path_, std::ios::binary);
  if (!out_) failure_ = std::strerror(errno);
  out_ << kSamplesCsvHeader;
  if (torque_limit_) out_ << kTorqueLimitCsvColumns;
  out_ << constraint_columns_ << '\n';
  // Room for a whole batch at once: grown by doubling instead, each step would map fresh pages
  // and unmap the old ones, and every unmapping interrupts the simulation's core as well (the
  // TLB shootdown of a process's threads), 10 % of Fig. 3's run time.
  std::string rows;
  rows.reserve(kBatchRows * kRowBytes);
  for (;;) {
    {
      std::unique_lock lock(mutex_);
      changed_.wait(lock, [this] { return pending_ || finished_; });
      if (!pending_) return;  // finished, and every batch written
    }
    // handed_ is the writer's until pending_ is cleared below.
    rows.clear();
    for (std::size_t k = 0; k < handed_.count; ++k)
      AppendFrameRows(handed_.frames[k], rows, torque_limit_, !constraint_columns_.empty());
    errno = 0;
    if (failure_.empty()) {
      out_ << rows;
      out_.flush();  // so that a full disk is seen here, with its errno
      if (!out_) failure_ = errno != 0 ? std::strerror(errno) : "write failed";
    }
    if (handed_.frames.size() < batch_frames_) Size(handed_);  // the first frame's batch
    std::lock_guard lock(mutex_);
    pending_ = false;
    changed_.notify_all();
  }
}

}  // namespace guk::cli
