#include "engine/scenario/sweep_summary.h"

#include <cmath>
#include <iterator>
#include <set>

#include "engine/scenario/samples_csv.h"
#include "engine/scenario/sweep.h"

namespace guk {

namespace {

using nlohmann::json;

// A figure of the summary by column name; null when the run has none (yet).
json Figure(const json& summary, std::string_view column) {
  if (!summary.is_object()) return nullptr;
  if (column == "breach_t" || column == "breach_robot") {
    const auto breach = summary.find("breach");
    if (breach == summary.end() || !breach->is_object()) return nullptr;
    return breach->value(column == "breach_t" ? "t" : "robot", json(nullptr));
  }
  const auto it = summary.find(std::string(column));
  return it == summary.end() ? json(nullptr) : *it;
}

void AppendCell(std::string& out, const json& value) {
  if (value.is_null()) return;
  if (value.is_number_integer()) {
    out += value.dump();
  } else if (value.is_number()) {
    AppendNumber(out, value.get<double>());
  } else {
    std::string text = value.is_string() ? value.get<std::string>() : value.dump();
    const bool quote = text.find_first_of(",\"\n") != std::string::npos;
    if (!quote) {
      out += text;
      return;
    }
    out += '"';
    for (char c : text) {
      if (c == '"') out += '"';
      out += c;
    }
    out += '"';
  }
}

bool Inside(const SweepSummaryRow& row) {
  return row.summary.is_object() && row.summary.value("breach", json(nullptr)).is_null();
}

// The table once: its columns (point, the parameters, run, status, the figures) and a row's
// value in each. The CSV and the JSON are two ways of writing it, so they cannot disagree.
class SummaryTable {
 public:
  explicit SummaryTable(const std::vector<SweepSummaryRow>& rows)
      : parameters_(SweepParameterNames(rows)) {
    columns_.emplace_back("point");
    columns_.insert(columns_.end(), parameters_.begin(), parameters_.end());
    columns_.emplace_back("run");
    columns_.emplace_back("status");
    for (const SweepSummaryRow& row : rows) {
      if (!row.optimize.is_object()) continue;
      for (const char* column : kOptimizeColumns) columns_.emplace_back(column);
      optimize_columns_ = std::size(kOptimizeColumns);
      break;
    }
    for (const char* column : kSweepFigureColumns) columns_.emplace_back(column);
  }

  const std::vector<std::string>& parameters() const { return parameters_; }
  const std::vector<std::string>& columns() const { return columns_; }
  bool IsParameter(std::size_t column) const { return column >= 1 && column <= parameters_.size(); }

  // Row's value in column k; null where it has none.
  json Cell(const SweepSummaryRow& row, std::size_t k) const {
    if (k == 0) return row.point;
    if (IsParameter(k)) {
      return row.params.is_object() ? row.params.value(columns_[k], json(nullptr)) : json();
    }
    if (k == parameters_.size() + 1) return row.run ? json(*row.run) : json(nullptr);
    if (k == parameters_.size() + 2) return row.status;
    if (k < parameters_.size() + 3 + optimize_columns_) {
      return row.optimize.is_object() ? row.optimize.value(columns_[k], json(nullptr)) : json();
    }
    return Figure(row.summary, columns_[k]);
  }

 private:
  static constexpr const char* kOptimizeColumns[] = {"start", "objective", "feasible", "incumbent"};
  std::vector<std::string> parameters_;
  std::vector<std::string> columns_;
  std::size_t optimize_columns_ = 0;
};

}  // namespace

json OptimizeRowJson(int start, double objective, bool feasible, const json& incumbent) {
  return {{"start", start},
          {"objective", std::isfinite(objective) ? json(objective) : json(nullptr)},
          {"feasible", feasible},
          {"incumbent", incumbent}};
}

std::vector<std::string> SweepParameterNames(const std::vector<SweepSummaryRow>& rows) {
  std::vector<std::string> names;
  for (std::string_view p : kSweepParameters) {
    for (const SweepSummaryRow& row : rows) {
      if (row.params.is_object() && row.params.contains(std::string(p))) {
        names.emplace_back(p);
        break;
      }
    }
  }
  // The pointers as written, lexicographically, after the names.
  std::set<std::string> pointers;
  for (const SweepSummaryRow& row : rows) {
    if (!row.params.is_object()) continue;
    for (const auto& [key, value] : row.params.items()) {
      if (IsPointerParameter(key)) pointers.insert(key);
    }
  }
  names.insert(names.end(), pointers.begin(), pointers.end());
  return names;
}

std::string SweepSummaryCsv(const std::vector<SweepSummaryRow>& rows) {
  const SummaryTable table(rows);
  const std::vector<std::string>& columns = table.columns();
  std::string out;
  for (std::size_t k = 0; k < columns.size(); ++k) {
    if (k > 0) out += ',';
    out += columns[k];
  }
  out += '\n';
  for (const SweepSummaryRow& row : rows) {
    for (std::size_t k = 0; k < columns.size(); ++k) {
      if (k > 0) out += ',';
      AppendCell(out, table.Cell(row, k));
    }
    out += '\n';
  }
  return out;
}

json SweepSummaryJson(const std::vector<SweepSummaryRow>& rows) {
  const SummaryTable table(rows);
  const std::vector<std::string>& columns = table.columns();
  json list = json::array();
  json counts = json::object();
  std::size_t finished = 0, inside = 0;
  for (const SweepSummaryRow& row : rows) {
    // The parameters stay together under "params", as the point was given them.
    json item = {{"params", row.params}};
    for (std::size_t k = 0; k < columns.size(); ++k) {
      if (!table.IsParameter(k)) item[columns[k]] = table.Cell(row, k);
    }
    list.push_back(std::move(item));
    counts[row.status] = counts.value(row.status, 0) + 1;
    if (row.summary.is_object()) {
      ++finished;
      if (Inside(row)) ++inside;
    }
  }
  return {{"parameters", table.parameters()},
          {"columns", columns},
          {"rows", std::move(list)},
          {"counts", std::move(counts)},
          {"points", rows.size()},
          {"finished", finished},
          {"inside", inside},
          {"inside_fraction",
           finished == 0 ? json(nullptr) : json(static_cast<double>(inside) / finished)}};
}

}  // namespace guk
