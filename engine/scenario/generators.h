#pragma once

// Generators: compact descriptions of large scenarios that expand to exactly the lists a user
// could have written by hand (README "Scenario generators"). Each reads the object at
// `path` (".../generator"), records every violation under its JSON pointer and returns the
// expansion only when the generator itself is valid.

#include <array>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/scenario/reader.h"
#include "engine/scenario_config.h"

namespace guk::detail {

struct GeneratedTopology {
  std::vector<Edge> edges;  // sorted by (to, from)
  std::vector<LeaderLink> leader_links;
};

// topology.generator: ring, chain, star or tree over the followers 1..n. With followers < 0
// (robots invalid) the fields are still checked but nothing is expanded.
std::optional<GeneratedTopology> ExpandTopologyGenerator(const nlohmann::json& generator,
                                                         const std::string& path, int followers,
                                                         Errors& errors);

// Followers of robots.initial.generator: line, grid or circle, each with `params`.
std::optional<std::vector<RobotInitial>> ExpandRobotsGenerator(const nlohmann::json& generator,
                                                               const std::string& path,
                                                               const RobotParams& params,
                                                               int max_robots, Errors& errors);

struct GeneratedFormation {
  FormationGenerator generator;  // kept as written: evaluated natively (formation_reference.h)
  // The generator's own expressions (radius, spacing, …) with their pointers: compile these,
  // so that an error is reported where the user wrote it.
  std::vector<NamedSource> sources;
};

// formation.h.generator: circle, line or grid for n followers (n < 0: check only).
std::optional<GeneratedFormation> ExpandFormationGenerator(const nlohmann::json& generator,
                                                           const std::string& path, int followers,
                                                           Errors& errors);

// The explicit h_1..h_n a generator stands for, as expression text ("R*sin(w*t + pi/2)"): what
// the explicit v1 form writes. Evaluating these strings gives bit for bit what the engine's
// closed form gives (tests/engine/formation_reference_test.cc).
std::vector<std::array<std::string, 3>> FormationGeneratorText(const FormationGenerator& generator);

// The h of a formation as text: its own, or its generator's expansion.
std::vector<std::array<std::string, 3>> ExplicitFormationH(const FormationConfig& formation);

}  // namespace guk::detail
