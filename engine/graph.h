#pragma once

// The communication graph Ḡ of §4: node 0 is the leader, nodes 1..n the followers.
// L̄ (eq. 34), the spanning-tree check rooted at the leader, the eigenvalues of L̄ and
// Theorem 1's gain condition.

#include <array>
#include <complex>
#include <vector>

#include <Eigen/Dense>

#include "engine/scenario.h"

namespace guk {

// Sparse rows of L̄ for O(n + edges) products. Row i lists (j, a_ij) with b_i0 as j = 0.
struct GraphEntry {
  int node;
  double weight;
};

struct Graph {
  int nodes = 0;                                  // n + 1
  std::vector<std::vector<GraphEntry>> in_edges;  // in_edges[i]: (j, a_ij), leader as j = 0
  std::vector<double> degree;                     // l̄_ii = Σ_j a_ij + b_i0 (0 for the leader)
  std::vector<double> eta;                        // η_j = Σ_i l̄_ij, column sums of L̄ (eq. 40)
};

Graph BuildGraph(int nodes, const std::vector<Edge>& edges,
                 const std::vector<LeaderLink>& leader_links);

// Dense L̄ ((n+1) × (n+1)); for diagnostics and the dense reference path only.
Eigen::MatrixXd LaplacianBar(const Graph& graph);

// y = (L̄ ⊗ I₃) x for stacked 3-vectors, O(n + edges).
void MultiplyLaplacianBar(const Graph& graph, const double* x, double* y);

// Nodes with no directed path from the leader (empty when Ḡ has a spanning tree rooted at 0).
std::vector<int> UnreachableFromLeader(const Graph& graph);

// Eigenvalues of L̄: the leader's zero first, then those of L + B̄ (n values).
std::vector<std::complex<double>> EigenvaluesLaplacianBar(const Graph& graph);

// Theorem 1 (eq. 77): max over the follower eigenvalues λ of
// Im²λ / ((Reλ+1) Im²λ + (Reλ+1)³). The leader's zero eigenvalue is left out.
double Theorem1Bound(const std::vector<std::complex<double>>& follower_eigenvalues);

// Roots of s² + α(λ+1)s + β(λ+1) (eq. 78, 25) for one eigenvalue.
std::array<std::complex<double>, 2> CharacteristicRoots(std::complex<double> lambda, double alpha,
                                                        double beta);

// The root with the largest real part over all follower eigenvalues.
std::complex<double> SlowestRoot(const std::vector<std::complex<double>>& follower_eigenvalues,
                                 double alpha, double beta);

// Numerical rank of L̄ (rank of A = L̄ ⊗ I₃ is three times this).
int RankLaplacianBar(const Graph& graph);

}  // namespace guk
