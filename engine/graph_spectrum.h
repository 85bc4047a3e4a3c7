#pragma once

// The eigenvalues of L̄ block by block. Ordered by strongly connected component, L̄ is block
// triangular (the condensation is a DAG), so its spectrum is the union of the diagonal blocks'
// spectra: a block of one node contributes its diagonal entry l̄_ii exactly, and a dense
// eigen-solver sees only the blocks of cycles. A tree or a chain of 10⁵ robots is then exact
// and O(n); a dense solver on the whole of a defective L̄ (a tree's is 1 repeated n times)
// would have scattered its eigenvalues by ~1e-2 into the complex plane.

#include <complex>
#include <vector>

#include "engine/graph.h"

namespace guk {

// Blocks larger than this are not solved (dense eigenvalues are O(s³) time and O(s²) memory;
// measured 0.5 s at 500 nodes, 3.7 s at 1000 and 19 s at 2000).
inline constexpr int kMaxSpectrumBlock = 500;

struct LaplacianBarSpectrum {
  // The leader's zero first, then the n follower eigenvalues sorted by real part, then
  // imaginary part. Empty when a block was too large.
  std::vector<std::complex<double>> eigenvalues;
  int largest_block = 0;  // nodes in the largest strongly connected component
  bool computed() const { return !eigenvalues.empty(); }
};

// Throws std::runtime_error if the dense iteration on a block does not converge.
LaplacianBarSpectrum SpectrumLaplacianBar(const Graph& graph, int max_block = kMaxSpectrumBlock);

}  // namespace guk
