#include "engine/graph_spectrum.h"

#include <algorithm>
#include <limits>
#include <stdexcept>

#include <Eigen/Dense>

#include "engine/graph_components.h"

namespace guk {

namespace {

// The diagonal block of L̄ on one component's nodes: l̄_ii on the diagonal, −a_ij for the j
// heard inside the component (what is heard from outside lies below the block diagonal).
Eigen::MatrixXd ComponentBlock(const Graph& graph, const GraphComponents& components, int c) {
  const int size = components.size(c);
  const int* members = components.members.data() + components.start[c];
  Eigen::MatrixXd block = Eigen::MatrixXd::Zero(size, size);
  for (int a = 0; a < size; ++a) {
    const int i = members[a];
    block(a, a) = graph.degree[i];
    for (const GraphEntry& entry : graph.in_edges[i]) {
      if (components.component[entry.node] != c) continue;
      const int b = static_cast<int>(std::lower_bound(members, members + size, entry.node) -
                                     members);  // members are sorted
      block(a, b) -= entry.weight;
    }
  }
  return block;
}

}  // namespace

LaplacianBarSpectrum SpectrumLaplacianBar(const Graph& graph, int max_block) {
  LaplacianBarSpectrum out;
  const GraphComponents components = StronglyConnectedComponents(graph);
  for (int c = 0; c < components.count(); ++c) {
    out.largest_block = std::max(out.largest_block, components.size(c));
  }
  if (out.largest_block > max_block) return out;

  out.eigenvalues.reserve(graph.nodes);
  out.eigenvalues.push_back({0.0, 0.0});  // the leader: its row of L̄ is zero
  for (int c = 0; c < components.count(); ++c) {
    const int first = components.members[components.start[c]];
    if (components.size(c) == 1) {
      if (first != 0) out.eigenvalues.push_back({graph.degree[first], 0.0});  // exactly l̄_ii
      continue;
    }
    Eigen::EigenSolver<Eigen::MatrixXd> solver(ComponentBlock(graph, components, c),
                                               /*computeEigenvectors=*/false);
    if (solver.info() != Eigen::Success) {
      throw std::runtime_error(
          "SpectrumLaplacianBar: the eigenvalue iteration did not converge on "
          "a block of " +
          std::to_string(components.size(c)) + " nodes");
    }
    const Eigen::VectorXcd& values = solver.eigenvalues();
    out.eigenvalues.insert(out.eigenvalues.end(), values.data(), values.data() + values.size());
  }
  std::sort(out.eigenvalues.begin() + 1, out.eigenvalues.end(),
            [](const std::complex<double>& a, const std::complex<double>& b) {
              return a.real() != b.real() ? a.real() < b.real() : a.imag() < b.imag();
            });
  return out;
}

std::vector<std::complex<double>> EigenvaluesLaplacianBar(const Graph& graph) {
  return SpectrumLaplacianBar(graph, std::numeric_limits<int>::max()).eigenvalues;
}

}  // namespace guk
