// The graph facts of a document that did not parse (DiagnoseTopology) and the diagnostics as
// DESIGN §5's JSON (ToJson).

#include <algorithm>
#include <cmath>

#include "engine/scenario/diagnostics_json.h"

namespace guk {

namespace {

// Reads a non-negative integer node id, or nothing.
std::optional<int> NodeId(const nlohmann::json& entry, const char* key, int nodes) {
  const auto it = entry.find(key);
  if (it == entry.end() || !it->is_number_integer()) return std::nullopt;
  const auto id = it->get<long long>();
  if (id < 0 || id >= nodes) return std::nullopt;
  return static_cast<int>(id);
}

std::optional<double> PositiveNumber(const nlohmann::json& object, const char* key) {
  if (!object.is_object()) return std::nullopt;
  const auto it = object.find(key);
  if (it == object.end() || !it->is_number()) return std::nullopt;
  const double value = it->get<double>();
  if (!std::isfinite(value) || value <= 0) return std::nullopt;
  return value;
}

// JSON has no NaN or ∞: what was not computed (or is unbounded) is null.
nlohmann::json NumberOrNull(double value) {
  return std::isfinite(value) ? nlohmann::json(value) : nlohmann::json();
}

}  // namespace

bool DiagnoseTopology(const nlohmann::json& doc, const ScenarioLimits& limits,
                      Diagnostics& diagnostics) {
  if (!doc.is_object()) return false;
  const auto robots = doc.find("robots");
  if (robots == doc.end() || !robots->is_object()) return false;
  const auto initial = robots->find("initial");
  if (initial == robots->end() || !initial->is_array() || initial->empty() ||
      initial->size() > static_cast<std::size_t>(limits.max_robots)) {
    return false;
  }
  const int nodes = static_cast<int>(initial->size());

  std::vector<Edge> edges;
  std::vector<LeaderLink> links;
  const auto topology = doc.find("topology");
  if (topology != doc.end()) {
    // A generator's edges are ParseScenario's to expand (ParseResult::graph).
    if (!topology->is_object() || topology->contains("generator")) return false;
    if (const auto list = topology->find("edges"); list != topology->end()) {
      if (!list->is_array()) return false;
      for (const nlohmann::json& entry : *list) {
        if (!entry.is_object()) return false;
        const auto from = NodeId(entry, "from", nodes);
        const auto to = NodeId(entry, "to", nodes);
        const auto weight = PositiveNumber(entry, "weight");
        if (!from || !to || !weight || *to == 0 || *from == *to) return false;
        edges.push_back({*from, *to, *weight});
      }
    }
    if (const auto list = topology->find("leader"); list != topology->end()) {
      if (!list->is_array()) return false;
      for (const nlohmann::json& entry : *list) {
        if (!entry.is_object()) return false;
        const auto to = NodeId(entry, "to", nodes);
        const auto weight = PositiveNumber(entry, "weight");
        if (!to || !weight || *to == 0) return false;
        links.push_back({*to, *weight});
      }
    }
  }

  std::optional<GainsUsed> gains;
  if (const auto it = doc.find("gains"); it != doc.end()) {
    const auto alpha = PositiveNumber(*it, "alpha");
    const auto beta = PositiveNumber(*it, "beta");
    if (alpha && beta) gains = GainsUsed{*alpha, *beta};
  }
  const Graph graph = BuildGraph(nodes, edges, links);
  // Sums of weights that overflow (ParseScenario's error at the weight) leave L̄ not finite.
  const auto finite = [](double value) { return std::isfinite(value); };
  if (!std::all_of(graph.degree.begin(), graph.degree.end(), finite) ||
      !std::all_of(graph.eta.begin(), graph.eta.end(), finite)) {
    return false;
  }
  FillGraphFacts(graph, gains, diagnostics);
  return true;
}

namespace {

nlohmann::json Theorem1ToJson(const Theorem1Check& theorem1) {
  return {{"bound", NumberOrNull(theorem1.bound)},
          {"ratio", NumberOrNull(theorem1.ratio)},
          {"satisfied", std::isfinite(theorem1.margin()) ? nlohmann::json(theorem1.satisfied)
                                                         : nlohmann::json()},
          {"margin", NumberOrNull(theorem1.margin())}};
}

nlohmann::json RootToJson(std::complex<double> root) {
  const bool known = std::isfinite(root.real()) && std::isfinite(root.imag());
  return known ? nlohmann::json::array({root.real(), root.imag()}) : nlohmann::json();
}

// {"graphs": [{intervals, inactive: {edges, leader}, spanning_tree, unreachable, theorem1,
// slowest_root}], "truncated"}: Theorem 1's facts of each graph a switching topology reaches.
nlohmann::json SwitchingToJson(const SwitchingFacts& switching) {
  nlohmann::json graphs = nlohmann::json::array();
  for (const SwitchingGraphFacts& graph : switching.graphs) {
    nlohmann::json intervals = nlohmann::json::array();
    for (const auto& interval : graph.intervals) intervals.push_back({interval[0], interval[1]});
    graphs.push_back(
        {{"intervals", std::move(intervals)},
         {"inactive", {{"edges", graph.inactive_edges}, {"leader", graph.inactive_leader_links}}},
         {"spanning_tree", graph.spanning_tree},
         {"unreachable", graph.unreachable},
         {"theorem1", Theorem1ToJson(graph.theorem1)},
         {"slowest_root", RootToJson(graph.slowest_root)}});
  }
  return {{"graphs", std::move(graphs)}, {"truncated", switching.truncated}};
}

}  // namespace

nlohmann::json ToJson(const Diagnostics& diagnostics) {
  nlohmann::json errors = nlohmann::json::array();
  for (const ValidationError& error : diagnostics.errors) {
    errors.push_back({{"path", error.path}, {"message", error.message}});
  }
  nlohmann::json eigenvalues = nlohmann::json::array();
  for (const std::complex<double>& lambda : diagnostics.eigenvalues) {
    eigenvalues.push_back({lambda.real(), lambda.imag()});
  }
  const std::complex<double> root = diagnostics.slowest_root;
  const bool root_known = std::isfinite(root.real()) && std::isfinite(root.imag());
  nlohmann::json out = {
      {"valid", diagnostics.valid},
      {"errors", std::move(errors)},
      {"warnings", diagnostics.warnings},
      {"spanning_tree", diagnostics.spanning_tree},
      {"unreachable", diagnostics.unreachable},
      {"eigenvalues", std::move(eigenvalues)},
      {"theorem1",
       {{"bound", NumberOrNull(diagnostics.theorem1.bound)},
        {"ratio", NumberOrNull(diagnostics.theorem1.ratio)},
        // Not checked (no spectrum or no gains) is null, not false.
        {"satisfied", std::isfinite(diagnostics.theorem1.margin())
                          ? nlohmann::json(diagnostics.theorem1.satisfied)
                          : nlohmann::json()},
        {"margin", NumberOrNull(diagnostics.theorem1.margin())}}},
      {"slowest_root",
       root_known ? nlohmann::json::array({root.real(), root.imag()}) : nlohmann::json()},
      {"rank_A", diagnostics.rank_A},
      {"null_space_dim", diagnostics.null_space_dim},
      {"initial_inside_region", diagnostics.initial_inside_region
                                    ? nlohmann::json(*diagnostics.initial_inside_region)
                                    : nlohmann::json()},
  };
  // The guarantees a non-ideal key voids: Theorem 1's check then describes the model and a
  // fixed graph, not the run ("applies": false and the keys that void it).
  const GuaranteesVoided& voided = diagnostics.voided;
  if (!voided.theorem1.empty()) {
    out["theorem1"]["applies"] = false;
    out["theorem1"]["voided_by"] = voided.theorem1;
  }
  if (!voided.theorem2.empty()) {
    out["theorem2"] = {{"applies", false}, {"voided_by", voided.theorem2}};
  }
  if (diagnostics.switching) out["switching"] = SwitchingToJson(*diagnostics.switching);
  return out;
}

}  // namespace guk
