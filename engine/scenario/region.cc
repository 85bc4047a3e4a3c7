// The `region` section of a scenario: the outer box of the constraint (44) and the inner
// box past which the region force acts (Theorem 2).

#include <array>

#include "engine/region_geometry.h"
#include "engine/scenario/sections.h"

namespace guk::detail {
namespace {

using nlohmann::json;

std::optional<std::array<double, 2>> ReadRange(const ObjectReader& box, const char* axis) {
  const json* value = box.Require(axis);
  if (value == nullptr) return std::nullopt;
  const std::string path = box.PathOf(axis);
  Errors& errors = box.errors();
  if (!value->is_array() || value->size() != 2) {
    const std::string got =
        value->is_array() ? std::to_string(value->size()) + " entries" : Describe(*value);
    errors.push_back({path, "must be [lo, hi], got " + got});
    return std::nullopt;
  }
  auto lo = ReadNumber((*value)[0], Pointer(path, 0), Bound::kAny, errors);
  auto hi = ReadNumber((*value)[1], Pointer(path, 1), Bound::kAny, errors);
  if (!lo || !hi) return std::nullopt;
  if (!(*lo < *hi)) {
    errors.push_back(
        {path, "must have lo < hi, got [" + FormatNumber(*lo) + ", " + FormatNumber(*hi) + "]"});
    return std::nullopt;
  }
  return std::array{*lo, *hi};
}

std::optional<Box> ReadBox(const ObjectReader& region, const char* key) {
  const json* value = region.Require(key);
  if (value == nullptr) return std::nullopt;
  const std::string path = region.PathOf(key);
  if (!ExpectObject(*value, path, "{\"x\": [lo, hi], \"y\": [lo, hi]}", region.errors())) {
    return std::nullopt;
  }
  ObjectReader r(*value, path, region.errors());
  r.RejectUnknownKeys({"x", "y"});
  auto x = ReadRange(r, "x");
  auto y = ReadRange(r, "y");
  if (!x || !y) return std::nullopt;
  return Box{(*x)[0], (*x)[1], (*y)[0], (*y)[1]};
}

void CheckInside(const char* axis, double lo, double hi, double outer_lo, double outer_hi,
                 Errors& errors) {
  if (outer_lo < lo && hi < outer_hi) return;
  errors.push_back({Pointer("/region/inner", axis),
                    "must lie strictly inside the outer box's " + std::string(axis) + " range [" +
                        FormatNumber(outer_lo) + ", " + FormatNumber(outer_hi) + "], got [" +
                        FormatNumber(lo) + ", " + FormatNumber(hi) + "]"});
}

}  // namespace

std::optional<RegionConfig> ReadRegion(const json& region_json,
                                       const std::vector<RobotInitial>& robots,
                                       const RobotOrigins& origins, Errors& errors) {
  if (!ExpectObject(region_json, "/region", "", errors)) return std::nullopt;
  ObjectReader r(region_json, "/region", errors);
  r.RejectUnknownKeys({"enforce", "outer", "inner"});
  RegionConfig region;
  region.enforce = r.Bool("enforce").value_or(true);
  auto outer = ReadBox(r, "outer");
  auto inner = ReadBox(r, "inner");
  if (!outer || !inner) return std::nullopt;
  region.outer = *outer;
  region.inner = *inner;
  CheckInside("x", inner->x_lo, inner->x_hi, outer->x_lo, outer->x_hi, errors);
  CheckInside("y", inner->y_lo, inner->y_hi, outer->y_lo, outer->y_hi, errors);
  if (!region.enforce) return region;
  // Strictly inside: on the boundary ξ = tan(±π/2) is infinite.
  for (std::size_t i = 0; i < robots.size(); ++i) {
    const RobotInitial& robot = robots[i];
    if (InsideOuterBox(region.outer, robot.x, robot.y)) continue;
    const std::string who = origins.generated ? "robot " + std::to_string(i) + " " : "";
    errors.push_back({origins.paths[i], who + "starts at (" + FormatNumber(robot.x) + ", " +
                                            FormatNumber(robot.y) + "), outside the outer box " +
                                            FormatBox(region.outer) + " of the enforced region"});
  }
  return region;
}

}  // namespace guk::detail
