// The `topology` section of a scenario: a_ij edges, b_i0 leader links (or a generator) and the
// spanning-tree condition of §4.

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <utility>

#include "engine/expr/condition.h"
#include "engine/graph.h"
#include "engine/scenario/generators.h"
#include "engine/scenario/sections.h"

namespace guk::detail {
namespace {

using nlohmann::json;

class TopologyReader {
 public:
  TopologyReader(int followers, Scenario& scenario, Errors& errors)
      : followers_(followers), scenario_(scenario), errors_(errors) {}

  void Read(const json& topology) {
    const std::size_t errors_before = errors_.size();
    ObjectReader r(topology, "/topology", errors_);
    r.RejectUnknownKeys({"edges", "leader", "generator"});
    if (const json* generator = r.Find("generator")) {
      for (const char* key : {"edges", "leader"}) {
        if (r.Find(key) != nullptr) {
          errors_.push_back({r.PathOf(key), "cannot be given together with /topology/generator"});
        }
      }
      const std::string path = r.PathOf("generator");
      auto lists = ExpandTopologyGenerator(*generator, path, followers_, errors_);
      if (lists) {
        scenario_.edges = std::move(lists->edges);
        scenario_.leader_links = std::move(lists->leader_links);
      }
      edge_path_ = [path](std::size_t) { return path + "/weight"; };
      link_path_ = [path](std::size_t) { return path + "/leader_weight"; };
    } else {
      ReadEdges(r);
      ReadLeaderLinks(r);
      const auto given = [](const std::vector<std::string>& active) {
        return std::any_of(active.begin(), active.end(),
                           [](const std::string& a) { return !a.empty(); });
      };
      if (given(edge_active_) || given(link_active_)) {
        scenario_.edge_active = std::move(edge_active_);
        scenario_.leader_link_active = std::move(link_active_);
      }
      // With no error, entry k of each list is the document's entry k.
      edge_path_ = [](std::size_t k) { return Pointer("/topology/edges", k) + "/weight"; };
      link_path_ = [](std::size_t k) { return Pointer("/topology/leader", k) + "/weight"; };
    }
    if (errors_.size() == errors_before && followers_ >= 1) CheckWeightSums();
    if (errors_.size() == errors_before && followers_ >= 1) CheckSpanningTree();
  }

 private:
  // `from` is a node id 0..n; `to` and leader links name a follower 1..n.
  std::optional<int> ReadNode(const ObjectReader& r, const char* key, bool follower) {
    const json* value = r.Require(key);
    if (value == nullptr) return std::nullopt;
    auto id = ReadInteger(*value, r.PathOf(key), errors_);
    if (!id) return std::nullopt;
    const long long lo = follower ? 1 : 0;
    const bool known = followers_ >= 0;
    if (*id >= lo && (!known || *id <= followers_)) return static_cast<int>(*id);
    const std::string range =
        known ? std::to_string(lo) + ".." + std::to_string(followers_) : "≥ " + std::to_string(lo);
    std::string message;
    if (follower && *id == 0) {
      message = "is 0, but the leader hears nobody: to must be a follower id in " + range;
    } else {
      message = std::string(follower ? "must be a follower id in " : "must be a node id in ") +
                range + ", got " + std::to_string(*id);
    }
    errors_.push_back({r.PathOf(key), message});
    return std::nullopt;
  }

  // `active`: a condition in t (engine/expr/condition.h); "" (always) when absent or in error.
  std::string ReadActive(const ObjectReader& r) {
    const json* value = r.Find("active");
    if (value == nullptr) return "";
    const std::string path = r.PathOf("active");
    if (!value->is_string()) {
      errors_.push_back({path, "must be a condition in t as a string, such as \"t < 100\", got " +
                                   Describe(*value)});
      return "";
    }
    const std::string source = value->get<std::string>();
    try {
      CheckCondition(source, path);
    } catch (const ExprError& e) {
      errors_.push_back({path, e.message()});
      return "";
    }
    return source;
  }

  void ReadEdges(const ObjectReader& topology) {
    const json* edges = topology.Find("edges");
    if (edges == nullptr) return;
    const std::string path = topology.PathOf("edges");
    if (!edges->is_array()) {
      errors_.push_back({path, "must be an array of {from, to, weight}, got " + Describe(*edges)});
      return;
    }
    std::map<std::pair<int, int>, std::size_t> seen;  // (from, to) → first index
    for (std::size_t i = 0; i < edges->size(); ++i) {
      const std::string edge_path = Pointer(path, i);
      if (!ExpectObject((*edges)[i], edge_path, "{from, to, weight}", errors_)) continue;
      ObjectReader e((*edges)[i], edge_path, errors_);
      e.RejectUnknownKeys({"from", "to", "weight", "active"});
      auto from = ReadNode(e, "from", false);
      auto to = ReadNode(e, "to", true);
      auto weight = e.RequiredNumber("weight", Bound::kPositive);
      std::string active = ReadActive(e);
      if (!from || !to) continue;
      if (*from == *to) {
        errors_.push_back({e.PathOf("to"), "is " + std::to_string(*to) +
                                               ", the same as from: a robot does not hear itself"});
        continue;
      }
      auto [it, inserted] = seen.emplace(std::pair{*from, *to}, i);
      if (!inserted) {
        errors_.push_back({edge_path, "repeats the pair from " + std::to_string(*from) + " to " +
                                          std::to_string(*to) + " of " +
                                          Pointer(path, it->second)});
        continue;
      }
      scenario_.edges.push_back({*from, *to, weight.value_or(0)});
      edge_active_.push_back(std::move(active));
    }
  }

  void ReadLeaderLinks(const ObjectReader& topology) {
    const json* links = topology.Find("leader");
    if (links == nullptr) return;
    const std::string path = topology.PathOf("leader");
    if (!links->is_array()) {
      errors_.push_back({path, "must be an array of {to, weight}, got " + Describe(*links)});
      return;
    }
    std::map<int, std::size_t> seen;  // to → first index
    for (std::size_t i = 0; i < links->size(); ++i) {
      const std::string link_path = Pointer(path, i);
      if (!ExpectObject((*links)[i], link_path, "{to, weight}", errors_)) continue;
      ObjectReader l((*links)[i], link_path, errors_);
      l.RejectUnknownKeys({"to", "weight", "active"});
      auto to = ReadNode(l, "to", true);
      auto weight = l.RequiredNumber("weight", Bound::kPositive);
      std::string active = ReadActive(l);
      if (!to) continue;
      auto [it, inserted] = seen.emplace(*to, i);
      if (!inserted) {
        errors_.push_back({link_path, "repeats the link to " + std::to_string(*to) + " of " +
                                          Pointer(path, it->second)});
        continue;
      }
      scenario_.leader_links.push_back({*to, weight.value_or(0)});
      link_active_.push_back(std::move(active));
    }
  }

  // L̄'s diagonal l̄_ii = Σ_j a_ij + b_i0 and its column sums η_j (29), which hold what robot j is
  // heard with, must be doubles: a sum that overflows to +∞ turns L̄, its spectrum and every
  // product with it into ∞ and NaN. The entry at which a sum first overflows is the error.
  void CheckWeightSums() {
    std::vector<double> heard(followers_ + 1, 0.0), heard_from(followers_ + 1, 0.0);
    const auto add = [&](int to, int from, double weight, const std::string& path) {
      heard[to] += weight;
      heard_from[from] += weight;
      std::string what;
      if (!std::isfinite(heard[to])) {
        what = "the weights robot " + std::to_string(to) + " hears add up to more than " +
               "the largest double, so l̄_ii = Σ_j a_ij + b_i0 of i = " + std::to_string(to) +
               " overflows to +∞";
      } else if (!std::isfinite(heard_from[from])) {
        what = "the weights robot " + std::to_string(from) + " is heard with add up to more " +
               "than the largest double, so η_j = Σ_i l̄_ij (29) of j = " + std::to_string(from) +
               " overflows";
      } else {
        return true;
      }
      errors_.push_back({path, what + "; neither the spectrum of L̄ nor the dynamics can be " +
                                   "computed (weights here must sum to at most " +
                                   FormatNumber(kLargestDouble) + ")"});
      return false;
    };
    for (std::size_t k = 0; k < scenario_.edges.size(); ++k) {
      const Edge& edge = scenario_.edges[k];
      if (!add(edge.to, edge.from, edge.weight, edge_path_(k))) return;
    }
    for (std::size_t k = 0; k < scenario_.leader_links.size(); ++k) {
      const LeaderLink& link = scenario_.leader_links[k];
      if (!add(link.to, 0, link.weight, link_path_(k))) return;
    }
  }

  void CheckSpanningTree() {
    const Graph graph = BuildGraph(followers_ + 1, scenario_.edges, scenario_.leader_links);
    const std::vector<int> unreachable = UnreachableFromLeader(graph);
    if (unreachable.empty()) return;
    std::string list;
    for (int node : unreachable) list += (list.empty() ? "" : ", ") + std::to_string(node);
    const bool one = unreachable.size() == 1;
    errors_.push_back({"/topology", std::string("no spanning tree rooted at the leader: ") +
                                        (one ? "node " : "nodes ") + list + (one ? " is" : " are") +
                                        " unreachable"});
  }

  static constexpr double kLargestDouble = std::numeric_limits<double>::max();

  int followers_;
  Scenario& scenario_;
  Errors& errors_;
  // The JSON pointer of the weight of entry k of scenario_.edges and scenario_.leader_links.
  std::function<std::string(std::size_t)> edge_path_, link_path_;
  // The `active` of each entry read, "" where it has none.
  std::vector<std::string> edge_active_, link_active_;
};

}  // namespace

void ReadTopology(const json& topology, int followers, Scenario& scenario, Errors& errors) {
  TopologyReader(followers, scenario, errors).Read(topology);
}

}  // namespace guk::detail
