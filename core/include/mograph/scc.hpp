// Strongly connected components (Tarjan 1972), and the motion-graph pruning Kovar et al. use:
// keep only the largest component so every node can reach every other and no walk dead-ends.
#pragma once
#include <utility>
#include <vector>

#include "mograph/motion_graph.hpp"

namespace mograph {

// Component id of every node 0..n-1 (ids 0..count-1, in the order Tarjan completes them, which
// is a reverse topological order of the condensation). Iterative: no recursion, so a graph with
// millions of nodes cannot overflow the stack. Edges with an endpoint outside [0, n) throw
// InputError.
std::vector<int> strongly_connected_components(int n, const std::vector<std::pair<int, int>>& edges,
                                               int* count = nullptr);

// Keep the component with the most nodes (ties: the one holding the lowest node index), drop
// every other node and every edge that leaves it; nodes and edges are renumbered in their old
// order and the adjacency is rebuilt. Clips are kept as they are.
void keep_largest_component(MotionGraph& g);

}  // namespace mograph
