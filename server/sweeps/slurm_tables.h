#pragma once

// What the Slurm executor keeps in SQLite: the job of each Slurm sweep (its spool folder and
// Slurm job id) and the end of each of its points (the imported run, or why there is none).
// Its tables are the schema's (migration 4 in server/storage/schema.cc), so every opened
// database has them; they refer to sweeps and runs by id without foreign keys, and a run
// deleted later is simply gone from a point.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "server/storage/sqlite.h"

namespace guk::sweeps {

struct SlurmSweepRow {
  std::int64_t sweep_id = 0;
  std::string job_id;  // empty until sbatch answered
  std::string spool;   // DIR/ID, the sweep's folder
  std::int64_t points = 0;
  std::string state;  // running, finished, cancelled
};

struct SlurmPointRow {
  std::int64_t sweep_id = 0;
  std::int64_t point = 0;
  std::optional<std::int64_t> run_id;  // the imported run
  std::string state;                   // done, failed, cancelled
  std::string error;
};

void InsertSlurmSweep(storage::Db& db, const SlurmSweepRow& row);
void SetSlurmSweepState(storage::Db& db, std::int64_t sweep_id, const std::string& state);
std::optional<SlurmSweepRow> GetSlurmSweep(storage::Db& db, std::int64_t sweep_id);
std::optional<SlurmSweepRow> FindSlurmSweepBySpool(storage::Db& db, const std::string& spool);
std::vector<SlurmSweepRow> ListSlurmSweeps(storage::Db& db, const std::string& state);

void InsertSlurmPoint(storage::Db& db, const SlurmPointRow& row);  // replaces an earlier one
std::vector<SlurmPointRow> ListSlurmPoints(storage::Db& db, std::int64_t sweep_id);

// A point being imported: its run exists but holds only some of its frames (the import writes
// them a batch per transaction). The row goes in the transaction that ends the import; one
// left behind is an import cut short (a stopped server or `guk import`), whose run is deleted
// before the point is imported again.
struct SlurmImportRow {
  std::int64_t sweep_id = 0;
  std::int64_t point = 0;
  std::int64_t run_id = 0;
};
void InsertSlurmImport(storage::Db& db, const SlurmImportRow& row);
void DeleteSlurmImport(storage::Db& db, std::int64_t sweep_id, std::int64_t point);
std::vector<SlurmImportRow> ListSlurmImports(storage::Db& db);

}  // namespace guk::sweeps
