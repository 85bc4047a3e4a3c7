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

  // The body streams from the database in parts of about 1 MiB.
  ApiResponse response;
  if (format == "csv") {
    response.content_type = "text/csv; charset=utf-8";
    response.headers.emplace_back("Content-Disposition",
                                  "attachment; filename=\"run-" + std::to_string(*id) + ".csv\"");
  }
  response.stream = [context = &call.context, run_id = *id, csv = format == "csv",
                     from = std::get<double>(from), to = std::get<double>(to),
                     s](const BodyWriter& write) {
    constexpr std::size_t kPart = std::size_t{1} << 20;
    std::string out;
    out.reserve(kPart + (1 << 16));
    if (csv) {
      out.append(kSamplesCsvHeader);
      out += '\n';
    } else {
      out = R"({"columns":[)";
      std::string_view header = kSamplesCsvHeader;
      for (bool first = true; !header.empty(); first = false) {
        const std::size_t comma = header.find(',');
        out += first ? "\"" : ",\"";
        out.append(header.substr(0, comma));
        out += '"';
        header = comma == std::string_view::npos ? std::string_view() : header.substr(comma + 1);
      }
      out += R"(],"rows":[)";
    }
    bool first = true;
    bool client_gone = false;
    Reader(*context).ForEachFrame(run_id, from, to, s, [&](const storage::FrameRow& row) {
      if (csv) {
        AppendFrameRows(runs::FromFrameRow(row), out);
      } else {
        AppendJsonRows(row, out, first);
      }
      if (out.size() >= kPart) {
        client_gone = !write(std::move(out));
        out.clear();
      }
      return !client_gone;
    });
    if (client_gone) return;
    if (!csv) out += "]}";
    write(std::move(out));
  };
  return response;
}

ApiResponse GetEvents(const Call& call) {
  const auto id = ParseId(call.captures.at(0));
  storage::Store& store = Reader(call.context);
  if (!id || !store.RunExists(*id)) {
    return Error(404, "not_found", "no run " + detail::Quote(call.captures[0]), "");
  }
  json out = json::array();
  for (const storage::EventRow& e : store.ListEvents(*id)) {
    out.push_back({{"t", e.t}, {"cmd", e.cmd}, {"params", ParseStored(e.params)}});
  }
  return Json(200, out);
}

}  // namespace guk::api
