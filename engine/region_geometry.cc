#include "engine/region_geometry.h"

#include "engine/value_format.h"

namespace guk {

int FirstRobotOutsideOuterBox(const Box& outer, const double* q, int nodes) {
  for (int i = 0; i < nodes; ++i) {
    if (!InsideOuterBox(outer, q[3 * i], q[3 * i + 1])) return i;
  }
  return -1;
}

std::optional<std::string> RegionMisfit(const RegionConfig& region, const double* q, int nodes) {
  if (!region.enforce) return std::nullopt;
  const int i = FirstRobotOutsideOuterBox(region.outer, q, nodes);
  if (i < 0) return std::nullopt;
  return "robot " + std::to_string(i) + " is at (" + FormatNumber(q[3 * i]) + ", " +
         FormatNumber(q[3 * i + 1]) + "), not strictly inside the new outer box " +
         FormatBox(region.outer);
}

}  // namespace guk
