#include "mograph/scc.hpp"

#include <algorithm>
#include <string>

#include "mograph/error.hpp"

namespace mograph {

std::vector<int> strongly_connected_components(int n, const std::vector<std::pair<int, int>>& edges,
                                               int* count) {
    if (n < 0) throw InputError("strongly_connected_components: negative node count");
    // Compressed adjacency (CSR): start[v]..start[v+1] index into `target`.
    std::vector<int> start(size_t(n) + 1, 0), target(edges.size());
    for (size_t e = 0; e < edges.size(); ++e) {
        auto [u, v] = edges[e];
        if (u < 0 || u >= n || v < 0 || v >= n)
            throw InputError("strongly_connected_components: edge " + std::to_string(e) + " (" +
                             std::to_string(u) + " -> " + std::to_string(v) + ") has a node outside 0.." +
                             std::to_string(n - 1));
        ++start[u + 1];
    }
    for (int v = 0; v < n; ++v) start[v + 1] += start[v];
    {
        std::vector<int> fill(start.begin(), start.end() - 1);
        for (auto [u, v] : edges) target[fill[u]++] = v;
    }

    // Tarjan with an explicit call stack: each frame is (node, next edge slot to look at).
    const int kUnvisited = -1;
    std::vector<int> index(n, kUnvisited), low(n, 0), comp(n, -1);
    std::vector<char> on_stack(n, 0);
    std::vector<int> stack;                      // Tarjan's node stack
    std::vector<std::pair<int, int>> calls;      // DFS stack
    int next_index = 0, components = 0;

    for (int root = 0; root < n; ++root) {
        if (index[root] != kUnvisited) continue;
        calls.push_back({root, start[root]});
        index[root] = low[root] = next_index++;
        stack.push_back(root);
        on_stack[root] = 1;
        while (!calls.empty()) {
            auto& [v, slot] = calls.back();
            if (slot < start[v + 1]) {
                int w = target[slot++];
                if (index[w] == kUnvisited) {  // "recurse" into w
                    index[w] = low[w] = next_index++;
                    stack.push_back(w);
                    on_stack[w] = 1;
                    calls.push_back({w, start[w]});
                } else if (on_stack[w]) {
                    low[v] = std::min(low[v], index[w]);
                }
                continue;
            }
            // All of v's edges done: v roots a component if nothing below reached higher.
            const int done = v;
            if (low[done] == index[done]) {
                int w;
                do {
                    w = stack.back();
                    stack.pop_back();
                    on_stack[w] = 0;
                    comp[w] = components;
                } while (w != done);
                ++components;
            }
            calls.pop_back();
            if (!calls.empty()) {  // "return" to the parent: propagate low
                int parent = calls.back().first;
                low[parent] = std::min(low[parent], low[done]);
            }
        }
    }
    if (count) *count = components;
    return comp;
}

void keep_largest_component(MotionGraph& g) {
    const int n = g.node_count();
    if (n == 0) { g.edges.clear(); g.rebuild_adjacency(); return; }
    std::vector<std::pair<int, int>> pairs;
    pairs.reserve(g.edges.size());
    for (auto& e : g.edges) pairs.push_back({e.from, e.to});
    int count = 0;
    std::vector<int> comp = strongly_connected_components(n, pairs, &count);

    std::vector<int> size(count, 0), first(count, n);
    for (int v = 0; v < n; ++v) { ++size[comp[v]]; first[comp[v]] = std::min(first[comp[v]], v); }
    int best = 0;
    for (int c = 1; c < count; ++c)
        if (size[c] > size[best] || (size[c] == size[best] && first[c] < first[best])) best = c;

    std::vector<int> renumber(n, -1);
    std::vector<GraphNode> nodes;
    for (int v = 0; v < n; ++v)
        if (comp[v] == best) { renumber[v] = int(nodes.size()); nodes.push_back(g.nodes[v]); }
    std::vector<GraphEdge> edges;
    for (auto e : g.edges) {
        if (renumber[e.from] < 0 || renumber[e.to] < 0) continue;
        e.from = renumber[e.from];
        e.to = renumber[e.to];
        edges.push_back(e);
    }
    g.nodes = std::move(nodes);
    g.edges = std::move(edges);
    g.rebuild_adjacency();
}

}  // namespace mograph
