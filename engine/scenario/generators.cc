// Generators (README "Scenario generators"): topologies, initial positions and formations for
// many robots, expanded to the explicit lists of DESIGN §3.

#include "engine/scenario/generators.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <initializer_list>
#include <limits>
#include <numbers>
#include <numeric>
#include <random>
#include <set>
#include <string_view>
#include <utility>

#include "engine/formation_reference.h"

namespace guk::detail {
namespace {

using nlohmann::json;

std::optional<std::string> ReadKind(const ObjectReader& r,
                                    std::initializer_list<std::string_view> kinds) {
  const json* value = r.Require("kind");
  if (value == nullptr) return std::nullopt;
  auto kind = ReadString(*value, r.PathOf("kind"), r.errors());
  if (!kind) return std::nullopt;
  std::string valid;
  for (std::string_view k : kinds) {
    if (*kind == k) return kind;
    valid += (valid.empty() ? "" : ", ") + std::string(k);
  }
  r.errors().push_back({r.PathOf("kind"), "unknown kind " + Quote(*kind) + ", valid: " + valid});
  return std::nullopt;
}

// An integer ≥ min; nullopt when absent or invalid.
std::optional<long long> ReadAtLeast(const ObjectReader& r, const char* key, long long min) {
  auto value = r.Integer(key);
  if (value && *value < min) {
    r.errors().push_back({r.PathOf(key), "must be an integer ≥ " + std::to_string(min) + ", got " +
                                             std::to_string(*value)});
    return std::nullopt;
  }
  return value;
}

// [x, y] as two numbers; `fallback` when absent.
std::optional<std::array<double, 2>> ReadPoint(const ObjectReader& r, const char* key,
                                               std::array<double, 2> fallback) {
  const json* value = r.Find(key);
  if (value == nullptr) return fallback;
  const std::string path = r.PathOf(key);
  if (!value->is_array() || value->size() != 2) {
    const std::string got =
        value->is_array() ? std::to_string(value->size()) + " entries" : Describe(*value);
    r.errors().push_back({path, "must be [x, y], got " + got});
    return std::nullopt;
  }
  auto x = ReadNumber((*value)[0], Pointer(path, 0), Bound::kAny, r.errors());
  auto y = ReadNumber((*value)[1], Pointer(path, 1), Bound::kAny, r.errors());
  if (!x || !y) return std::nullopt;
  return std::array{*x, *y};
}

// A direction [dx, dy], returned as a unit vector.
std::optional<std::array<double, 2>> ReadDirection(const ObjectReader& r) {
  auto direction = ReadPoint(r, "direction", {-1, 0});
  if (!direction) return std::nullopt;
  const double norm = std::hypot((*direction)[0], (*direction)[1]);
  if (!(norm > 0)) {
    r.errors().push_back({r.PathOf("direction"), "must not be [0, 0]"});
    return std::nullopt;
  }
  return std::array{(*direction)[0] / norm, (*direction)[1] / norm};
}

long long DefaultColumns(int followers) {
  return static_cast<long long>(std::ceil(std::sqrt(static_cast<double>(followers))));
}

std::array<double, 2> GridSlot(int i, long long columns) { return FormationGridSlot(i, columns); }

// A uniform integer in [0, bound) from the raw 64-bit stream by rejection, identical on every
// platform (std::uniform_int_distribution and std::shuffle are not specified bit for bit).
std::uint64_t UniformBelow(std::mt19937_64& rng, std::uint64_t bound) {
  constexpr std::uint64_t kMax = std::numeric_limits<std::uint64_t>::max();
  const std::uint64_t limit = kMax - kMax % bound;
  std::uint64_t x = rng();
  while (x >= limit) x = rng();
  return x % bound;
}

// The followers that hear the leader: an array of ids or "all"; [1] when absent.
std::optional<std::vector<int>> ReadLeaderIds(const ObjectReader& r, int followers) {
  const json* value = r.Find("leader");
  if (value == nullptr) return std::vector<int>{1};
  const std::string path = r.PathOf("leader");
  if (value->is_string() && *value == "all") {
    std::vector<int> all(std::max(followers, 0));
    std::iota(all.begin(), all.end(), 1);
    return all;
  }
  if (!value->is_array()) {
    r.errors().push_back(
        {path, "must be an array of follower ids or \"all\", got " + Describe(*value)});
    return std::nullopt;
  }
  std::vector<int> ids;
  bool ok = true;
  for (std::size_t i = 0; i < value->size(); ++i) {
    const std::string id_path = Pointer(path, i);
    auto id = ReadInteger((*value)[i], id_path, r.errors());
    if (!id) {
      ok = false;
    } else if (*id < 1 || (followers >= 0 && *id > followers)) {
      const std::string range = followers >= 0 ? "1.." + std::to_string(followers) : "≥ 1";
      r.errors().push_back(
          {id_path, "must be a follower id in " + range + ", got " + std::to_string(*id)});
      ok = false;
    } else if (std::find(ids.begin(), ids.end(), *id) != ids.end()) {
      r.errors().push_back({id_path, "repeats follower " + std::to_string(*id)});
      ok = false;
    } else {
      ids.push_back(static_cast<int>(*id));
    }
  }
  if (!ok) return std::nullopt;
  return ids;
}

// Random spanning tree: the leader's listeners first, then the other followers in a seeded
// Fisher–Yates order; each of those hears a uniformly chosen node earlier in the order.
void AddTree(const std::vector<int>& leader_ids, int followers, std::uint64_t seed,
             std::set<std::pair<int, int>>& pairs) {
  std::vector<int> rest;
  for (int id = 1; id <= followers; ++id) {
    if (std::find(leader_ids.begin(), leader_ids.end(), id) == leader_ids.end()) {
      rest.push_back(id);
    }
  }
  std::mt19937_64 rng(seed);
  for (std::size_t k = rest.size(); k > 1; --k) {
    std::swap(rest[k - 1], rest[UniformBelow(rng, k)]);
  }
  std::vector<int> order = leader_ids;
  order.insert(order.end(), rest.begin(), rest.end());
  for (std::size_t p = std::max<std::size_t>(leader_ids.size(), 1); p < order.size(); ++p) {
    pairs.emplace(order[p], order[UniformBelow(rng, p)]);
  }
}

bool IsPlainNumber(const std::string& source) {
  return !source.empty() && std::all_of(source.begin(), source.end(), [](char c) {
    return std::isdigit(static_cast<unsigned char>(c)) || c == '.';
  });
}

// An expression as an operand of * or +: names and plain numbers as they are, anything else
// in parentheses.
std::string Operand(const std::string& source) {
  const bool name = !source.empty() &&
                    (std::isalpha(static_cast<unsigned char>(source[0])) || source[0] == '_') &&
                    std::all_of(source.begin(), source.end(), [](char c) {
                      return std::isalnum(static_cast<unsigned char>(c)) || c == '_';
                    });
  return name || IsPlainNumber(source) ? source : "(" + source + ")";
}

// c·s as text: "0", "s", "-s", "2*s", "-0.5*(a+b)"; a plain number s is multiplied out
// (References::Evaluate computes the same in closed form).
std::string Scaled(double c, const std::string& s) {
  if (auto value = PlainNumber(s)) return FormatNumber(c * *value);
  if (c == 0) return "0";
  if (c == 1) return Operand(s);
  if (c == -1) return std::string("-").append(Operand(s));
  return FormatNumber(c) + "*" + Operand(s);
}

// 2π(i−1)/n as a reduced multiple of pi: "", "pi/2", "pi", "3*pi/2".
std::string CircleOffset(int i, int followers) {
  const auto [p, q] = CircleOffsetFraction(i, followers);
  if (p == 0) return "";
  std::string text = p == 1 ? "pi" : std::to_string(p) + "*pi";
  if (q != 1) text += "/" + std::to_string(q);
  return text;
}

}  // namespace

std::optional<GeneratedTopology> ExpandTopologyGenerator(const json& generator,
                                                         const std::string& path, int followers,
                                                         Errors& errors) {
  if (!ExpectObject(generator, path, "{\"kind\": …}", errors)) return std::nullopt;
  const std::size_t errors_before = errors.size();
  ObjectReader r(generator, path, errors);
  r.RejectUnknownKeys({"kind", "weight", "leader", "leader_weight", "bidirectional", "seed"});
  auto kind = ReadKind(r, {"ring", "chain", "star", "tree"});
  const double weight = r.Number("weight", Bound::kPositive).value_or(1);
  const double leader_weight = r.Number("leader_weight", Bound::kPositive).value_or(1);
  const bool bidirectional = r.Bool("bidirectional").value_or(false);
  const auto seed = ReadAtLeast(r, "seed", 0).value_or(0);
  auto leader_ids = ReadLeaderIds(r, followers);
  if (errors.size() != errors_before || followers < 1) return std::nullopt;

  std::set<std::pair<int, int>> pairs;  // (to, from): sorted as the edges come out
  if (*kind == "chain" || *kind == "ring") {
    for (int i = 2; i <= followers; ++i) pairs.emplace(i, i - 1);
    if (*kind == "ring" && followers >= 2) pairs.emplace(1, followers);
  } else if (*kind == "star") {
    for (int i = 2; i <= followers; ++i) pairs.emplace(i, 1);
  } else {
    AddTree(*leader_ids, followers, static_cast<std::uint64_t>(seed), pairs);
  }
  if (bidirectional) {
    const std::set<std::pair<int, int>> forward = pairs;
    for (const auto& [to, from] : forward) pairs.emplace(from, to);
  }
  GeneratedTopology out;
  for (const auto& [to, from] : pairs) out.edges.push_back({from, to, weight});
  for (int id : *leader_ids) out.leader_links.push_back({id, leader_weight});
  return out;
}

std::optional<std::vector<RobotInitial>> ExpandRobotsGenerator(const json& generator,
                                                               const std::string& path,
                                                               const RobotParams& params,
                                                               int max_robots, Errors& errors) {
  if (!ExpectObject(generator, path, "{\"kind\": …}", errors)) return std::nullopt;
  const std::size_t errors_before = errors.size();
  ObjectReader r(generator, path, errors);
  r.RejectUnknownKeys({"kind", "followers", "origin", "theta", "spacing", "direction", "columns",
                       "radius", "phase"});
  auto kind = ReadKind(r, {"line", "grid", "circle"});
  std::optional<long long> followers;
  if (r.Require("followers") != nullptr) followers = ReadAtLeast(r, "followers", 1);
  if (followers && *followers >= max_robots) {  // the leader makes one more
    errors.push_back({r.PathOf("followers"), "asks for " + std::to_string(*followers + 1) +
                                                 " robots with the leader, the limit is " +
                                                 std::to_string(max_robots)});
  }
  auto origin = ReadPoint(r, "origin", {0, 0});
  const double theta = r.Number("theta").value_or(0);
  double spacing = 1;
  std::optional<std::array<double, 2>> direction;
  std::optional<long long> columns;
  std::optional<double> radius;
  double phase = 0;
  if (kind == "line" || kind == "grid") {
    spacing = r.Number("spacing", Bound::kPositive).value_or(1);
  }
  if (kind == "line") direction = ReadDirection(r);
  if (kind == "grid") columns = ReadAtLeast(r, "columns", 1);
  if (kind == "circle") {
    radius = r.RequiredNumber("radius", Bound::kPositive);
    phase = r.Number("phase").value_or(0);
  }
  if (errors.size() != errors_before) return std::nullopt;

  const int n = static_cast<int>(*followers);
  if (!columns) columns = DefaultColumns(n);
  std::vector<RobotInitial> robots(n);
  for (int i = 1; i <= n; ++i) {
    std::array<double, 2> offset;
    if (*kind == "line") {
      offset = {i * spacing * (*direction)[0], i * spacing * (*direction)[1]};
    } else if (*kind == "grid") {
      const auto slot = GridSlot(i, *columns);
      offset = {slot[0] * spacing, slot[1] * spacing};
    } else {
      // The formation circle's convention (x = R sin φ, y = R cos φ), so both agree at t = 0.
      const double angle = phase + 2 * std::numbers::pi * (i - 1) / n;
      offset = {*radius * std::sin(angle), *radius * std::cos(angle)};
    }
    RobotInitial& robot = robots[i - 1];
    robot.x = (*origin)[0] + offset[0];
    robot.y = (*origin)[1] + offset[1];
    robot.theta = theta;
    robot.params = params;
  }
  return robots;
}

std::optional<GeneratedFormation> ExpandFormationGenerator(const json& generator,
                                                           const std::string& path, int followers,
                                                           Errors& errors) {
  if (!ExpectObject(generator, path, "{\"kind\": …}", errors)) return std::nullopt;
  const std::size_t errors_before = errors.size();
  ObjectReader r(generator, path, errors);
  r.RejectUnknownKeys(
      {"kind", "radius", "angular_velocity", "phase", "spacing", "direction", "columns", "theta"});
  GeneratedFormation out;
  FormationGenerator& g = out.generator;
  auto expression = [&](const char* key, std::string& field) {
    auto source = r.Expression(key);
    if (source) {
      out.sources.push_back({key, *source, r.PathOf(key)});
      field = *source;
    }
  };
  auto kind = ReadKind(r, {"circle", "line", "grid"});
  std::optional<std::array<double, 2>> direction;
  std::optional<long long> columns;
  if (kind == "circle") {
    g.shape = FormationShape::kCircle;
    if (r.Require("radius") != nullptr) expression("radius", g.radius);
    expression("angular_velocity", g.angular_velocity);
    expression("phase", g.phase);
  } else if (kind) {
    g.shape = *kind == "line" ? FormationShape::kLine : FormationShape::kGrid;
    expression("spacing", g.spacing);
    expression("theta", g.theta);
    if (*kind == "line") direction = ReadDirection(r);
    if (*kind == "grid") columns = ReadAtLeast(r, "columns", 1);
  }
  if (errors.size() != errors_before || followers < 1) return std::nullopt;
  g.followers = followers;
  if (direction) g.direction = *direction;
  g.columns = columns ? *columns : DefaultColumns(followers);
  g.path = path;
  return out;
}

std::vector<std::array<std::string, 3>> FormationGeneratorText(const FormationGenerator& g) {
  std::vector<std::array<std::string, 3>> h;
  h.reserve(static_cast<std::size_t>(std::max(g.followers, 0)));
  for (int i = 1; i <= g.followers; ++i) {
    if (g.shape == FormationShape::kCircle) {
      // φ_i = ω t + phase + 2π(i−1)/n; h_i = (R sin φ_i, R cos φ_i, φ_i) as in Fig. 3.
      std::string angle;
      auto term = [&](const std::string& text) {
        if (!text.empty()) angle += (angle.empty() ? "" : " + ") + text;
      };
      if (g.angular_velocity != "0") term(Operand(g.angular_velocity) + "*t");
      if (g.phase != "0") term(Operand(g.phase));
      term(CircleOffset(i, g.followers));
      if (angle.empty()) angle = "0";
      const std::string r_text = Operand(g.radius);
      h.push_back({r_text + "*sin(" + angle + ")", r_text + "*cos(" + angle + ")", angle});
    } else if (g.shape == FormationShape::kLine) {
      h.push_back(
          {Scaled(i * g.direction[0], g.spacing), Scaled(i * g.direction[1], g.spacing), g.theta});
    } else {
      const auto slot = GridSlot(i, g.columns);
      h.push_back({Scaled(slot[0], g.spacing), Scaled(slot[1], g.spacing), g.theta});
    }
  }
  return h;
}

std::vector<std::array<std::string, 3>> ExplicitFormationH(const FormationConfig& formation) {
  return formation.generator ? FormationGeneratorText(*formation.generator) : formation.h;
}

}  // namespace guk::detail
