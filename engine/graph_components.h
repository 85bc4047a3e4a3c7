#pragma once

// Strongly connected components of the communication graph Ḡ along "i hears j" (i → j for
// every in-edge of i). Ordering the nodes by component makes L̄ block triangular (the
// condensation is a DAG), which is what the exact spectrum and the structural rank rest on.

#include <vector>

#include "engine/graph.h"

namespace guk {

struct GraphComponents {
  std::vector<int> component;  // component[i]: the component of node i (nodes)
  std::vector<int> start;      // component c holds members[start[c] .. start[c+1]) (count + 1)
  std::vector<int> members;    // the nodes grouped by component, ascending in each (nodes)

  int count() const { return static_cast<int>(start.size()) - 1; }
  int size(int c) const { return start[c + 1] - start[c]; }
};

// Tarjan's algorithm without recursion (a chain of 10⁵ robots would overflow the call stack),
// O(nodes + edges). Components come out in reverse topological order of the condensation: a
// component comes after every component it hears, so the leader's {0} is component 0.
GraphComponents StronglyConnectedComponents(const Graph& graph);

}  // namespace guk
