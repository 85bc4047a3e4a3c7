#pragma once

// The eigenvalues of L̄ block by block. Ordered by strongly connected component, L̄ is block
// triangular (the condensation is a DAG), so its spectrum is the union of the diagonal blocks'
// spectra: a block of one node contributes its diagonal entry l̄_ii exactly, and a dense
// eigen-solver sees only the blocks of cycles. A tree or a chain of 10⁵ robots is then exact
// and O(n); a dense solver on the whole of a defective L̄ (a tree's is 1 repeated n times)
// would have scattered its eigenvalues by ~1e-2 into the complex plane.

#include <complex>
#include <optional>
#include <vector>

#include "engine/graph.h"

namespace guk {

// Blocks larger than this are not solved (dense eigenvalues are O(s³) time and O(s²) memory;
// measured 0.5 s at 500 nodes, 3.7 s at 1000 and 19 s at 2000).
inline constexpr int kMaxSpectrumBlock = 500;

// How exactly a dense block's eigenvalues are known. Eigen's Hessenberg QR is backward stable:
// the eigenvalues it returns for a block B of s nodes are exact for some B + E with
// ‖E‖_F ≲ s ε ‖B‖_F (ε = 2⁻⁵² ≈ 2.2e-16; Golub & Van Loan §7.5.6), and a well-conditioned
// eigenvalue moves by about ‖E‖. Theorem 1 and the characteristic roots depend on each λ through
// λ + 1 ((38), (39), (43)), so the spectrum counts as resolved when
//   s ε ‖B‖_F <= kSpectrumRelativeAccuracy · |μ + 1|
// for every eigenvalue μ computed on every dense block. Blocks of one node are exact. Weights of
// one strongly connected block that differ by many orders of magnitude break it: the rounding
// of the largest swamps the smallest eigenvalues (weights 1e200 and 1e300 in one cycle give
// rounding ~1e285, far above eigenvalues ~1e200). Uniformly large weights do not (everything
// scales with them).
inline constexpr double kSpectrumRelativeAccuracy = 1e-6;

struct SpectrumPrecisionLoss {
  std::vector<int> nodes;                 // the block's nodes, ascending
  double rounding = 0;                    // s ε ‖B‖_F
  std::complex<double> eigenvalue{};      // the computed μ with the smallest |μ + 1| on the block
  double min_weight = 0, max_weight = 0;  // of the weights heard by the block's nodes
  bool converged = true;  // false: the QR iteration itself did not converge on the block
};

struct LaplacianBarSpectrum {
  // The leader's zero first, then the n follower eigenvalues sorted by real part, then
  // imaginary part, as computed in double precision. Empty when a block was too large or its
  // iteration did not converge.
  std::vector<std::complex<double>> eigenvalues;
  int largest_block = 0;  // nodes in the largest strongly connected component
  // The first block (in component order) whose eigenvalues are not resolved.
  std::optional<SpectrumPrecisionLoss> precision_loss;
  bool computed() const { return !eigenvalues.empty(); }
  bool resolved() const { return computed() && !precision_loss; }
};

// Never throws on a graph BuildGraph accepted: a block that does not converge is reported in
// precision_loss (converged = false) with no eigenvalues.
LaplacianBarSpectrum SpectrumLaplacianBar(const Graph& graph, int max_block = kMaxSpectrumBlock);

}  // namespace guk
