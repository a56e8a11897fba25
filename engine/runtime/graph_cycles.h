#pragma once
// Graph algorithms for validation, on nodes 0..n-1 with `edges[u]` listing
// the successors of u (duplicates allowed).

#include <vector>

namespace rir {

// Kahn's algorithm; among nodes ready at the same time the lowest index goes
// first, so the order is the file order wherever dependencies allow. Nodes
// on or behind a cycle are missing from the result.
std::vector<int> TopologicalOrder(const std::vector<std::vector<int>>& edges);

// One cycle per strongly connected component that has one: the shortest
// cycle through the component's lowest-index node, starting there, in edge
// order (u -> v -> ... -> back to u). Sorted by starting node.
std::vector<std::vector<int>> FindCycles(
    const std::vector<std::vector<int>>& edges);

}  // namespace rir
