#include "engine/graph.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "engine/graph_components.h"

namespace guk {

namespace {

void CheckNode(int node, int lo, int nodes, const std::string& what) {
  if (node < lo || node >= nodes) {
    throw std::invalid_argument(what + ": node " + std::to_string(node) + " out of range [" +
                                std::to_string(lo) + ", " + std::to_string(nodes - 1) + "]");
  }
}

void CheckWeight(double weight, const std::string& what) {
  if (!std::isfinite(weight) || weight <= 0) {
    throw std::invalid_argument(what + ": weight must be finite and > 0, got " +
                                std::to_string(weight));
  }
}

// Sorts a row by node and adds up the weights of repeated nodes.
void MergeRow(std::vector<GraphEntry>& row) {
  std::sort(row.begin(), row.end(),
            [](const GraphEntry& a, const GraphEntry& b) { return a.node < b.node; });
  std::size_t out = 0;
  for (std::size_t k = 0; k < row.size(); ++k) {
    if (out > 0 && row[out - 1].node == row[k].node) {
      row[out - 1].weight += row[k].weight;
    } else {
      row[out++] = row[k];
    }
  }
  row.resize(out);
}

}  // namespace

Graph BuildGraph(int nodes, const std::vector<Edge>& edges,
                 const std::vector<LeaderLink>& leader_links) {
  if (nodes < 1) {
    throw std::invalid_argument("BuildGraph: need at least the leader, got " +
                                std::to_string(nodes) + " nodes");
  }
  Graph graph;
  graph.nodes = nodes;
  std::vector<std::vector<GraphEntry>> in_edges(nodes);
  for (std::size_t k = 0; k < edges.size(); ++k) {
    const Edge& edge = edges[k];
    const std::string what = "BuildGraph: edge " + std::to_string(k);
    CheckNode(edge.from, 0, nodes, what + " from");
    CheckNode(edge.to, 1, nodes, what + " to");  // the leader hears nobody
    if (edge.from == edge.to) {
      throw std::invalid_argument(what + ": from and to are both " + std::to_string(edge.to));
    }
    CheckWeight(edge.weight, what);
    in_edges[edge.to].push_back({edge.from, edge.weight});
  }
  for (std::size_t k = 0; k < leader_links.size(); ++k) {
    const LeaderLink& link = leader_links[k];
    const std::string what = "BuildGraph: leader link " + std::to_string(k);
    CheckNode(link.to, 1, nodes, what + " to");
    CheckWeight(link.weight, what);
    in_edges[link.to].push_back({0, link.weight});
  }

  graph.in_edges.start.assign(1, 0);
  for (std::vector<GraphEntry>& row : in_edges) {
    MergeRow(row);
    graph.in_edges.entries.insert(graph.in_edges.entries.end(), row.begin(), row.end());
    graph.in_edges.start.push_back(static_cast<int>(graph.in_edges.entries.size()));
  }

  graph.degree.assign(nodes, 0.0);
  graph.eta.assign(nodes, 0.0);
  for (int i = 1; i < nodes; ++i) {
    for (const GraphEntry& entry : graph.in_edges[i]) {
      graph.degree[i] += entry.weight;  // l̄_ii = Σ_j a_ij + b_i0
      graph.eta[entry.node] -= entry.weight;
    }
    graph.eta[i] += graph.degree[i];  // η_j = Σ_i l̄_ij (29)
  }
  return graph;
}

Eigen::MatrixXd LaplacianBar(const Graph& graph) {
  Eigen::MatrixXd laplacian_bar = Eigen::MatrixXd::Zero(graph.nodes, graph.nodes);
  for (int i = 1; i < graph.nodes; ++i) {
    laplacian_bar(i, i) = graph.degree[i];
    for (const GraphEntry& entry : graph.in_edges[i]) laplacian_bar(i, entry.node) -= entry.weight;
  }
  return laplacian_bar;
}

void MultiplyLaplacianBar(const Graph& graph, const double* x, double* y) {
  y[0] = y[1] = y[2] = 0.0;  // the leader's row of L̄ is zero
  for (int i = 1; i < graph.nodes; ++i) {
    const double d = graph.degree[i];
    double y0 = d * x[3 * i], y1 = d * x[3 * i + 1], y2 = d * x[3 * i + 2];
    for (const GraphEntry& entry : graph.in_edges[i]) {
      const double* xj = x + 3 * entry.node;
      y0 -= entry.weight * xj[0];
      y1 -= entry.weight * xj[1];
      y2 -= entry.weight * xj[2];
    }
    y[3 * i] = y0;
    y[3 * i + 1] = y1;
    y[3 * i + 2] = y2;
  }
}

std::vector<int> UnreachableFromLeader(const Graph& graph) {
  // Out-edges j → i (i hears j) in compressed rows, then a breadth-first search from 0.
  std::vector<int> start(graph.nodes + 1, 0);
  for (int i = 1; i < graph.nodes; ++i) {
    for (const GraphEntry& entry : graph.in_edges[i]) ++start[entry.node + 1];
  }
  for (int j = 0; j < graph.nodes; ++j) start[j + 1] += start[j];
  std::vector<int> hearers(start.back());
  std::vector<int> fill(start.begin(), start.end() - 1);
  for (int i = 1; i < graph.nodes; ++i) {
    for (const GraphEntry& entry : graph.in_edges[i]) hearers[fill[entry.node]++] = i;
  }

  std::vector<char> reached(graph.nodes, 0);
  std::vector<int> queue{0};
  reached[0] = 1;
  for (std::size_t head = 0; head < queue.size(); ++head) {
    const int j = queue[head];
    for (int k = start[j]; k < start[j + 1]; ++k) {
      if (!reached[hearers[k]]) {
        reached[hearers[k]] = 1;
        queue.push_back(hearers[k]);
      }
    }
  }
  std::vector<int> unreachable;
  for (int i = 0; i < graph.nodes; ++i) {
    if (!reached[i]) unreachable.push_back(i);
  }
  return unreachable;
}

double Theorem1Bound(const std::vector<std::complex<double>>& follower_eigenvalues) {
  double bound = 0.0;
  for (const std::complex<double>& lambda : follower_eigenvalues) {
    const double p = lambda.real() + 1.0;
    // Routh–Hurwitz for s² + a s + b with a = α(p + iq), b = β(p + iq): Re a > 0 and
    // Re a (Re a Re b + Im a Im b) > (Im b)², i.e. α²β p (p² + q²) > β² q² (43).
    if (p <= 0.0) return std::numeric_limits<double>::infinity();
    if (lambda.imag() == 0.0) continue;
    // q² / (p q² + p³) as 1 / (p (1 + (p/q)²)): neither q² nor p³ overflows for |λ| near the
    // largest double (a term that does is one whose bound is 0 to double precision).
    const double p_over_q = p / lambda.imag();
    bound = std::max(bound, 1.0 / (p * (1.0 + p_over_q * p_over_q)));
  }
  return bound;
}

std::array<std::complex<double>, 2> CharacteristicRoots(std::complex<double> lambda, double alpha,
                                                        double beta) {
  const std::complex<double> a = alpha * (lambda + 1.0);
  const std::complex<double> b = beta * (lambda + 1.0);
  std::complex<double> big;
  if (a == 0.0) {
    big = -0.5 * std::sqrt(-4.0 * b);
  } else {
    // √(a² − 4b) = a·w with w = √(1 − 4b/a²) on the principal branch (Re w >= 0), so that a and
    // a·w add without cancellation; 4b/a/a rather than a² keeps |a| up to the largest double
    // from overflowing (a weight of 1e200 would square to +∞).
    const std::complex<double> w = std::sqrt(1.0 - 4.0 * b / a / a);
    big = -0.5 * a * (1.0 + w);
  }
  const std::complex<double> small = big == 0.0 ? std::complex<double>(0.0) : b / big;
  if (big.real() >= small.real()) return {big, small};
  return {small, big};
}

std::complex<double> SlowestRoot(const std::vector<std::complex<double>>& follower_eigenvalues,
                                 double alpha, double beta) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::complex<double> slowest(nan, nan);
  for (const std::complex<double>& lambda : follower_eigenvalues) {
    const std::complex<double> root = CharacteristicRoots(lambda, alpha, beta)[0];
    if (std::isnan(slowest.real()) || root.real() > slowest.real()) slowest = root;
  }
  return slowest;
}

int RankLaplacianBar(const Graph& graph) {
  Eigen::FullPivLU<Eigen::MatrixXd> lu(LaplacianBar(graph));
  lu.setThreshold(kRankThreshold);
  return static_cast<int>(lu.rank());
}

int StructuralRankLaplacianBar(const Graph& graph) {
  const GraphComponents components = StronglyConnectedComponents(graph);
  // A component is a root of the in-forest when none of its nodes hears outside it.
  std::vector<char> hears_outside(components.count(), 0);
  for (int i = 0; i < graph.nodes; ++i) {
    for (const GraphEntry& entry : graph.in_edges[i]) {
      if (components.component[entry.node] != components.component[i]) {
        hears_outside[components.component[i]] = 1;
      }
    }
  }
  const int roots =
      static_cast<int>(std::count(hears_outside.begin(), hears_outside.end(), char{0}));
  return graph.nodes - roots;
}

}  // namespace guk
