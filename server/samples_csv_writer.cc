#include "server/samples_csv_writer.h"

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
    : out_(path, std::ios::binary) {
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
  out_.close();
  if (failed_ || !out_) throw std::runtime_error("cannot write samples.csv");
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
    out_ << rows;
    std::lock_guard lock(mutex_);
    if (!out_) failed_ = true;
    pending_ = false;
    changed_.notify_all();
  }
}

}  // namespace guk::cli
