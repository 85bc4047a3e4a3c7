#include "engine/diagnostics.h"

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "engine/formation_extent.h"
#include "engine/graph.h"
#include "engine/graph_spectrum.h"
#include "engine/guarantees.h"
#include "engine/region_geometry.h"
#include "engine/user_constraints_dense.h"

namespace guk {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// "1, 3, 4" (the first ten, then "and K more").
std::string NodeList(const std::vector<int>& nodes) {
  constexpr std::size_t kShown = 10;
  std::ostringstream out;
  for (std::size_t k = 0; k < nodes.size() && k < kShown; ++k) out << (k ? ", " : "") << nodes[k];
  if (nodes.size() > kShown) out << " and " << nodes.size() - kShown << " more";
  return out.str();
}

std::string Number(double value) {
  std::ostringstream out;
  out.precision(6);
  out << value;
  return out.str();
}

std::string Complex(std::complex<double> value) {
  return Number(value.real()) + (value.imag() < 0 ? " - " : " + ") +
         Number(std::abs(value.imag())) + "i";
}

// Why the spectrum is not reported (graph_spectrum.h).
std::string SpectrumWarning(const LaplacianBarSpectrum& spectrum) {
  constexpr const char* kNotChecked = "; Theorem 1 and the slowest root are not checked";
  if (!spectrum.precision_loss) {
    return "spectrum not computed: a strongly connected block of " +
           std::to_string(spectrum.largest_block) + " nodes exceeds " +
           std::to_string(kMaxSpectrumBlock) + " (dense eigenvalues are O(s³))" + kNotChecked;
  }
  const SpectrumPrecisionLoss& loss = *spectrum.precision_loss;
  const std::string block = "the strongly connected block of robots " + NodeList(loss.nodes) +
                            " (weights heard " + Number(loss.min_weight) + " to " +
                            Number(loss.max_weight) + ")";
  if (!loss.converged) {
    return "spectrum not computed: the eigenvalue iteration did not converge on " + block +
           kNotChecked;
  }
  return "spectrum not resolved in double precision: on " + block +
         " the eigen-decomposition's rounding s·ε·‖B‖_F = " + Number(loss.rounding) + " exceeds " +
         Number(kSpectrumRelativeAccuracy) + " × |λ + 1| for its eigenvalue λ ≈ " +
         Complex(loss.eigenvalue) +
         ", so the eigenvalues are not reported; keep the weights of one block within fewer "
         "orders of magnitude" +
         kNotChecked;
}

void CheckRegion(const Scenario& scenario, Diagnostics& out) {
  if (!scenario.region) return;
  const RegionConfig& region = *scenario.region;
  std::vector<int> outside_outer, outside_inner;
  for (int i = 0; i < scenario.nodes(); ++i) {
    const RobotInitial& robot = scenario.robots[i];
    if (!InsideOuterBox(region.outer, robot.x, robot.y)) outside_outer.push_back(i);
    if (!region.inner.Contains(robot.x, robot.y)) outside_inner.push_back(i);
  }
  out.initial_inside_region = outside_outer.empty();

  if (!region.enforce) {
    out.warnings.push_back(
        "region not enforced: its boundaries are drawn and breaches measured, but no region "
        "force acts");
  }
  if (!outside_outer.empty()) {
    out.warnings.push_back("robot(s) " + NodeList(outside_outer) + " start outside the outer box" +
                           (region.enforce ? ": the run ends breached at t = 0" : ""));
  }
  if (region.enforce && !outside_inner.empty()) {
    out.warnings.push_back("robot(s) " + NodeList(outside_inner) +
                           " start outside the inner box: the region force acts from t = 0");
  }
}

}  // namespace

void FillGraphFacts(const Graph& graph, std::optional<GainsUsed> gains, Diagnostics& out) {
  out.unreachable = UnreachableFromLeader(graph);
  out.spanning_tree = out.unreachable.empty();

  // Exact from the structure for any positive weights, O(n + edges) (graph.h).
  const int rank = StructuralRankLaplacianBar(graph);
  out.rank_A = 3 * rank;                              // A = L̄ ⊗ I₃
  out.null_space_dim = 3 * graph.nodes - out.rank_A;  // dof − rank A
  if (out.null_space_dim == 0) {
    out.warnings.push_back(
        "A = L̄ ⊗ I₃ has full rank: no null space is left, so a region force cannot act "
        "without breaking the formation (§3.2 Remark)");
  }

  std::vector<std::complex<double>> followers;
  const LaplacianBarSpectrum spectrum = SpectrumLaplacianBar(graph);
  const bool dense = spectrum.resolved();
  if (dense) {
    out.eigenvalues = spectrum.eigenvalues;
    followers.assign(out.eigenvalues.begin() + 1, out.eigenvalues.end());
    out.theorem1.bound = Theorem1Bound(followers);
  } else {
    out.eigenvalues.clear();
    out.theorem1.bound = kNaN;
    out.warnings.push_back(SpectrumWarning(spectrum));
  }

  out.slowest_root = {kNaN, kNaN};
  out.theorem1.satisfied = false;
  if (!gains) return;
  out.theorem1.ratio = gains->alpha * gains->alpha / gains->beta;  // α²/β (43)
  if (!dense) return;
  out.theorem1.satisfied = out.theorem1.ratio > out.theorem1.bound;
  out.slowest_root = SlowestRoot(followers, gains->alpha, gains->beta);
  if (!out.theorem1.satisfied) {
    out.warnings.push_back("Theorem 1 not satisfied: α²/β = " + Number(out.theorem1.ratio) +
                           " <= bound " + Number(out.theorem1.bound) + " (margin " +
                           Number(out.theorem1.margin()) +
                           "); the formation error does not converge (slowest root " +
                           Complex(out.slowest_root) + ")");
  }
}

Diagnostics Diagnose(const Scenario& scenario) {
  Diagnostics out;
  out.valid = true;
  if (scenario.robots.empty()) {
    out.valid = false;
    out.errors.push_back({"/robots/initial", "needs at least the leader, got no robot"});
    return out;
  }
  Graph graph;
  try {
    graph = BuildGraph(scenario.nodes(), scenario.edges, scenario.leader_links);
  } catch (const std::invalid_argument& error) {
    out.valid = false;
    out.errors.push_back({"/topology", error.what()});
    return out;
  }

  FillGraphFacts(graph, GainsUsed{scenario.gains.alpha, scenario.gains.beta}, out);
  if (!out.spanning_tree) {
    out.valid = false;
    out.errors.push_back({"/topology", "no spanning tree rooted at the leader: node(s) " +
                                           NodeList(out.unreachable) +
                                           " hear it neither directly nor through others"});
  }
  CheckRegion(scenario, out);
  for (std::string& lost : GuaranteesLost(scenario)) out.warnings.push_back(std::move(lost));
  out.voided = CalcGuaranteesVoided(scenario);
  if (out.valid) FillSwitchingFacts(scenario, out);
  if (out.valid) {
    if (std::string fit = FormationFitWarning(scenario); !fit.empty()) {
      out.warnings.push_back(std::move(fit));
    }
    for (std::string& warning : ConstraintNullSpaceWarnings(scenario)) {
      out.warnings.push_back(std::move(warning));
    }
  }
  return out;
}

}  // namespace guk
