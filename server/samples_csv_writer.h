#pragma once

// samples.csv of `guk run`, formatted and written on a thread of its own: the simulation hands
// over whole frames in batches and goes on integrating while the batch before is turned into
// rows. The file holds the very bytes AppendFrameRows writes (the server's download is the same
// function), only the order of work in time differs.

#include <condition_variable>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "engine/frame.h"

namespace guk::cli {

// Removes the file an earlier run left at path, when it is a regular file: this run writes its
// own anew (a hard link elsewhere keeps the old one). A symlink is the user's and is kept.
void RemoveEarlierRunsFile(const std::filesystem::path& path);

class SamplesCsvWriter {
 public:
  // Starts the writer, which sizes the batches for frames of `robots` robots, creates the file
  // and writes the header (a failure is Finish()'s).
  // `torque_limit`: the rows carry the applied torques (kTorqueLimitCsvColumns);
  // `constraint_columns`: ConstraintCsvColumns of the scenario's constraints, after them (empty:
  // none).
  SamplesCsvWriter(const std::filesystem::path& path, std::size_t robots, bool torque_limit = false,
                   std::string constraint_columns = {});
  // Joins the thread; what was added and not Finish()ed is still written.
  ~SamplesCsvWriter();
  SamplesCsvWriter(const SamplesCsvWriter&) = delete;
  SamplesCsvWriter& operator=(const SamplesCsvWriter&) = delete;

  // Copies the frame into the batch being filled; a full batch goes to the writer (waiting
  // while it still writes the one before). The batches' memory is the writer's to size and first
  // touch: a fresh page costs the caller's thread a page fault, some 10 µs on a VM (README
  // "Pages"), and Fig. 3's two batches are 67 pages. The first frame alone is a batch, which the
  // writer sizes once it is written.
  void Add(const Frame& frame);
  // Writes what is left and closes the file. Throws std::runtime_error naming the file and
  // the system's reason ("No space left on device") when a write failed.
  void Finish();

 private:
  struct Batch {
    std::vector<Frame> frames;  // reused: a copy into a slot keeps its robots' storage
    std::size_t count = 0;
  };
  void HandOver();                // caller's thread: the filled batch to the writer
  void Write();                   // the writer thread's loop
  void Size(Batch& batch) const;  // writer's thread: room for a full batch, every page touched

  std::filesystem::path path_;
  std::size_t robots_;
  std::size_t batch_frames_;  // frames in a full batch
  bool torque_limit_;
  std::string constraint_columns_;
  std::size_t constraints_;  // frame.constraints of every frame
  std::ofstream out_;
  Batch filling_;  // the caller's
  Batch handed_;   // the writer's while pending_
  std::mutex mutex_;
  std::condition_variable changed_;
  bool pending_ = true;    // handed_ holds frames not yet written, or is being sized
  bool finished_ = false;  // no more batches come
  std::string failure_;    // why the first write that failed did (empty: none failed)
  std::thread thread_;
};

}  // namespace guk::cli
