#include "server/runs/frame_codec.h"

#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <string_view>

#include <nlohmann/json.hpp>

#include "engine/frame_fields.h"
#include "engine/scenario/samples_csv.h"

namespace guk::runs {

storage::FrameRow ToFrameRow(const Frame& frame) {
  storage::FrameRow row;
  row.index = frame.index;
  row.t = frame.t;
  row.region_active = frame.region_active;
  row.values.reserve(frame.robots.size() * storage::kValuesPerRobot);
  for (const RobotSample& r : frame.robots) {
    for (const FrameField& field : kFrameFields) row.values.push_back(r.*field.member);
  }
  return row;
}

Frame FromFrameRow(const storage::FrameRow& row) {
  Frame frame;
  frame.index = row.index;
  frame.t = row.t;
  frame.region_active = row.region_active;
  const std::size_t robots = row.values.size() / storage::kValuesPerRobot;
  frame.robots.resize(robots);
  for (std::size_t i = 0; i < robots; ++i) {
    const double* v = row.values.data() + i * storage::kValuesPerRobot;
    RobotSample& r = frame.robots[i];
    for (std::size_t k = 0; k < kFrameFieldCount; ++k) r.*kFrameFields[k].member = v[k];
    frame.e_norm_total += r.e_norm;
  }
  return frame;
}

void AppendJsonNumber(std::string& out, double value) {
  if (std::isfinite(value)) {
    AppendNumber(out, value);
  } else {
    out += "null";
  }
}

std::string FrameMessage(const Frame& frame, const std::vector<std::string>& constraint_names) {
  std::string out;
  out.reserve(64 + frame.robots.size() * 200);
  out += R"({"type":"frame","index":)";
  out += std::to_string(frame.index);
  out += R"(,"t":)";
  AppendJsonNumber(out, frame.t);
  out += frame.region_active ? R"(,"region_active":true)" : R"(,"region_active":false)";
  out += R"(,"e_norm_total":)";
  AppendJsonNumber(out, frame.e_norm_total);
  // The closest pair of this frame (null and null with a single robot).
  out += R"(,"min_robot_distance":)";
  AppendJsonNumber(out, frame.min_robot_distance);
  out += R"(,"closest_robots":)";
  if (frame.closest_first < 0) {
    out += "null";
  } else {
    out += '[';
    out += std::to_string(frame.closest_first);
    out += ',';
    out += std::to_string(frame.closest_second);
    out += ']';
  }
  if (!frame.constraints.empty() && frame.constraints.size() == constraint_names.size()) {
    out += R"(,"constraints_active":[)";
    bool first = true;
    for (std::size_t k = 0; k < frame.constraints.size(); ++k) {
      if (!frame.constraints[k].active) continue;
      if (!first) out += ',';
      first = false;
      out += nlohmann::json(constraint_names[k])
                 .dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
    }
    out += ']';
  }
  out += R"(,"robots":[)";
  for (std::size_t i = 0; i < frame.robots.size(); ++i) {
    const RobotSample& r = frame.robots[i];
    out += i > 0 ? ",{" : "{";
    // The table's JSON keys in order; a wheel pair [r, l] opens at slot 0 and closes at 1.
    bool first = true;
    for (const FrameField& field : kFrameFields) {
      if (field.json_key.empty()) continue;
      if (field.json_slot <= 0) {
        if (!first) out += ',';
        first = false;
        out += '"';
        out += field.json_key;
        out += field.json_slot == 0 ? "\":[" : "\":";
      } else {
        out += ',';
      }
      AppendJsonNumber(out, r.*field.member);
      if (field.json_slot == 1) out += ']';
    }
    out += '}';
  }
  out += "]}";
  return out;
}

namespace {

constexpr std::uint32_t kDefaultStreamFields =
    (1u << *FindFrameField("x")) | (1u << *FindFrameField("y")) | (1u << *FindFrameField("theta")) |
    (1u << *FindFrameField("e_norm"));

template <class T>
void AppendLittleEndian(std::string& out, T value) {
  using Bits = std::conditional_t<sizeof(T) == 8, std::uint64_t,
                                  std::conditional_t<sizeof(T) == 4, std::uint32_t, std::uint8_t>>;
  const Bits bits = std::bit_cast<Bits>(value);
  for (std::size_t b = 0; b < sizeof(T); ++b) out += static_cast<char>((bits >> (8 * b)) & 0xff);
}

// A double beyond float's range is ±infinity in f32, as IEEE rounding gives it (a plain cast
// would be undefined behaviour there).
float ToF32(double value) {
  constexpr double kMax = std::numeric_limits<float>::max();
  if (value > kMax) return std::numeric_limits<float>::infinity();
  if (value < -kMax) return -std::numeric_limits<float>::infinity();
  return static_cast<float>(value);
}

}  // namespace

std::variant<StreamFormat, StreamFormatError> ParseStreamFormat(
    const std::map<std::string, std::string>& query) {
  StreamFormat format;
  if (const auto it = query.find("encoding"); it != query.end()) {
    if (it->second == "json") {
      format.encoding = StreamEncoding::kJson;
    } else if (it->second == "f32") {
      format.encoding = StreamEncoding::kF32;
    } else if (it->second == "f64") {
      format.encoding = StreamEncoding::kF64;
    } else {
      return StreamFormatError{"unknown encoding '" + it->second + "', valid: json, f32, f64",
                               "?encoding"};
    }
  }
  const auto fields = query.find("fields");
  if (format.encoding == StreamEncoding::kJson) {
    if (fields != query.end()) {
      return StreamFormatError{
          "fields choose the columns of a binary stream: give encoding=f32 "
          "or f64 with them (JSON frames have their fixed shape)",
          "?fields"};
    }
    return format;
  }
  if (fields == query.end()) {
    format.fields = kDefaultStreamFields;
    return format;
  }
  std::string_view rest = fields->second;
  while (true) {
    const std::size_t comma = rest.find(',');
    const std::string_view name = rest.substr(0, comma);
    const auto k = FindFrameField(name);
    if (!k) {
      std::string valid;
      for (const FrameField& f : kFrameFields)
        valid += (valid.empty() ? "" : ", ") + std::string(f.name);
      return StreamFormatError{"unknown field '" + std::string(name) + "', valid: " + valid,
                               "?fields"};
    }
    format.fields |= 1u << *k;
    if (comma == std::string_view::npos) break;
    rest.remove_prefix(comma + 1);
  }
  return format;
}

std::string BinaryFrameMessage(const Frame& frame, std::int64_t run_id,
                               const StreamFormat& format) {
  const bool f32 = format.encoding == StreamEncoding::kF32;
  const std::size_t robots = frame.robots.size();
  std::string out;
  out.reserve(kBinaryFrameHeader +
              static_cast<std::size_t>(std::popcount(format.fields)) * robots * (f32 ? 4 : 8) +
              kBinaryFrameTrailer);
  AppendLittleEndian(out, std::uint8_t{1});
  AppendLittleEndian(out, static_cast<std::uint8_t>(f32 ? 4 : 8));
  AppendLittleEndian(out, static_cast<std::uint8_t>(frame.region_active ? 1 : 0));
  AppendLittleEndian(out, std::uint8_t{0});
  AppendLittleEndian(out, static_cast<std::uint32_t>(robots));
  AppendLittleEndian(out, static_cast<std::int64_t>(run_id));
  AppendLittleEndian(out, static_cast<std::int64_t>(frame.index));
  AppendLittleEndian(out, frame.t);
  AppendLittleEndian(out, format.fields);
  AppendLittleEndian(out, std::uint32_t{0});
  for (std::size_t k = 0; k < kFrameFieldCount; ++k) {
    if ((format.fields & (1u << k)) == 0) continue;
    const auto member = kFrameFields[k].member;
    if (f32) {
      for (const RobotSample& r : frame.robots) AppendLittleEndian(out, ToF32(r.*member));
    } else {
      for (const RobotSample& r : frame.robots) AppendLittleEndian(out, r.*member);
    }
  }
  AppendLittleEndian(out, frame.min_robot_distance);
  AppendLittleEndian(out, static_cast<std::int32_t>(frame.closest_first));
  AppendLittleEndian(out, static_cast<std::int32_t>(frame.closest_second));
  return out;
}

std::string EncodeFrame(const Frame& frame, std::int64_t run_id, const StreamFormat& format,
                        const std::vector<std::string>& constraint_names) {
  if (format.encoding == StreamEncoding::kJson) return FrameMessage(frame, constraint_names);
  return BinaryFrameMessage(frame, run_id, format);
}

}  // namespace guk::runs
