// The spectrum of L̄ by strongly connected components against exact values: a block of one
// node gives its diagonal entry bit for bit, rings give (1 + b) − ω^k with ω = e^{2πi/k}.

#include "engine/graph_spectrum.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "engine/diagnostics.h"
#include "engine/graph.h"
#include "engine/graph_components.h"
#include "engine/scenario/diagnostics_json.h"

namespace guk {
namespace {

using Complex = std::complex<double>;

std::vector<Complex> Followers(const LaplacianBarSpectrum& spectrum) {
  return {spectrum.eigenvalues.begin() + 1, spectrum.eigenvalues.end()};
}

// The follower diagonal l̄_ii sorted: the exact spectrum of an acyclic follower graph.
std::vector<Complex> SortedDegrees(const Graph& graph) {
  std::vector<double> degrees(graph.degree.begin() + 1, graph.degree.end());
  std::sort(degrees.begin(), degrees.end());
  return {degrees.begin(), degrees.end()};
}

TEST(GraphComponentsTest, AChainOfAHundredThousandIsOneComponentPerNodeWithoutRecursion) {
  constexpr int kNodes = 100001;
  std::vector<Edge> edges;
  for (int i = 2; i < kNodes; ++i) edges.push_back({i - 1, i, 1.0});
  const Graph graph = BuildGraph(kNodes, edges, {{1, 1.0}});
  const GraphComponents components = StronglyConnectedComponents(graph);
  EXPECT_EQ(components.count(), kNodes);
  EXPECT_EQ(components.component[0], 0);  // the leader hears nobody: it comes first
  // Reverse topological order: a node's component comes after the one it hears.
  for (int i = 1; i < kNodes; ++i) EXPECT_GT(components.component[i], components.component[i - 1]);
}

TEST(GraphComponentsTest, ARingWithATailIsOneComponentPlusSingletons) {
  // 1 hears the leader, 2 → 3 → 4 → 2 is a ring hearing 1, 5 hears the ring.
  const Graph graph =
      BuildGraph(6, {{1, 2, 1.0}, {2, 3, 1.0}, {3, 4, 1.0}, {4, 2, 1.0}, {3, 5, 1.0}}, {{1, 1.0}});
  const GraphComponents components = StronglyConnectedComponents(graph);
  ASSERT_EQ(components.count(), 4);
  EXPECT_EQ(components.component[2], components.component[3]);
  EXPECT_EQ(components.component[3], components.component[4]);
  const int ring = components.component[2];
  EXPECT_EQ(components.size(ring), 3);
  EXPECT_EQ(std::vector<int>(components.members.begin() + components.start[ring],
                             components.members.begin() + components.start[ring + 1]),
            (std::vector<int>{2, 3, 4}));
  EXPECT_LT(components.component[1], ring);
  EXPECT_GT(components.component[5], ring);
}

TEST(GraphSpectrumTest, AChainOfAHundredThousandHasEveryFollowerEigenvalueExactlyItsWeight) {
  constexpr int kNodes = 100001;
  std::vector<Edge> edges;
  for (int i = 2; i < kNodes; ++i) edges.push_back({i - 1, i, 0.7});
  const LaplacianBarSpectrum spectrum = SpectrumLaplacianBar(BuildGraph(kNodes, edges, {{1, 0.7}}));
  ASSERT_TRUE(spectrum.computed());
  EXPECT_EQ(spectrum.largest_block, 1);
  ASSERT_EQ(spectrum.eigenvalues.size(), static_cast<std::size_t>(kNodes));
  EXPECT_EQ(spectrum.eigenvalues[0], Complex(0, 0));
  for (const Complex& lambda : Followers(spectrum)) ASSERT_EQ(lambda, Complex(0.7, 0));
  EXPECT_EQ(Theorem1Bound(Followers(spectrum)), 0.0);
}

TEST(GraphSpectrumTest, RandomTreesHaveTheirDiagonalAsSpectrumExactly) {
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> weight(0.1, 3.0);
  for (int trial = 0; trial < 20; ++trial) {
    const int nodes = 2 + trial * 37;
    std::vector<Edge> edges;
    std::vector<LeaderLink> links{{1, weight(rng)}};
    for (int i = 2; i < nodes; ++i) {
      const int parent = std::uniform_int_distribution<int>(0, i - 1)(rng);
      if (parent == 0) {
        links.push_back({i, weight(rng)});
      } else {
        edges.push_back({parent, i, weight(rng)});
      }
    }
    const Graph graph = BuildGraph(nodes, edges, links);
    const LaplacianBarSpectrum spectrum = SpectrumLaplacianBar(graph);
    EXPECT_EQ(Followers(spectrum), SortedDegrees(graph)) << "trial " << trial;
  }
}

TEST(GraphSpectrumTest, AStarHasTheLeaderWeightsAsSpectrum) {
  const Graph graph = BuildGraph(5, {}, {{1, 0.3}, {2, 2.5}, {3, 0.3}, {4, 1.1}});
  EXPECT_EQ(Followers(SpectrumLaplacianBar(graph)),
            (std::vector<Complex>{{0.3, 0}, {0.3, 0}, {1.1, 0}, {2.5, 0}}));
}

TEST(GraphSpectrumTest, ADagWithRepeatedEigenvaluesIsExactWhereADenseSolverIsNot) {
  // Every follower hears every earlier node with weight 1/i (so l̄_ii = 1 for all): L̄'s follower
  // block is unit lower triangular with one Jordan block of size n, the worst case for a dense
  // solver (its eigenvalues scatter by ~eps^(1/n)).
  constexpr int kNodes = 40;
  std::vector<Edge> edges;
  std::vector<LeaderLink> links;
  for (int i = 1; i < kNodes; ++i) {
    links.push_back({i, 1.0 / i});
    for (int j = 1; j < i; ++j) edges.push_back({j, i, 1.0 / i});
  }
  const Graph graph = BuildGraph(kNodes, edges, links);
  const LaplacianBarSpectrum spectrum = SpectrumLaplacianBar(graph);
  ASSERT_EQ(spectrum.eigenvalues.size(), static_cast<std::size_t>(kNodes));
  for (const Complex& lambda : Followers(spectrum)) EXPECT_NEAR(lambda.real(), 1.0, 1e-15);
  for (const Complex& lambda : Followers(spectrum)) EXPECT_EQ(lambda.imag(), 0.0);
  EXPECT_EQ(Theorem1Bound(Followers(spectrum)), 0.0);

  // The dense route on the whole matrix, for contrast: visibly off.
  const Eigen::VectorXcd dense =
      Eigen::EigenSolver<Eigen::MatrixXd>(LaplacianBar(graph), false).eigenvalues();
  double worst = 0;
  for (int k = 0; k < dense.size(); ++k) {
    if (std::abs(dense[k]) > 0.5) worst = std::max(worst, std::abs(dense[k] - 1.0));
  }
  EXPECT_GT(worst, 1e-3);
}

TEST(GraphSpectrumTest, RingsEmbeddedInADagHaveTheirClosedFormEigenvalues) {
  // Node 1 hears the leader; ring A (2..6, k = 5) and ring B (7..9, k = 3), each node hearing its
  // ring predecessor with weight 1 and node 1 with weight b; node 10 hears rings A and B. A ring
  // block is (1 + b) I − C with C the cyclic shift: eigenvalues (1 + b) − e^{2πij/k}.
  std::vector<Edge> edges;
  auto ring = [&](int first, int k, double b) {
    for (int a = 0; a < k; ++a) {
      const int i = first + a;
      edges.push_back({a == 0 ? first + k - 1 : i - 1, i, 1.0});
      edges.push_back({1, i, b});
    }
  };
  ring(2, 5, 0.5);
  ring(7, 3, 2.0);
  edges.push_back({4, 10, 0.25});
  edges.push_back({8, 10, 0.5});
  const Graph graph = BuildGraph(11, edges, {{1, 1.5}});
  const LaplacianBarSpectrum spectrum = SpectrumLaplacianBar(graph);
  EXPECT_EQ(spectrum.largest_block, 5);

  std::vector<Complex> expected{{1.5, 0}, {0.75, 0}};  // the singletons 1 and 10
  for (int j = 0; j < 5; ++j)
    expected.push_back(1.5 - std::polar(1.0, 2 * std::numbers::pi * j / 5));
  for (int j = 0; j < 3; ++j)
    expected.push_back(3.0 - std::polar(1.0, 2 * std::numbers::pi * j / 3));
  const std::vector<Complex> got = Followers(spectrum);
  ASSERT_EQ(got.size(), expected.size());
  // Each expected value has a computed one within 1e-13 (matched greedily: all are distinct).
  std::vector<char> used(got.size(), 0);
  for (const Complex& want : expected) {
    std::size_t best = got.size();
    for (std::size_t k = 0; k < got.size(); ++k) {
      if (!used[k] &&
          (best == got.size() || std::abs(got[k] - want) < std::abs(got[best] - want))) {
        best = k;
      }
    }
    ASSERT_LT(best, got.size());
    EXPECT_LT(std::abs(got[best] - want), 1e-13) << "λ = " << want;
    used[best] = 1;
  }
  // The singletons are exact, not merely close.
  EXPECT_NE(std::find(got.begin(), got.end(), Complex(0.75, 0)), got.end());
  EXPECT_NE(std::find(got.begin(), got.end(), Complex(1.5, 0)), got.end());
}

TEST(GraphSpectrumTest, ABlockAboveTheLimitIsSkippedAndItsSizeReported) {
  constexpr int kRing = kMaxSpectrumBlock + 1;
  std::vector<Edge> edges;
  for (int i = 2; i <= kRing; ++i) edges.push_back({i - 1, i, 1.0});
  edges.push_back({kRing, 1, 1.0});
  const Graph graph = BuildGraph(kRing + 1, edges, {{1, 1.0}});
  const LaplacianBarSpectrum spectrum = SpectrumLaplacianBar(graph);
  EXPECT_FALSE(spectrum.computed());
  EXPECT_EQ(spectrum.largest_block, kRing);
  // Without the limit the same graph is solved (one dense block of 501).
  EXPECT_EQ(EigenvaluesLaplacianBar(graph).size(), static_cast<std::size_t>(kRing + 1));
}

// Fig. 3's graph (§5) with its weights spread over 1e200 … 1e300: robots 1..4 are one strongly
// connected block, whose eigenvalues of order 1e200 lie far below the rounding of the 1e300
// entries.
Graph Fig3GraphWithWeightsFrom1e200To1e300() {
  const std::vector<Edge> edges = {{4, 1, 1e300}, {1, 2, 1e200}, {3, 2, 1e250},
                                   {2, 3, 1e300}, {1, 4, 1e200}, {3, 4, 1e250}};
  return BuildGraph(5, edges, {{1, 1e200}});
}

TEST(GraphSpectrumTest, WeightsHundredOrdersOfMagnitudeApartInOneBlockAreNotResolved) {
  const LaplacianBarSpectrum spectrum =
      SpectrumLaplacianBar(Fig3GraphWithWeightsFrom1e200To1e300());
  ASSERT_TRUE(spectrum.precision_loss.has_value());
  EXPECT_FALSE(spectrum.resolved());
  const SpectrumPrecisionLoss& loss = *spectrum.precision_loss;
  EXPECT_EQ(loss.nodes, (std::vector<int>{1, 2, 3, 4}));
  EXPECT_TRUE(loss.converged);
  EXPECT_EQ(loss.min_weight, 1e200);
  EXPECT_EQ(loss.max_weight, 1e300);
  // s ε ‖B‖_F with ‖B‖_F >= the largest entry 1e300: far above 1e-6 |μ + 1|.
  EXPECT_GE(loss.rounding, 4 * std::numeric_limits<double>::epsilon() * 1e300);
  EXPECT_GT(loss.rounding, kSpectrumRelativeAccuracy * std::abs(loss.eigenvalue + 1.0));
}

TEST(GraphSpectrumTest, UniformlyLargeWeightsAreResolved) {
  // Every weight 1e300: L̄ is 1e300 times Fig. 3's pattern, its eigenvalues too.
  const std::vector<Edge> edges = {{4, 1, 1e300}, {1, 2, 1e300}, {3, 2, 1e300},
                                   {2, 3, 1e300}, {1, 4, 1e300}, {3, 4, 1e300}};
  const LaplacianBarSpectrum spectrum = SpectrumLaplacianBar(BuildGraph(5, edges, {{1, 1e300}}));
  EXPECT_TRUE(spectrum.resolved());
  for (const Complex& lambda : Followers(spectrum)) EXPECT_GT(lambda.real(), 1e299);
}

TEST(GraphSpectrumTest, ABlockWhoseDiagonalOverflowsIsReportedNotThrown) {
  // Two edges of 1e308 into robot 1 make l̄_11 = +∞ (ParseScenario refuses such weights; a graph
  // built directly can still hold them): the iteration cannot converge on ∞ and NaN.
  const Graph graph = BuildGraph(3, {{2, 1, 1e308}, {1, 2, 1e308}, {0, 1, 1e308}}, {});
  LaplacianBarSpectrum spectrum;
  EXPECT_NO_THROW(spectrum = SpectrumLaplacianBar(graph));
  ASSERT_TRUE(spectrum.precision_loss.has_value());
  EXPECT_FALSE(spectrum.resolved());
  EXPECT_EQ(spectrum.precision_loss->nodes, (std::vector<int>{1, 2}));
}

TEST(GraphSpectrumTest, DiagnosticsOfAnUnresolvedSpectrumGiveNoVerdict) {
  Diagnostics diagnostics;
  FillGraphFacts(Fig3GraphWithWeightsFrom1e200To1e300(), GainsUsed{4, 0.5}, diagnostics);
  const nlohmann::json json = ToJson(diagnostics);
  EXPECT_TRUE(json["eigenvalues"].empty());
  EXPECT_TRUE(json["theorem1"]["satisfied"].is_null()) << json.dump();
  EXPECT_TRUE(json["theorem1"]["bound"].is_null());
  EXPECT_TRUE(json["slowest_root"].is_null());
  EXPECT_EQ(json["theorem1"]["ratio"], 32.0);  // α²/β needs no spectrum
  const auto warning = std::find_if(
      diagnostics.warnings.begin(), diagnostics.warnings.end(),
      [](const auto& w) { return w.starts_with("spectrum not resolved in double precision"); });
  ASSERT_NE(warning, diagnostics.warnings.end()) << json["warnings"].dump();
  EXPECT_NE(warning->find("robots 1, 2, 3, 4 (weights heard 1e+200 to 1e+300)"), std::string::npos)
      << *warning;
}

TEST(GraphSpectrumTest, AChainOfWeight1e200HasItsSlowestRootNearMinusBetaOverAlpha) {
  // Blocks of one node: λ = 1e200 exactly. s² + α(λ+1)s + β(λ+1) has roots ≈ −β/α and −αλ;
  // a² = (αλ)² overflows, which must not turn the slow root into 0.
  Diagnostics diagnostics;
  FillGraphFacts(BuildGraph(3, {{1, 2, 1e200}}, {{1, 1e200}}), GainsUsed{4, 0.5}, diagnostics);
  EXPECT_TRUE(diagnostics.theorem1.satisfied);
  EXPECT_NEAR(diagnostics.slowest_root.real(), -0.125, 1e-12);
  EXPECT_EQ(diagnostics.slowest_root.imag(), 0.0);
}

}  // namespace
}  // namespace guk
