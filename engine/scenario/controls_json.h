#pragma once

// Reading the parts of a scenario that a live run may change (the gains and the region), for
// the server's `set` command: the same rules and the same messages as ParseScenario's.

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/scenario_config.h"

namespace guk {

// A gain (α, β, γ₁, γ₂): a finite number > 0. Otherwise nullopt and an error at `path`.
std::optional<double> ReadGain(const nlohmann::json& value, const std::string& path,
                               std::vector<ValidationError>& errors);

// A `region` object as in a scenario, both boxes and their order checked, errors under
// /region/…; where the robots are is not checked here (it depends on when the change applies).
std::optional<RegionConfig> ReadRegionBoxes(const nlohmann::json& region,
                                            std::vector<ValidationError>& errors);

}  // namespace guk
