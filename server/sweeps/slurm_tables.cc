#include "server/sweeps/slurm_tables.h"

namespace guk::sweeps {

using storage::Statement;

namespace {

SlurmSweepRow ReadSweep(const Statement& s) {
  return {s.ColumnInt64(0), s.ColumnText(1), s.ColumnText(2), s.ColumnInt64(3), s.ColumnText(4)};
}

constexpr const char* kSelectSweep =
    "SELECT sweep_id, job_id, spool, points, state FROM slurm_sweeps ";

}  // namespace

void InsertSlurmSweep(storage::Db& db, const SlurmSweepRow& row) {
  Statement s(db,
              "INSERT OR REPLACE INTO slurm_sweeps (sweep_id, job_id, spool, points, state) "
              "VALUES (?1, ?2, ?3, ?4, ?5)");
  s.BindInt64(1, row.sweep_id)
      .BindText(2, row.job_id)
      .BindText(3, row.spool)
      .BindInt64(4, row.points)
      .BindText(5, row.state)
      .Run();
}

void SetSlurmSweepState(storage::Db& db, std::int64_t sweep_id, const std::string& state) {
  Statement s(db, "UPDATE slurm_sweeps SET state = ?2 WHERE sweep_id = ?1");
  s.BindInt64(1, sweep_id).BindText(2, state).Run();
}

std::optional<SlurmSweepRow> GetSlurmSweep(storage::Db& db, std::int64_t sweep_id) {
  Statement s(db, std::string(kSelectSweep) + "WHERE sweep_id = ?1");
  s.BindInt64(1, sweep_id);
  if (!s.Step()) return std::nullopt;
  return ReadSweep(s);
}

std::optional<SlurmSweepRow> FindSlurmSweepBySpool(storage::Db& db, const std::string& spool) {
  Statement s(db, std::string(kSelectSweep) + "WHERE spool = ?1");
  s.BindText(1, spool);
  if (!s.Step()) return std::nullopt;
  return ReadSweep(s);
}

std::vector<SlurmSweepRow> ListSlurmSweeps(storage::Db& db, const std::string& state) {
  Statement s(db, std::string(kSelectSweep) + "WHERE state = ?1 ORDER BY sweep_id");
  s.BindText(1, state);
  std::vector<SlurmSweepRow> rows;
  while (s.Step()) rows.push_back(ReadSweep(s));
  return rows;
}

void InsertSlurmPoint(storage::Db& db, const SlurmPointRow& row) {
  Statement s(db,
              "INSERT OR REPLACE INTO slurm_points (sweep_id, point, run_id, state, error) "
              "VALUES (?1, ?2, ?3, ?4, ?5)");
  s.BindInt64(1, row.sweep_id).BindInt64(2, row.point);
  if (row.run_id) {
    s.BindInt64(3, *row.run_id);
  } else {
    s.BindNull(3);
  }
  s.BindText(4, row.state).BindText(5, row.error).Run();
}

std::vector<SlurmPointRow> ListSlurmPoints(storage::Db& db, std::int64_t sweep_id) {
  Statement s(db,
              "SELECT sweep_id, point, run_id, state, error FROM slurm_points WHERE sweep_id = ?1 "
              "ORDER BY point");
  s.BindInt64(1, sweep_id);
  std::vector<SlurmPointRow> rows;
  while (s.Step()) {
    SlurmPointRow row{s.ColumnInt64(0), s.ColumnInt64(1), std::nullopt, s.ColumnText(3),
                      s.ColumnText(4)};
    if (!s.ColumnIsNull(2)) row.run_id = s.ColumnInt64(2);
    rows.push_back(std::move(row));
  }
  return rows;
}

void InsertSlurmImport(storage::Db& db, const SlurmImportRow& row) {
  Statement s(db,
              "INSERT OR REPLACE INTO slurm_imports (sweep_id, point, run_id) VALUES (?1, ?2, ?3)");
  s.BindInt64(1, row.sweep_id).BindInt64(2, row.point).BindInt64(3, row.run_id).Run();
}

void DeleteSlurmImport(storage::Db& db, std::int64_t sweep_id, std::int64_t point) {
  Statement s(db, "DELETE FROM slurm_imports WHERE sweep_id = ?1 AND point = ?2");
  s.BindInt64(1, sweep_id).BindInt64(2, point).Run();
}

std::vector<SlurmImportRow> ListSlurmImports(storage::Db& db) {
  Statement s(db, "SELECT sweep_id, point, run_id FROM slurm_imports ORDER BY sweep_id, point");
  std::vector<SlurmImportRow> rows;
  while (s.Step()) rows.push_back({s.ColumnInt64(0), s.ColumnInt64(1), s.ColumnInt64(2)});
  return rows;
}

}  // namespace guk::sweeps
