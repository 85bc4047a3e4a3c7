#include "server/samples_csv_writer.h"

#include <cerrno>
#include <cstring>
#include <stdexcept>

#include "engine/scenario/samples_csv.h"

namespace guk::cli {

namespace {

// A batch is handed over at this many rows (frames × robots), or at kMaxFrames frames: large
// enough that handing over costs nothing, small enough that two batches of a 10⁵-robot run
// stay a few frames.
constexpr std::size_t kBatchRows = 8192;
constexpr std::size_t kMaxFrames = 512;

}  // namespace

SamplesCsvWriter::SamplesCsvWriter(const std::filesystem::path& path)
    : path_(path), out_(path, std::ios::binary) {
  if (!out_) failure_ = std::strerror(errno);
  out_ << kSamplesCsvHeader << '\n';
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
  if (filling_.count == filling_.frames.size()) filling_.frames.emplace_back();
  filling_.frames[filling_.count++] = frame;
  filling_.rows += frame.robots.size();
  if (filling_.rows >= kBatchRows || filling_.count >= kMaxFrames) HandOver();
}

void SamplesCsvWriter::HandOver() {
  std::unique_lock lock(mutex_);
  changed_.wait(lock, [this] { return !pending_; });
  std::swap(filling_, handed_);
  filling_.count = 0;
  filling_.rows = 0;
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

void SamplesCsvWriter::Write() {
  std::string rows;
  for (;;) {
    {
      std::unique_lock lock(mutex_);
      changed_.wait(lock, [this] { return pending_ || finished_; });
      if (!pending_) return;  // finished, and every batch written
    }
    // handed_ is the writer's until pending_ is cleared below.
    rows.clear();
    for (std::size_t k = 0; k < handed_.count; ++k) AppendFrameRows(handed_.frames[k], rows);
    errno = 0;
    if (failure_.empty()) {
      out_ << rows;
      out_.flush();  // so that a full disk is seen here, with its errno
      if (!out_) failure_ = errno != 0 ? std::strerror(errno) : "write failed";
    }
    std::lock_guard lock(mutex_);
    pending_ = false;
    changed_.notify_all();
  }
}

}  // namespace guk::cli
