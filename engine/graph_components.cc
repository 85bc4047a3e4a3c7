#include "engine/graph_components.h"

#include <algorithm>
#include <utility>

namespace guk {

GraphComponents StronglyConnectedComponents(const Graph& graph) {
  const int n = graph.nodes;
  std::vector<int> index(n, -1), low(n, 0), stack;
  std::vector<char> on_stack(n, 0);
  GraphComponents out;
  out.component.assign(n, -1);
  out.start.push_back(0);
  out.members.reserve(n);
  // The explicit call stack: (node, next in-edge of it to look at).
  std::vector<std::pair<int, std::size_t>> call;
  int next_index = 0;
  for (int root = 0; root < n; ++root) {
    if (index[root] >= 0) continue;
    call.push_back({root, 0});
    while (!call.empty()) {
      auto& [v, k] = call.back();
      if (k == 0 && index[v] < 0) {
        index[v] = low[v] = next_index++;
        stack.push_back(v);
        on_stack[v] = 1;
      }
      if (k < graph.in_edges[v].size()) {
        const int w = graph.in_edges[v][k++].node;
        if (index[w] < 0) {
          call.push_back({w, 0});  // may invalidate v and k: nothing uses them after this
        } else if (on_stack[w]) {
          low[v] = std::min(low[v], index[w]);
        }
        continue;
      }
      if (low[v] == index[v]) {
        // v is the root of a component: everything above it on the stack belongs to it.
        const int c = out.count();
        const std::size_t first = out.members.size();
        int w;
        do {
          w = stack.back();
          stack.pop_back();
          on_stack[w] = 0;
          out.component[w] = c;
          out.members.push_back(w);
        } while (w != v);
        std::sort(out.members.begin() + static_cast<std::ptrdiff_t>(first), out.members.end());
        out.start.push_back(static_cast<int>(out.members.size()));
      }
      const int done = v;
      call.pop_back();
      if (!call.empty()) low[call.back().first] = std::min(low[call.back().first], low[done]);
    }
  }
  return out;
}

}  // namespace guk
