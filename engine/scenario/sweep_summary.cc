#include "engine/scenario/sweep_summary.h"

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

}  // namespace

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
  return names;
}

std::string SweepSummaryCsv(const std::vector<SweepSummaryRow>& rows) {
  const std::vector<std::string> names = SweepParameterNames(rows);
  std::string out = "point";
  for (const std::string& name : names) out += "," + name;
  out += ",run,status";
  for (const char* column : kSweepFigureColumns) out += std::string(",") + column;
  out += '\n';
  for (const SweepSummaryRow& row : rows) {
    out += std::to_string(row.point);
    for (const std::string& name : names) {
      out += ',';
      AppendCell(out, row.params.is_object() ? row.params.value(name, json(nullptr)) : json());
    }
    out += ',';
    if (row.run) out += std::to_string(*row.run);
    out += ',' + row.status;
    for (const char* column : kSweepFigureColumns) {
      out += ',';
      AppendCell(out, Figure(row.summary, column));
    }
    out += '\n';
  }
  return out;
}

json SweepSummaryJson(const std::vector<SweepSummaryRow>& rows) {
  const std::vector<std::string> names = SweepParameterNames(rows);
  json columns = json::array({"point"});
  for (const std::string& name : names) columns.push_back(name);
  columns.push_back("run");
  columns.push_back("status");
  for (const char* column : kSweepFigureColumns) columns.push_back(column);
  json list = json::array();
  json counts = json::object();
  std::size_t finished = 0, inside = 0;
  for (const SweepSummaryRow& row : rows) {
    json item = {{"point", row.point},
                 {"params", row.params},
                 {"run", row.run ? json(*row.run) : json(nullptr)},
                 {"status", row.status}};
    for (const char* column : kSweepFigureColumns) item[column] = Figure(row.summary, column);
    list.push_back(std::move(item));
    counts[row.status] = counts.value(row.status, 0) + 1;
    if (row.summary.is_object()) {
      ++finished;
      if (Inside(row)) ++inside;
    }
  }
  return {{"parameters", names},
          {"columns", std::move(columns)},
          {"rows", std::move(list)},
          {"counts", std::move(counts)},
          {"points", rows.size()},
          {"finished", finished},
          {"inside", inside},
          {"inside_fraction",
           finished == 0 ? json(nullptr) : json(static_cast<double>(inside) / finished)}};
}

}  // namespace guk
