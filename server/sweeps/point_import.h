#pragma once

// A sweep point that ran elsewhere (a Slurm task, a Kubernetes pod) brought into the run
// history: `guk run SWEEP --point K --out DIR` leaves DIR/samples.csv and DIR/summary.json, and
// the run stored from them is the run the local executor would have stored. The CSV holds
// every number in shortest round-trip form, so reading it back gives the same doubles, and the
// stored samples give back the same CSV bytes.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/scenario/sweep.h"
#include "server/storage/store.h"
#include "server/storage/writer.h"

namespace guk::sweeps {

struct PointOutput {
  nlohmann::json summary;                 // summary.json
  std::vector<storage::FrameRow> frames;  // from samples.csv
  std::int64_t robots = 0;
  storage::RunStatus status = storage::RunStatus::kCompleted;
};

// True once DIR/summary.json is there (it is renamed into place after samples.csv is closed).
bool PointFinished(const std::filesystem::path& dir);

// Reads DIR; throws std::runtime_error naming the file, line and field of anything malformed.
PointOutput LoadPointOutput(const std::filesystem::path& dir, int expected_robots);

// Frames per transaction of an import: the StoreWriter's batch (WriterOptions::max_batch_frames
// by default), so that a large point holds the single writer no longer than a batch of a
// locally run point does, and other writes go in between.
inline constexpr std::size_t kImportBatchFrames = 512;

// Called after each batch of an import has committed, with the frames stored so far.
using ImportProgress = std::function<void(std::size_t frames_stored)>;

// An import in three steps, each its own transaction or several:
// 1. the run (sweep_id, name, its scenario document; status running) and a slurm_imports row
//    naming it; returns the run id;
std::int64_t BeginPointImport(storage::Store& store, std::int64_t sweep_id, const SweepPoint& point,
                              const std::string& run_name, const PointOutput& output);
// 2. the frames, kImportBatchFrames per transaction;
// 3. the run's end (failed with "storage: FAULT" when a batch could not be written), the point's
//    row in slurm_points (done, or failed with that reason) and the slurm_imports row gone, in
//    one transaction.
void FinishPointImport(storage::Store& store, std::int64_t sweep_id, const SweepPoint& point,
                       std::int64_t run_id, const PointOutput& output,
                       const std::optional<std::string>& fault = std::nullopt);

// The three steps on a connection of its own (`guk import`). Returns the run id.
std::int64_t StorePoint(storage::Store& store, std::int64_t sweep_id, const SweepPoint& point,
                        const std::string& run_name, const PointOutput& output,
                        const ImportProgress& progress = {});

// The three steps through the server's writer, each batch a write job queued after whatever
// other producers queued while the previous one was written. Returns the run id and the storage
// fault, if a batch failed. Throws what step 1 or 3 threw, after deleting the partial run.
struct ImportedPoint {
  std::int64_t run_id = 0;
  std::optional<std::string> fault;
};
ImportedPoint ImportPoint(storage::StoreWriter& writer, std::int64_t sweep_id,
                          const SweepPoint& point, const std::string& run_name,
                          const PointOutput& output, const ImportProgress& progress = {});

// Imports cut short (slurm_tables.h, slurm_imports): deletes their partial runs and rows, so
// their points import again from the start. Returns how many there were.
std::size_t DropUnfinishedImports(storage::Store& store);
std::size_t DropUnfinishedImports(storage::StoreWriter& writer);

}  // namespace guk::sweeps
