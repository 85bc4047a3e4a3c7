// GET /api/runs/ID/samples?format=json|csv&from&to&stride and GET /api/runs/ID/events.
// The CSV is written by the same AppendFrameRows as `guk run` from the stored frames, whose
// doubles are lossless, so the two files are identical byte for byte.

#include <limits>

#include "engine/samples_csv.h"
#include "engine/scenario_reader.h"
#include "server/api/handlers.h"
#include "server/api/query.h"
#include "server/runs/frame_codec.h"

namespace guk::api {

using nlohmann::json;

namespace {

void AppendJsonRows(const storage::FrameRow& row, std::string& out, bool& first) {
  const std::size_t robots = row.values.size() / storage::kValuesPerRobot;
  for (std::size_t i = 0; i < robots; ++i) {
    out += first ? "[" : ",[";
    first = false;
    runs::AppendJsonNumber(out, row.t);
    out += ',';
    out += std::to_string(i);
    for (int c = 0; c < storage::kValuesPerRobot; ++c) {
      out += ',';
      runs::AppendJsonNumber(out, row.values[i * storage::kValuesPerRobot + c]);
    }
    out += row.region_active ? ",1]" : ",0]";
  }
}

}  // namespace

ApiResponse GetSamples(const Call& call) {
  const auto id = ParseId(call.captures.at(0));
  storage::Store& store = Reader(call.context);
  auto run = id ? store.GetRun(*id) : std::nullopt;
  if (!run) return Error(404, "not_found", "no run " + detail::Quote(call.captures[0]), "");

  const auto format_it = call.target.query.find("format");
  const std::string format = format_it == call.target.query.end() ? "json" : format_it->second;
  if (format != "json" && format != "csv") {
    return Error(400, "invalid_parameter", "format must be json or csv, got '" + format + "'",
                 "?format");
  }
  constexpr double kInf = std::numeric_limits<double>::infinity();
  auto from = QueryNumber(call.target, "from", -kInf);
  if (auto* error = std::get_if<ApiResponse>(&from)) return std::move(*error);
  auto to = QueryNumber(call.target, "to", kInf);
  if (auto* error = std::get_if<ApiResponse>(&to)) return std::move(*error);
  auto stride = QueryInteger(call.target, "stride", 1, 1, std::int64_t{1} << 40);
  if (auto* error = std::get_if<ApiResponse>(&stride)) return std::move(*error);

  // An upper bound of the rows, before reading any: the stored frames over the stride.
  const std::int64_t s = std::get<std::int64_t>(stride);
  const std::int64_t rows = (run->frames + s - 1) / s * run->robots;
  if (static_cast<std::size_t>(rows) > call.context.max_sample_rows &&
      !call.target.query.contains("from") && !call.target.query.contains("to")) {
    return Error(413, "too_many_samples",
                 "this answer would hold " + std::to_string(rows) + " rows, more than " +
                     std::to_string(call.context.max_sample_rows) +
                     "; ask for fewer with stride, from or to",
                 "?stride");
  }

  std::string out;
  std::size_t emitted = 0;
  bool first = true;
  if (format == "csv") {
    out.append(kSamplesCsvHeader);
    out += '\n';
  } else {
    out = R"({"columns":[)";
    bool first_column = true;
    std::string_view header = kSamplesCsvHeader;
    while (!header.empty()) {
      const std::size_t comma = header.find(',');
      out += first_column ? "\"" : ",\"";
      out.append(header.substr(0, comma));
      out += '"';
      first_column = false;
      header = comma == std::string_view::npos ? std::string_view() : header.substr(comma + 1);
    }
    out += R"(],"rows":[)";
  }
  bool too_many = false;
  store.ForEachFrame(*id, std::get<double>(from), std::get<double>(to), s,
                     [&](const storage::FrameRow& row) {
                       emitted += row.values.size() / storage::kValuesPerRobot;
                       if (emitted > call.context.max_sample_rows) {
                         too_many = true;
                         return false;
                       }
                       if (format == "csv") {
                         AppendFrameRows(runs::FromFrameRow(row), out);
                       } else {
                         AppendJsonRows(row, out, first);
                       }
                       return true;
                     });
  if (too_many) {
    return Error(413, "too_many_samples",
                 "this answer would hold more than " +
                     std::to_string(call.context.max_sample_rows) +
                     " rows; ask for fewer with stride, from or to",
                 "?stride");
  }
  ApiResponse response;
  if (format == "csv") {
    response.content_type = "text/csv; charset=utf-8";
    response.headers.emplace_back("Content-Disposition",
                                  "attachment; filename=\"run-" + std::to_string(*id) + ".csv\"");
  } else {
    out += "]}";
  }
  response.body = std::move(out);
  return response;
}

ApiResponse GetEvents(const Call& call) {
  const auto id = ParseId(call.captures.at(0));
  storage::Store& store = Reader(call.context);
  if (!id || !store.GetRun(*id)) {
    return Error(404, "not_found", "no run " + detail::Quote(call.captures[0]), "");
  }
  json out = json::array();
  for (const storage::EventRow& e : store.ListEvents(*id)) {
    out.push_back({{"t", e.t}, {"cmd", e.cmd}, {"params", ParseStored(e.params)}});
  }
  return Json(200, out);
}

}  // namespace guk::api
