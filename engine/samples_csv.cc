#include "engine/samples_csv.h"

#include <charconv>

namespace guk {

void AppendNumber(std::string& out, double value) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  out.append(buffer, result.ptr);
}

void AppendFrameRows(const Frame& frame, std::string& out) {
  for (std::size_t i = 0; i < frame.robots.size(); ++i) {
    const RobotSample& r = frame.robots[i];
    AppendNumber(out, frame.t);
    out += ',';
    out += std::to_string(i);
    for (double v : {r.x, r.y, r.theta, r.vx, r.vy, r.omega, r.ex, r.ey, r.etheta, r.e_norm,
                     r.uce_r, r.uce_l, r.uci_r, r.uci_l}) {
      out += ',';
      AppendNumber(out, v);
    }
    out += frame.region_active ? ",1\n" : ",0\n";
  }
}

}  // namespace guk
