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
#include "server/sweeps/slurm_spool.h"

namespace guk::sweeps {

struct PointOutput {
  nlohmann::json summary;                 // summary.json
  std::vector<storage::FrameRow> frames;  // from samples.csv
  std::int64_t robots = 0;
  storage::RunStatus status = storage::RunStatus::kCompleted;
};

// True once DIR/summary.json is there (it is renamed into place after samples.csv is closed):
// anything at that name but a symlink (a file, a FIFO) counts, and is then read as
// LoadPointOutput reads it. DIR itself must be a folder, not a symlink to one.
bool PointFinished(const std::filesystem::path& dir);

// Reads DIR (spool files through SpoolFile, slurm_spool.h) as the output of `scenario`, the
// point's scenario as the sweep's sweep.json gives it. summary.json is read with a request
// body's limits (json); samples.csv is read a chunk at a time and refused past the bytes the
// scenario's frames can take. What is read must be this scenario's: the samples.csv header,
// the scenario's robots in order in every frame, frame k at the scenario's t_k (so t rises),
// frame 0 the scenario's first frame (Simulation(scenario).frame(), value for value: other gains
// or initial conditions start otherwise), no more frames than the scenario makes and all of
// them when the run completed, every value finite; a finished status, and the frames and t_end
// of summary.json those of samples.csv.
// Throws std::runtime_error naming the file, the line or JSON pointer, and what is wrong.
PointOutput LoadPointOutput(const std::filesystem::path& dir, const Scenario& scenario,
                            const SpoolJsonLimits& json = {});

// The most bytes samples.csv can hold for the scenario: its header and frame_count() frames of
// nodes() rows, each number in its longest shortest round-trip form.
std::uint64_t MaxSamplesCsvBytes(const Scenario& scenario);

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
// Waits for each step on the calling thread (write_and_wait.h): the Slurm watcher's own.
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
std::size_t DropUnfinishedImports(storage::StoreWriter& writer);  // waits, as ImportPoint

}  // namespace guk::sweeps
