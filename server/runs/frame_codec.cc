#include "server/runs/frame_codec.h"

#include <cmath>

#include "engine/samples_csv.h"

namespace guk::runs {

storage::FrameRow ToFrameRow(const Frame& frame) {
  storage::FrameRow row;
  row.index = frame.index;
  row.t = frame.t;
  row.region_active = frame.region_active;
  row.values.reserve(frame.robots.size() * storage::kValuesPerRobot);
  for (const RobotSample& r : frame.robots) {
    for (double v : {r.x, r.y, r.theta, r.vx, r.vy, r.omega, r.ex, r.ey, r.etheta, r.e_norm,
                     r.uce_r, r.uce_l, r.uci_r, r.uci_l}) {
      row.values.push_back(v);
    }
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
    r.x = v[0], r.y = v[1], r.theta = v[2], r.vx = v[3], r.vy = v[4], r.omega = v[5];
    r.ex = v[6], r.ey = v[7], r.etheta = v[8], r.e_norm = v[9];
    r.uce_r = v[10], r.uce_l = v[11], r.uci_r = v[12], r.uci_l = v[13];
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

std::string FrameMessage(const Frame& frame) {
  std::string out;
  out.reserve(64 + frame.robots.size() * 200);
  out += R"({"type":"frame","index":)";
  out += std::to_string(frame.index);
  out += R"(,"t":)";
  AppendJsonNumber(out, frame.t);
  out += frame.region_active ? R"(,"region_active":true)" : R"(,"region_active":false)";
  out += R"(,"e_norm_total":)";
  AppendJsonNumber(out, frame.e_norm_total);
  out += R"(,"robots":[)";
  for (std::size_t i = 0; i < frame.robots.size(); ++i) {
    const RobotSample& r = frame.robots[i];
    if (i > 0) out += ',';
    const auto field = [&out](const char* name, double value) {
      out += name;
      AppendJsonNumber(out, value);
    };
    field(R"({"x":)", r.x);
    field(R"(,"y":)", r.y);
    field(R"(,"theta":)", r.theta);
    field(R"(,"vx":)", r.vx);
    field(R"(,"vy":)", r.vy);
    field(R"(,"omega":)", r.omega);
    field(R"(,"e_norm":)", r.e_norm);
    field(R"(,"uce":[)", r.uce_r);
    field(",", r.uce_l);
    field(R"(],"uci":[)", r.uci_r);
    field(",", r.uci_l);
    out += "]}";
  }
  out += "]}";
  return out;
}

}  // namespace guk::runs
