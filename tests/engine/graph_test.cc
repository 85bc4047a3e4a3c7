#include "engine/graph.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <set>
#include <stdexcept>
#include <utility>

#include <gtest/gtest.h>

namespace guk {
namespace {

using Complex = std::complex<double>;

// The Fig. 3 set-up of §5: 4 followers, 4 → 1, 1 → 2, 3 → 2, 2 → 3, 1 → 4, 3 → 4, leader → 1.
Graph Fig3Graph() {
  return BuildGraph(5,
                    {{4, 1, 0.5}, {1, 2, 0.6}, {3, 2, 0.3}, {2, 3, 0.3}, {1, 4, 0.5}, {3, 4, 0.3}},
                    {{1, 0.8}});
}

Eigen::MatrixXd Fig3PaperLaplacianBar() {
  Eigen::MatrixXd l(5, 5);
  l << 0, 0, 0, 0, 0,         //
      -0.8, 1.3, 0, 0, -0.5,  //
      0, -0.6, 0.9, -0.3, 0,  //
      0, 0, -0.3, 0.3, 0,     //
      0, -0.5, 0, -0.3, 0.8;
  return l;
}

struct RandomTopology {
  int nodes = 0;
  std::vector<Edge> edges;
  std::vector<LeaderLink> links;
  Graph Build() const { return BuildGraph(nodes, edges, links); }
};

double Uniform(std::mt19937& rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}
int UniformInt(std::mt19937& rng, int lo, int hi) {
  return std::uniform_int_distribution<int>(lo, hi)(rng);
}

// Adds j → i unless the pair is there already (the scenario rules forbid duplicates).
void AddEdge(RandomTopology& topology, std::set<std::pair<int, int>>& pairs, int from, int to,
             double weight) {
  if (from == to || !pairs.insert({from, to}).second) return;
  if (from == 0) {
    topology.links.push_back({to, weight});
  } else {
    topology.edges.push_back({from, to, weight});
  }
}

// n followers. A random spanning tree rooted at the leader (each follower, in random order,
// hears the leader or an earlier one), then `extra` random edges. Without the tree, the last
// `cut` followers of the order form a group that hears nobody outside it.
RandomTopology RandomGraph(std::mt19937& rng, int n, int extra, int cut = 0) {
  RandomTopology topology;
  topology.nodes = n + 1;
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 1);
  std::shuffle(order.begin(), order.end(), rng);
  std::set<std::pair<int, int>> pairs;
  const int group_start = n - cut;
  auto group_of = [&](int node) {
    const auto at = std::find(order.begin(), order.end(), node) - order.begin();
    return node != 0 && at >= group_start;
  };
  for (int k = 0; k < n; ++k) {
    if (k == group_start) continue;  // the group's own root hears nobody outside
    const int lo = k > group_start ? group_start : -1;
    const int parent_at = UniformInt(rng, lo, k - 1);
    const int parent = parent_at < 0 ? 0 : order[parent_at];
    AddEdge(topology, pairs, parent, order[k], Uniform(rng, 0.2, 2.0));
  }
  for (int e = 0; e < extra; ++e) {
    const int to = UniformInt(rng, 1, n);
    const int from = UniformInt(rng, 0, n);
    if (group_of(to) && !group_of(from)) continue;
    AddEdge(topology, pairs, from, to, Uniform(rng, 0.2, 2.0));
  }
  return topology;
}

Eigen::VectorXd RandomVector(std::mt19937& rng, int size) {
  Eigen::VectorXd x(size);
  for (int k = 0; k < size; ++k) x(k) = Uniform(rng, -1.0, 1.0);
  return x;
}

// Matches two multisets of eigenvalues greedily; returns the largest distance.
double EigenvalueDistance(std::vector<Complex> a, std::vector<Complex> b) {
  EXPECT_EQ(a.size(), b.size());
  double worst = 0;
  for (const Complex& x : a) {
    auto nearest = std::min_element(b.begin(), b.end(), [&](const Complex& p, const Complex& q) {
      return std::abs(p - x) < std::abs(q - x);
    });
    if (nearest == b.end()) return INFINITY;
    worst = std::max(worst, std::abs(*nearest - x));
    b.erase(nearest);
  }
  return worst;
}

TEST(GraphTest, Fig3LaplacianBarIsThePapersMatrix) {
  const Graph graph = Fig3Graph();
  EXPECT_EQ(graph.nodes, 5);
  EXPECT_LT((LaplacianBar(graph) - Fig3PaperLaplacianBar()).cwiseAbs().maxCoeff(), 1e-15);
  // Row i lists (j, a_ij), the leader as j = 0.
  ASSERT_EQ(graph.in_edges[1].size(), 2u);
  EXPECT_EQ(graph.in_edges[1][0].node, 0);
  EXPECT_DOUBLE_EQ(graph.in_edges[1][0].weight, 0.8);
  EXPECT_EQ(graph.in_edges[1][1].node, 4);
  EXPECT_DOUBLE_EQ(graph.in_edges[1][1].weight, 0.5);
  EXPECT_TRUE(graph.in_edges[0].empty());
}

TEST(GraphTest, DegreeAndEtaAreDiagonalAndColumnSums) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 50; ++trial) {
    const Graph graph = RandomGraph(rng, UniformInt(rng, 1, 25), UniformInt(rng, 0, 40)).Build();
    const Eigen::MatrixXd l = LaplacianBar(graph);
    for (int j = 0; j < graph.nodes; ++j) {
      EXPECT_NEAR(graph.degree[j], l(j, j), 1e-14);
      EXPECT_NEAR(graph.eta[j], l.col(j).sum(), 1e-12);  // η_j = Σ_i l̄_ij (29)
    }
    EXPECT_EQ(graph.degree[0], 0.0);
  }
}

TEST(GraphTest, LaplacianBarAnnihilatesOnes) {
  std::mt19937 rng(12);
  EXPECT_LT((Fig3PaperLaplacianBar() * Eigen::VectorXd::Ones(5)).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LT((LaplacianBar(Fig3Graph()) * Eigen::VectorXd::Ones(5)).cwiseAbs().maxCoeff(), 1e-15);
  for (int trial = 0; trial < 50; ++trial) {
    const Graph graph = RandomGraph(rng, UniformInt(rng, 1, 30), UniformInt(rng, 0, 60)).Build();
    const Eigen::VectorXd ones = Eigen::VectorXd::Ones(graph.nodes);
    EXPECT_LT((LaplacianBar(graph) * ones).cwiseAbs().maxCoeff(), 1e-12);
  }
}

TEST(GraphTest, RepeatedPairsAddUpAndEdgesFromTheLeaderAreLeaderLinks) {
  const Graph graph = BuildGraph(3, {{0, 1, 0.25}, {1, 2, 0.5}, {1, 2, 0.25}}, {{1, 0.5}});
  ASSERT_EQ(graph.in_edges[1].size(), 1u);
  EXPECT_DOUBLE_EQ(graph.in_edges[1][0].weight, 0.75);
  ASSERT_EQ(graph.in_edges[2].size(), 1u);
  EXPECT_DOUBLE_EQ(graph.in_edges[2][0].weight, 0.75);
  EXPECT_DOUBLE_EQ(graph.degree[2], 0.75);
}

TEST(GraphTest, MultiplyLaplacianBarEqualsDenseKronecker) {
  std::mt19937 rng(13);
  for (int trial = 0; trial < 100; ++trial) {
    const Graph graph = RandomGraph(rng, UniformInt(rng, 1, 40), UniformInt(rng, 0, 80)).Build();
    const Eigen::MatrixXd l = LaplacianBar(graph);
    Eigen::MatrixXd a = Eigen::MatrixXd::Zero(3 * graph.nodes, 3 * graph.nodes);  // L̄ ⊗ I₃
    for (int i = 0; i < graph.nodes; ++i) {
      for (int j = 0; j < graph.nodes; ++j)
        a.block<3, 3>(3 * i, 3 * j) = l(i, j) * Eigen::Matrix3d::Identity();
    }
    const Eigen::VectorXd x = RandomVector(rng, 3 * graph.nodes);
    Eigen::VectorXd y = Eigen::VectorXd::Constant(3 * graph.nodes, NAN);
    MultiplyLaplacianBar(graph, x.data(), y.data());
    EXPECT_LT((y - a * x).cwiseAbs().maxCoeff(), 1e-12) << "trial " << trial;
  }
}

TEST(GraphTest, MultiplyLaplacianBarWithTheLeaderAlone) {
  const Graph graph = BuildGraph(1, {}, {});
  const double x[3] = {1, 2, 3};
  double y[3] = {NAN, NAN, NAN};
  MultiplyLaplacianBar(graph, x, y);
  EXPECT_EQ(y[0], 0.0);
  EXPECT_EQ(y[1], 0.0);
  EXPECT_EQ(y[2], 0.0);
}

// (29), which makes the closed form (30) exact: with a spanning tree,
// L̄⁺L̄ = I − Q and L̄⁺L̄² = L̄ − (1/(n+1)) 1 ηᵀ.
TEST(GraphTest, PseudoInverseIdentitiesOfEquation29) {
  std::mt19937 rng(14);
  for (int trial = 0; trial < 60; ++trial) {
    const Graph graph = RandomGraph(rng, UniformInt(rng, 1, 20), UniformInt(rng, 0, 30)).Build();
    ASSERT_TRUE(UnreachableFromLeader(graph).empty());
    const int size = graph.nodes;
    const Eigen::MatrixXd l = LaplacianBar(graph);
    const Eigen::MatrixXd pinv = l.completeOrthogonalDecomposition().pseudoInverse();
    const Eigen::MatrixXd q = Eigen::MatrixXd::Constant(size, size, 1.0 / size);
    const Eigen::RowVectorXd eta = Eigen::Map<const Eigen::RowVectorXd>(graph.eta.data(), size);
    const Eigen::MatrixXd ones_eta = Eigen::VectorXd::Ones(size) * eta / size;
    EXPECT_LT((pinv * l - (Eigen::MatrixXd::Identity(size, size) - q)).cwiseAbs().maxCoeff(), 1e-10)
        << "trial " << trial;
    EXPECT_LT((pinv * l * l - (l - ones_eta)).cwiseAbs().maxCoeff(), 1e-10) << "trial " << trial;
  }
}

TEST(GraphTest, Fig3EigenvaluesAreRootsOfTheCharacteristicPolynomial) {
  const Graph graph = Fig3Graph();
  const std::vector<Complex> eigenvalues = EigenvaluesLaplacianBar(graph);
  ASSERT_EQ(eigenvalues.size(), 5u);
  EXPECT_EQ(eigenvalues[0], Complex(0, 0));

  // det(sI − (L + B̄)) by Faddeev–LeVerrier: s⁴ + c₃s³ + c₂s² + c₁s + c₀.
  const Eigen::MatrixXd block = Fig3PaperLaplacianBar().bottomRightCorner(4, 4);
  std::array<double, 5> c{};
  c[4] = 1;
  Eigen::MatrixXd m = Eigen::MatrixXd::Zero(4, 4);
  for (int k = 1; k <= 4; ++k) {
    m = block * m + c[4 - k + 1] * Eigen::MatrixXd::Identity(4, 4);
    c[4 - k] = -(block * m).trace() / k;
  }
  EXPECT_NEAR(c[3], -3.3, 1e-14);  // −trace
  for (int k = 1; k < 5; ++k) {
    Complex value = 0, scale = 0;
    for (int p = 4; p >= 0; --p) {
      value = value * eigenvalues[k] + c[p];
      scale = scale * std::abs(eigenvalues[k]) + std::abs(c[p]);
    }
    EXPECT_LT(std::abs(value) / std::abs(scale), 1e-13) << "λ = " << eigenvalues[k];
  }
  // Σλ = trace, Πλ = det, over the followers.
  Complex sum = 0, product = 1;
  for (int k = 1; k < 5; ++k) {
    sum += eigenvalues[k];
    product *= eigenvalues[k];
  }
  EXPECT_NEAR(std::abs(sum - block.trace()), 0, 1e-13);
  EXPECT_NEAR(std::abs(product - block.determinant()), 0, 1e-13);
  // Sorted by real part; every follower eigenvalue has Re λ > 0 (a spanning tree, Lemma 1).
  for (int k = 1; k < 5; ++k) EXPECT_GT(eigenvalues[k].real(), 0);
  for (int k = 2; k < 5; ++k) EXPECT_LE(eigenvalues[k - 1].real(), eigenvalues[k].real());
}

TEST(GraphTest, EigenvaluesMatchDenseEigenSolverOfLaplacianBar) {
  std::mt19937 rng(15);
  for (int trial = 0; trial < 40; ++trial) {
    const int n = UniformInt(rng, 1, 30);
    const Graph graph = RandomGraph(rng, n, UniformInt(rng, 0, 3 * n)).Build();
    const std::vector<Complex> eigenvalues = EigenvaluesLaplacianBar(graph);
    ASSERT_EQ(eigenvalues.size(), static_cast<std::size_t>(graph.nodes));
    EXPECT_EQ(eigenvalues[0], Complex(0, 0));
    const Eigen::VectorXcd reference =
        Eigen::EigenSolver<Eigen::MatrixXd>(LaplacianBar(graph), false).eigenvalues();
    EXPECT_LT(
        EigenvalueDistance(eigenvalues, {reference.data(), reference.data() + reference.size()}),
        1e-8)
        << "trial " << trial;
  }
}

TEST(GraphTest, Theorem1BoundValues) {
  EXPECT_EQ(Theorem1Bound({}), 0.0);
  EXPECT_EQ(Theorem1Bound({{0.5, 0}, {2, 0}}), 0.0);  // all real
  // λ = i: 1 / (1 + 1) = 0.5; λ = 1 + 2i: 4 / (2·4 + 8) = 0.25; the max is taken.
  EXPECT_DOUBLE_EQ(Theorem1Bound({{0, 1}}), 0.5);
  EXPECT_DOUBLE_EQ(Theorem1Bound({{1, 2}, {0, 1}, {3, 0}}), 0.5);
  EXPECT_DOUBLE_EQ(Theorem1Bound({{1, -2}}), 0.25);
  EXPECT_TRUE(std::isinf(Theorem1Bound({{-1.5, 1}})));
}

TEST(GraphTest, CharacteristicRootsSolveTheQuadratic) {
  std::mt19937 rng(16);
  for (int trial = 0; trial < 2000; ++trial) {
    const Complex lambda(Uniform(rng, 0, 5), Uniform(rng, -5, 5));
    const double alpha = std::exp(Uniform(rng, -3, 3)), beta = std::exp(Uniform(rng, -3, 3));
    const auto roots = CharacteristicRoots(lambda, alpha, beta);
    const Complex a = alpha * (lambda + 1.0), b = beta * (lambda + 1.0);
    EXPECT_LT(std::abs(roots[0] + roots[1] + a), 1e-12 * (1 + std::abs(a)));  // Vieta
    EXPECT_LT(std::abs(roots[0] * roots[1] - b), 1e-12 * (1 + std::abs(b)));
    EXPECT_GE(roots[0].real(), roots[1].real());
  }
  // On the boundary of λ = i (α²/β = 0.5), s = −2i: −4 + (1+i)(−2i) + 2(1+i) = 0.
  const auto roots = CharacteristicRoots({0, 1}, 1.0, 2.0);
  EXPECT_LT(std::abs(roots[0] - Complex(0, -2)), 1e-14);
  // λ = −1 makes the polynomial s²: a double root at 0.
  const auto zero = CharacteristicRoots({-1, 0}, 2.0, 3.0);
  EXPECT_EQ(zero[0], Complex(0, 0));
  EXPECT_EQ(zero[1], Complex(0, 0));
}

// The bound is the exact Routh–Hurwitz condition for a complex quadratic: α²/β > bound(λ)
// exactly when both roots have negative real part.
TEST(GraphTest, Theorem1BoundIsExactlyTheRootCondition) {
  std::mt19937 rng(17);
  int stable = 0, unstable = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    const Complex lambda(trial % 10 == 0 ? 0.0 : Uniform(rng, 0, 5), Uniform(rng, -5, 5));
    const double beta = std::exp(Uniform(rng, std::log(1e-2), std::log(1e2)));
    const double ratio = std::exp(Uniform(rng, std::log(1e-3), std::log(10.0)));
    const double alpha = std::sqrt(ratio * beta);
    const double bound = Theorem1Bound({lambda});
    if (std::abs(alpha * alpha / beta - bound) <= 1e-9 * std::max(ratio, bound)) continue;
    const auto roots = CharacteristicRoots(lambda, alpha, beta);
    const bool hurwitz = roots[0].real() < 0 && roots[1].real() < 0;
    EXPECT_EQ(alpha * alpha / beta > bound, hurwitz)
        << "λ = " << lambda << ", α = " << alpha << ", β = " << beta << ", bound " << bound;
    (hurwitz ? stable : unstable)++;
  }
  EXPECT_GT(stable, 2000);
  EXPECT_GT(unstable, 2000);
}

TEST(GraphTest, SlowestRootIsTheLargestRealPart) {
  std::mt19937 rng(18);
  std::vector<Complex> eigenvalues;
  for (int k = 0; k < 20; ++k) eigenvalues.push_back({Uniform(rng, 0, 3), Uniform(rng, -2, 2)});
  const Complex slowest = SlowestRoot(eigenvalues, 1.5, 0.7);
  double largest = -INFINITY;
  for (const Complex& lambda : eigenvalues) {
    for (const Complex& root : CharacteristicRoots(lambda, 1.5, 0.7)) {
      largest = std::max(largest, root.real());
    }
  }
  EXPECT_EQ(slowest.real(), largest);
  EXPECT_TRUE(std::isnan(SlowestRoot({}, 1, 1).real()));
}

TEST(GraphTest, ChainFromTheLeaderIsReachable) {
  const Graph graph = BuildGraph(4, {{1, 2, 1.0}, {2, 3, 1.0}}, {{1, 1.0}});
  EXPECT_TRUE(UnreachableFromLeader(graph).empty());
  EXPECT_EQ(RankLaplacianBar(graph), 3);
  EXPECT_EQ(StructuralRankLaplacianBar(graph), 3);
}

TEST(GraphTest, NodeWithNoInEdgeIsUnreachable) {
  const Graph graph = BuildGraph(4, {{1, 2, 1.0}, {3, 2, 0.5}}, {{1, 1.0}});
  EXPECT_EQ(UnreachableFromLeader(graph), std::vector<int>{3});
  EXPECT_EQ(RankLaplacianBar(graph), 2);
  EXPECT_EQ(StructuralRankLaplacianBar(graph), 2);
}

TEST(GraphTest, CycleNotHearingTheLeaderIsUnreachable) {
  // 2 and 3 hear each other, 1 hears 2 and the leader: information from 2 reaches 1, not back.
  const Graph graph =
      BuildGraph(5, {{3, 2, 1.0}, {2, 3, 0.4}, {2, 1, 0.7}, {3, 4, 0.2}}, {{1, 1.0}});
  EXPECT_EQ(UnreachableFromLeader(graph), (std::vector<int>{2, 3, 4}));
  EXPECT_EQ(RankLaplacianBar(graph), 3);
  EXPECT_EQ(StructuralRankLaplacianBar(graph), 3);
}

TEST(GraphTest, TheLeaderHearsNobody) {
  // No edges at all: every follower is unreachable, never the leader, and L̄ is zero.
  const Graph alone = BuildGraph(4, {}, {});
  EXPECT_EQ(UnreachableFromLeader(alone), (std::vector<int>{1, 2, 3}));
  EXPECT_EQ(RankLaplacianBar(alone), 0);
  EXPECT_EQ(StructuralRankLaplacianBar(alone), 0);
  // An edge into the leader is refused, so row 0 of L̄ is always zero.
  try {
    BuildGraph(3, {{1, 2, 1.0}, {2, 0, 1.0}}, {{1, 1.0}});
    FAIL() << "an edge into the leader was accepted";
  } catch (const std::invalid_argument& error) {
    EXPECT_STREQ(error.what(), "BuildGraph: edge 1 to: node 0 out of range [1, 2]");
  }
}

TEST(GraphTest, BuildGraphErrorTexts) {
  auto message = [](int nodes, std::vector<Edge> edges, std::vector<LeaderLink> links) {
    try {
      BuildGraph(nodes, edges, links);
    } catch (const std::invalid_argument& error) {
      return std::string(error.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message(0, {}, {}), "BuildGraph: need at least the leader, got 0 nodes");
  EXPECT_EQ(message(3, {{3, 1, 1.0}}, {}), "BuildGraph: edge 0 from: node 3 out of range [0, 2]");
  EXPECT_EQ(message(3, {{1, 1, 1.0}}, {}), "BuildGraph: edge 0: from and to are both 1");
  EXPECT_EQ(message(3, {{1, 2, -1.0}}, {}),
            "BuildGraph: edge 0: weight must be finite and > 0, got -1.000000");
  EXPECT_EQ(message(3, {}, {{1, 1.0}, {0, 1.0}}),
            "BuildGraph: leader link 1 to: node 0 out of range [1, 2]");
  EXPECT_EQ(message(3, {}, {{2, NAN}}),
            "BuildGraph: leader link 0: weight must be finite and > 0, got nan");
}

TEST(GraphTest, RankIsNWithASpanningTreeAndLowerWithout) {
  std::mt19937 rng(19);
  EXPECT_EQ(RankLaplacianBar(Fig3Graph()), 4);
  for (int trial = 0; trial < 60; ++trial) {
    const int n = UniformInt(rng, 1, 30);
    const Graph graph = RandomGraph(rng, n, UniformInt(rng, 0, 3 * n)).Build();
    EXPECT_TRUE(UnreachableFromLeader(graph).empty());
    EXPECT_EQ(RankLaplacianBar(graph), n) << "trial " << trial;
    EXPECT_EQ(StructuralRankLaplacianBar(graph), n) << "trial " << trial;
  }
  for (int trial = 0; trial < 60; ++trial) {
    const int n = UniformInt(rng, 1, 30);
    const Graph graph =
        RandomGraph(rng, n, UniformInt(rng, 0, 3 * n), UniformInt(rng, 1, n)).Build();
    EXPECT_FALSE(UnreachableFromLeader(graph).empty());
    const int rank = RankLaplacianBar(graph);
    EXPECT_LT(rank, n) << "trial " << trial;
    EXPECT_EQ(StructuralRankLaplacianBar(graph), rank) << "trial " << trial;
  }
}

TEST(GraphTest, StructuralRankEqualsNumericalRankOnSparseRandomGraphs) {
  std::mt19937 rng(20);
  for (int trial = 0; trial < 200; ++trial) {
    const int n = UniformInt(rng, 1, 25);
    RandomTopology topology;
    topology.nodes = n + 1;
    std::set<std::pair<int, int>> pairs;
    const int edges = UniformInt(rng, 0, 2 * n);
    for (int e = 0; e < edges; ++e) {
      AddEdge(topology, pairs, UniformInt(rng, 0, n), UniformInt(rng, 1, n), Uniform(rng, 0.2, 2));
    }
    const Graph graph = topology.Build();
    const int rank = RankLaplacianBar(graph);
    EXPECT_EQ(StructuralRankLaplacianBar(graph), rank) << "trial " << trial;
    EXPECT_EQ(rank == n, UnreachableFromLeader(graph).empty()) << "trial " << trial;
  }
}

TEST(GraphTest, LongChainNeedsNoRecursion) {
  // 10⁵ followers in a chain, the other direction too: O(n + edges), no deep recursion.
  constexpr int kNodes = 100001;
  std::vector<Edge> edges;
  for (int i = 2; i < kNodes; ++i) {
    edges.push_back({i - 1, i, 1.0});
    if (i + 1 < kNodes) edges.push_back({i + 1, i, 0.5});
  }
  const Graph graph = BuildGraph(kNodes, edges, {{1, 1.0}});
  EXPECT_TRUE(UnreachableFromLeader(graph).empty());
  EXPECT_EQ(StructuralRankLaplacianBar(graph), kNodes - 1);
  std::vector<double> x(3 * kNodes, 1.0), y(3 * kNodes, NAN);
  MultiplyLaplacianBar(graph, x.data(), y.data());
  double largest = 0;
  for (double value : y) largest = std::max(largest, std::abs(value));
  EXPECT_LT(largest, 1e-12);  // L̄ 1 = 0
}

}  // namespace
}  // namespace guk
