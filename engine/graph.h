#pragma once

// The communication graph Ḡ of §4: node 0 is the leader, nodes 1..n the followers.
// L̄ (21), the spanning-tree check rooted at the leader, the eigenvalues of L̄ and
// Theorem 1's gain condition.

#include <array>
#include <complex>
#include <span>
#include <vector>

#include <Eigen/Dense>

#include "engine/scenario_config.h"

namespace guk {

// Sparse rows of L̄ for O(n + edges) products. Row i lists (j, a_ij) with b_i0 as j = 0.
struct GraphEntry {
  int node;
  double weight;
};

// The rows of a sparse matrix one after another (compressed rows), so that a pass over all of
// them reads one array: row i is entries[start[i] .. start[i + 1]).
struct CompressedRows {
  std::vector<int> start;  // rows + 1
  std::vector<GraphEntry> entries;

  std::span<const GraphEntry> operator[](int i) const {
    return {entries.data() + start[i], entries.data() + start[i + 1]};
  }
};

struct Graph {
  int nodes = 0;               // n + 1
  CompressedRows in_edges;     // in_edges[i]: (j, a_ij) by j, leader as j = 0
  std::vector<double> degree;  // l̄_ii = Σ_j a_ij + b_i0 (0 for the leader)
  std::vector<double> eta;     // η_j = Σ_i l̄_ij, column sums of L̄ (29)
};

// Checks its input (throws std::invalid_argument naming the offending entry): nodes >= 1,
// 0 <= from < nodes, 1 <= to < nodes, from != to, weight finite and > 0. An edge from 0 is one
// more leader link; weights of repeated pairs add up, so each row lists every j at most once.
Graph BuildGraph(int nodes, const std::vector<Edge>& edges,
                 const std::vector<LeaderLink>& leader_links);

// Dense L̄ ((n+1) × (n+1)); for diagnostics and the dense reference path only.
Eigen::MatrixXd LaplacianBar(const Graph& graph);

// y = (L̄ ⊗ I₃) x for stacked 3-vectors, O(n + edges). x and y hold 3 × nodes doubles each and
// must not overlap.
void MultiplyLaplacianBar(const Graph& graph, const double* x, double* y);

// Nodes with no directed path from the leader (empty when Ḡ has a spanning tree rooted at 0).
std::vector<int> UnreachableFromLeader(const Graph& graph);

// Eigenvalues of L̄: the leader's zero first, then those of L + B̄ (n values, sorted by real
// part, then imaginary part), block by strongly connected component with no size limit
// (graph_spectrum.h, where it is defined, has the limited form diagnostics use).
std::vector<std::complex<double>> EigenvaluesLaplacianBar(const Graph& graph);

// Theorem 1 (43): max over the follower eigenvalues λ of
// Im²λ / ((Reλ+1) Im²λ + (Reλ+1)³). The leader's zero eigenvalue is left out. For Reλ > −1
// (always true for a graph with positive weights) α²/β > bound is exactly the Routh–Hurwitz
// condition for s² + α(λ+1)s + β(λ+1); an eigenvalue with Reλ <= −1 makes the bound +∞.
// 0 when every eigenvalue is real or there is none.
double Theorem1Bound(const std::vector<std::complex<double>>& follower_eigenvalues);

// Roots of s² + α(λ+1)s + β(λ+1) (see (38), (39)) for one eigenvalue, the one with the larger
// real part first. Computed without cancellation (the smaller-magnitude root from Vieta).
std::array<std::complex<double>, 2> CharacteristicRoots(std::complex<double> lambda, double alpha,
                                                        double beta);

// The root with the largest real part over all follower eigenvalues (NaN without followers).
std::complex<double> SlowestRoot(const std::vector<std::complex<double>>& follower_eigenvalues,
                                 double alpha, double beta);

// Numerical rank of L̄ (rank of A = L̄ ⊗ I₃ is three times this): Eigen::FullPivLU on the dense
// L̄ with kRankThreshold, i.e. pivots up to 1e-10 × the largest pivot count as zero. O(n³).
inline constexpr double kRankThreshold = 1e-10;
int RankLaplacianBar(const Graph& graph);

// The exact rank of L̄ from the structure alone, O(n + edges): (n + 1) minus the number of
// strongly connected components that hear no node outside themselves (each is the root of
// one tree of a minimal spanning in-forest; Agaev & Chebotarev 2000, Caughman & Veerman 2006).
// The leader's {0} is always one, so the rank is n exactly when Ḡ has a spanning tree rooted
// at the leader (Lemma 1). Holds for any positive weights.
int StructuralRankLaplacianBar(const Graph& graph);

}  // namespace guk
