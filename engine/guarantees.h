#pragma once

// Which of the paper's guarantees a scenario's non-ideal robots (engine/plant.h) void: the
// diagnostics print these as warnings instead of stating Theorem 1 and 2 as if they held.

#include <string>
#include <vector>

#include "engine/scenario_config.h"

namespace guk {

std::vector<std::string> GuaranteesLost(const Scenario& scenario);

}  // namespace guk
