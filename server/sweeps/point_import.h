#pragma once

// A sweep point that ran elsewhere (a Slurm task, a Kubernetes pod) brought into the run
// history: `guk run SWEEP --point K --out DIR` leaves DIR/samples.csv and DIR/summary.json, and
// the run stored from them is the run the local executor would have stored. The CSV holds
// every number in shortest round-trip form, so reading it back gives the same doubles, and the
// stored samples give back the same CSV bytes.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/scenario/sweep.h"
#include "server/storage/store.h"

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

// The point's run (sweep_id, name, its scenario document, frames, summary) in one transaction,
// and the point's row in slurm_points. Returns the run id.
std::int64_t StorePoint(storage::Store& store, std::int64_t sweep_id, const SweepPoint& point,
                        const std::string& run_name, const PointOutput& output);

}  // namespace guk::sweeps
