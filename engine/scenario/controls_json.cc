#include "engine/scenario/controls_json.h"

#include "engine/scenario/reader.h"
#include "engine/scenario/sections.h"

namespace guk {

std::optional<double> ReadGain(const nlohmann::json& value, const std::string& path,
                               std::vector<ValidationError>& errors) {
  return detail::ReadNumber(value, path, detail::Bound::kPositive, errors);
}

std::optional<RegionConfig> ReadRegionBoxes(const nlohmann::json& region,
                                            std::vector<ValidationError>& errors) {
  return detail::ReadRegion(region, {}, {}, errors);
}

}  // namespace guk
