#include "engine/graph_spectrum.h"

#include <algorithm>
#include <limits>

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

// The block's nodes and the range of the weights they hear (from inside the block or not: both
// are in its entries of L̄).
SpectrumPrecisionLoss BlockFacts(const Graph& graph, const GraphComponents& components, int c) {
  SpectrumPrecisionLoss facts;
  const int* members = components.members.data() + components.start[c];
  facts.nodes.assign(members, members + components.size(c));
  facts.min_weight = std::numeric_limits<double>::infinity();
  for (const int i : facts.nodes) {
    for (const GraphEntry& entry : graph.in_edges[i]) {
      facts.min_weight = std::min(facts.min_weight, entry.weight);
      facts.max_weight = std::max(facts.max_weight, entry.weight);
    }
  }
  return facts;
}

// ‖B‖_F without overflow: entries up to the largest double square to +∞.
double FrobeniusNorm(const Eigen::MatrixXd& block) {
  const double scale = block.cwiseAbs().maxCoeff();
  return scale == 0.0 ? 0.0 : scale * (block / scale).norm();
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
    const Eigen::MatrixXd block = ComponentBlock(graph, components, c);
    Eigen::EigenSolver<Eigen::MatrixXd> solver(block, /*computeEigenvectors=*/false);
    if (solver.info() != Eigen::Success) {
      out.precision_loss = BlockFacts(graph, components, c);
      out.precision_loss->converged = false;
      out.eigenvalues.clear();
      return out;
    }
    const Eigen::VectorXcd& values = solver.eigenvalues();
    if (!out.precision_loss) {
      const double rounding = static_cast<double>(components.size(c)) *
                              std::numeric_limits<double>::epsilon() * FrobeniusNorm(block);
      const std::complex<double>* nearest =
          std::min_element(values.data(), values.data() + values.size(),
                           [](std::complex<double> a, std::complex<double> b) {
                             return std::abs(a + 1.0) < std::abs(b + 1.0);
                           });
      if (!(rounding <= kSpectrumRelativeAccuracy * std::abs(*nearest + 1.0))) {
        out.precision_loss = BlockFacts(graph, components, c);
        out.precision_loss->rounding = rounding;
        out.precision_loss->eigenvalue = *nearest;
      }
    }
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
