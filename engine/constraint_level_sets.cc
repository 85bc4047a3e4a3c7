#include "engine/constraint_level_sets.h"

#include <cctype>
#include <cmath>
#include <set>
#include <stdexcept>

#include "engine/user_constraints.h"

namespace guk {

namespace {

bool ReadsOnlyOwnPosition(const CompiledConstraint& c) {
  if (c.kind != ConstraintKind::kInterval || !c.expression) return false;
  for (const StateExpression::Variable& v : c.expression->variables()) {
    if (v.robot >= 0 || v.coordinate > 1) return false;
  }
  return true;
}

// Where g crosses `level` on the edge from a (value ga) to b (value gb), or false.
bool Crossing(double ga, double gb, double level, double ax, double ay, double bx, double by,
              double& x, double& y) {
  if (!std::isfinite(ga) || !std::isfinite(gb)) return false;
  if ((ga < level) == (gb < level)) return false;
  const double s = (level - ga) / (gb - ga);
  x = ax + s * (bx - ax);
  y = ay + s * (by - ay);
  return true;
}

// Marching squares over the sampled g (row j, column i at g[j·nx + i]): in each cell the edges
// that the level crosses, joined in pairs (a saddle's four crossings as two segments, the pairing
// by the order around the cell).
std::vector<std::array<double, 4>> Trace(const std::vector<double>& g, const PlaneGrid& grid,
                                         double level) {
  std::vector<std::array<double, 4>> segments;
  const double dx = (grid.x1 - grid.x0) / (grid.nx - 1);
  const double dy = (grid.y1 - grid.y0) / (grid.ny - 1);
  for (int j = 0; j + 1 < grid.ny; ++j) {
    for (int i = 0; i + 1 < grid.nx; ++i) {
      const double x0 = grid.x0 + i * dx, x1 = x0 + dx;
      const double y0 = grid.y0 + j * dy, y1 = y0 + dy;
      const double g00 = g[static_cast<std::size_t>(j * grid.nx + i)];
      const double g10 = g[static_cast<std::size_t>(j * grid.nx + i + 1)];
      const double g01 = g[static_cast<std::size_t>((j + 1) * grid.nx + i)];
      const double g11 = g[static_cast<std::size_t>((j + 1) * grid.nx + i + 1)];
      std::array<double, 8> points;
      int found = 0;
      const auto cross = [&](double ga, double gb, double ax, double ay, double bx, double by) {
        double x = 0, y = 0;
        if (!Crossing(ga, gb, level, ax, ay, bx, by, x, y)) return;
        points[static_cast<std::size_t>(2 * found)] = x;
        points[static_cast<std::size_t>(2 * found + 1)] = y;
        ++found;
      };
      // Around the cell: bottom, right, top, left.
      cross(g00, g10, x0, y0, x1, y0);
      cross(g10, g11, x1, y0, x1, y1);
      cross(g11, g01, x1, y1, x0, y1);
      cross(g01, g00, x0, y1, x0, y0);
      for (int k = 0; k + 1 < found; k += 2) {
        const auto p = static_cast<std::size_t>(2 * k);
        segments.push_back({points[p], points[p + 1], points[p + 2], points[p + 3]});
      }
    }
  }
  return segments;
}

}  // namespace

bool IsPlaneRegion(const Scenario& scenario, const ConstraintConfig& config) {
  if (config.kind != ConstraintKind::kInterval) return false;
  Scenario one = scenario;
  one.constraints = {config};
  const UserConstraints compiled(one);
  return ReadsOnlyOwnPosition(compiled.constraints().front());
}

bool LevelSetsMove(const Scenario& scenario) {
  std::set<std::string> timed = {"t"};
  for (const NamedSource& let : scenario.formation.lets) timed.insert(let.name);
  for (const ConstraintConfig& c : scenario.constraints) {
    if (!IsPlaneRegion(scenario, c)) continue;
    const std::string& g = c.expression;
    for (std::size_t k = 0; k < g.size();) {
      const auto word = [&](std::size_t i) {
        return i < g.size() && (std::isalnum(static_cast<unsigned char>(g[i])) || g[i] == '_');
      };
      if (!word(k)) {
        ++k;
        continue;
      }
      std::size_t end = k;
      while (word(end)) ++end;
      if (timed.contains(g.substr(k, end - k))) return true;
      k = end;
    }
  }
  return false;
}

std::vector<ConstraintLevelSet> SampleConstraintLevelSets(const Scenario& scenario, double t,
                                                          const PlaneGrid& grid) {
  if (grid.nx < 2 || grid.ny < 2) throw std::invalid_argument("a plane grid needs 2 × 2 points");
  const UserConstraints compiled(scenario);
  ExpressionSet::Scratch scratch;
  std::vector<Jet> lets;
  compiled.EvalLets(t, scratch, lets);
  std::vector<StateJet> stack(static_cast<std::size_t>(compiled.max_stack()) + 1);
  const int nodes = scenario.nodes();
  std::vector<double> q(3 * static_cast<std::size_t>(nodes), 0.0);
  const std::vector<double> q_dot(q.size(), 0.0);
  std::vector<ConstraintLevelSet> out;
  const auto& list = compiled.constraints();
  for (std::size_t k = 0; k < list.size(); ++k) {
    const CompiledConstraint& c = list[k];
    if (!ReadsOnlyOwnPosition(c)) continue;
    const int own = c.robots.empty() ? 0 : c.robots.front();
    std::vector<double> g(static_cast<std::size_t>(grid.nx) * static_cast<std::size_t>(grid.ny));
    for (int j = 0; j < grid.ny; ++j) {
      for (int i = 0; i < grid.nx; ++i) {
        q[3 * static_cast<std::size_t>(own)] = grid.x0 + (grid.x1 - grid.x0) * i / (grid.nx - 1);
        q[3 * static_cast<std::size_t>(own) + 1] =
            grid.y0 + (grid.y1 - grid.y0) * j / (grid.ny - 1);
        g[static_cast<std::size_t>(j * grid.nx + i)] =
            c.expression->Evaluate(t, q.data(), q_dot.data(), own, lets.data(), stack.data())
                .along.v;
      }
    }
    ConstraintLevelSet set{static_cast<int>(k), c.name, {}};
    const std::array<std::pair<const char*, double>, 4> bounds = {{{"outer", c.outer_lo},
                                                                   {"outer", c.outer_hi},
                                                                   {"inner", c.inner_lo},
                                                                   {"inner", c.inner_hi}}};
    for (const auto& [bound, level] : bounds) {
      if (std::isfinite(level)) set.curves.push_back({bound, level, Trace(g, grid, level)});
    }
    out.push_back(std::move(set));
  }
  return out;
}

}  // namespace guk
