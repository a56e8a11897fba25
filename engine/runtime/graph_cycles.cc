#include "engine/runtime/graph_cycles.h"

#include <algorithm>
#include <functional>
#include <queue>

namespace rir {

std::vector<int> TopologicalOrder(const std::vector<std::vector<int>>& edges) {
  const int n = static_cast<int>(edges.size());
  std::vector<int> indegree(n, 0);
  for (const auto& succ : edges) {
    for (int v : succ) ++indegree[v];
  }
  std::priority_queue<int, std::vector<int>, std::greater<int>> ready;
  for (int i = 0; i < n; ++i) {
    if (indegree[i] == 0) ready.push(i);
  }
  std::vector<int> order;
  order.reserve(n);
  while (!ready.empty()) {
    const int u = ready.top();
    ready.pop();
    order.push_back(u);
    for (int v : edges[u]) {
      if (--indegree[v] == 0) ready.push(v);
    }
  }
  return order;
}

namespace {

// Tarjan's strongly connected components (recursive; graphs are small).
class Scc {
 public:
  explicit Scc(const std::vector<std::vector<int>>& edges)
      : edges_(edges),
        index_(edges.size(), -1),
        low_(edges.size(), 0),
        on_stack_(edges.size(), false),
        component_(edges.size(), -1) {
    for (int v = 0; v < static_cast<int>(edges.size()); ++v) {
      if (index_[v] < 0) Visit(v);
    }
  }
  const std::vector<int>& component() const { return component_; }

 private:
  void Visit(int v) {
    index_[v] = low_[v] = next_index_++;
    stack_.push_back(v);
    on_stack_[v] = true;
    for (int w : edges_[v]) {
      if (index_[w] < 0) {
        Visit(w);
        low_[v] = std::min(low_[v], low_[w]);
      } else if (on_stack_[w]) {
        low_[v] = std::min(low_[v], index_[w]);
      }
    }
    if (low_[v] != index_[v]) return;
    int w;
    do {
      w = stack_.back();
      stack_.pop_back();
      on_stack_[w] = false;
      component_[w] = components_;
    } while (w != v);
    ++components_;
  }

  const std::vector<std::vector<int>>& edges_;
  std::vector<int> index_, low_;
  std::vector<bool> on_stack_;
  std::vector<int> component_;
  std::vector<int> stack_;
  int next_index_ = 0;
  int components_ = 0;
};

// Shortest path start -> ... -> start inside one component (BFS).
std::vector<int> ShortestCycle(const std::vector<std::vector<int>>& edges,
                               const std::vector<int>& component, int start) {
  std::vector<int> parent(edges.size(), -2);
  std::queue<int> queue;
  queue.push(start);
  parent[start] = -1;
  while (!queue.empty()) {
    const int u = queue.front();
    queue.pop();
    for (int v : edges[u]) {
      if (component[v] != component[start]) continue;
      if (v == start) {
        std::vector<int> cycle;
        for (int w = u; w != -1; w = parent[w]) cycle.push_back(w);
        std::reverse(cycle.begin(), cycle.end());
        return cycle;
      }
      if (parent[v] == -2) {
        parent[v] = u;
        queue.push(v);
      }
    }
  }
  return {};
}

}  // namespace

std::vector<std::vector<int>> FindCycles(
    const std::vector<std::vector<int>>& edges) {
  const Scc scc(edges);
  const std::vector<int>& component = scc.component();
  std::vector<bool> done(edges.size(), false);
  std::vector<std::vector<int>> cycles;
  // Visiting nodes in index order makes each component's first visited node
  // its lowest-index one.
  for (int v = 0; v < static_cast<int>(edges.size()); ++v) {
    if (done[component[v]]) continue;
    std::vector<int> cycle = ShortestCycle(edges, component, v);
    if (cycle.empty()) continue;  // a single node without a self-loop
    done[component[v]] = true;
    cycles.push_back(std::move(cycle));
  }
  return cycles;
}

}  // namespace rir
