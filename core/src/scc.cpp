#include "mograph/scc.hpp"

#include <algorithm>
#include <string>

#include "mograph/error.hpp"

namespace mograph {

namespace {

// Compressed adjacency (CSR): start[v]..start[v+1] index into `target`.
struct Adjacency {
    std::vector<int> start, target;
};

Adjacency adjacency(int n, const std::vector<std::pair<int, int>>& edges) {
    Adjacency a;
    a.start.assign(size_t(n) + 1, 0);
    a.target.resize(edges.size());
    for (size_t e = 0; e < edges.size(); ++e) {
        auto [u, v] = edges[e];
        if (u < 0 || u >= n || v < 0 || v >= n)
            throw InputError("strongly_connected_components: edge " + std::to_string(e) + " (" +
                             std::to_string(u) + " -> " + std::to_string(v) + ") has a node outside 0.." +
                             std::to_string(n - 1));
        ++a.start[u + 1];
    }
    for (int v = 0; v < n; ++v) a.start[v + 1] += a.start[v];
    std::vector<int> fill(a.start.begin(), a.start.end() - 1);
    for (auto [u, v] : edges) a.target[fill[u]++] = v;
    return a;
}

// Tarjan with an explicit call stack: each frame is (node, next edge slot to look at).
class Tarjan {
public:
    Tarjan(const Adjacency& g, int n) : g_(g), index_(n, kUnvisited), low_(n, 0), comp_(n, -1), on_stack_(n, 0) {}

    std::vector<int> run(int n, int* count) {
        for (int root = 0; root < n; ++root)
            if (index_[root] == kUnvisited) walk_from(root);
        if (count) *count = components_;
        return std::move(comp_);
    }

private:
    static constexpr int kUnvisited = -1;

    void enter(int v) {
        index_[v] = low_[v] = next_index_++;
        stack_.push_back(v);
        on_stack_[v] = 1;
        calls_.push_back({v, g_.start[v]});
    }

    // All of v's edges done: v roots a component if nothing below reached higher.
    void leave(int done) {
        if (low_[done] == index_[done]) {
            int w;
            do {
                w = stack_.back();
                stack_.pop_back();
                on_stack_[w] = 0;
                comp_[w] = components_;
            } while (w != done);
            ++components_;
        }
        calls_.pop_back();
        if (!calls_.empty()) {  // "return" to the parent: propagate low
            int parent = calls_.back().first;
            low_[parent] = std::min(low_[parent], low_[done]);
        }
    }

    void walk_from(int root) {
        enter(root);
        while (!calls_.empty()) {
            auto& [v, slot] = calls_.back();
            if (slot >= g_.start[v + 1]) {
                leave(v);
                continue;
            }
            int w = g_.target[slot++];
            if (index_[w] == kUnvisited) enter(w);  // "recurse" into w
            else if (on_stack_[w]) low_[v] = std::min(low_[v], index_[w]);
        }
    }

    const Adjacency& g_;
    std::vector<int> index_, low_, comp_;
    std::vector<char> on_stack_;
    std::vector<int> stack_;                  // Tarjan's node stack
    std::vector<std::pair<int, int>> calls_;  // DFS stack
    int next_index_ = 0, components_ = 0;
};

}  // namespace

std::vector<int> strongly_connected_components(int n, const std::vector<std::pair<int, int>>& edges,
                                               int* count) {
    if (n < 0) throw InputError("strongly_connected_components: negative node count");
    const Adjacency g = adjacency(n, edges);
    return Tarjan(g, n).run(n, count);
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

    // Compacted in place: the edges of a large graph are most of its memory.
    std::vector<int> renumber(n, -1);
    int kept_nodes = 0;
    for (int v = 0; v < n; ++v)
        if (comp[v] == best) {
            renumber[v] = kept_nodes;
            g.nodes[size_t(kept_nodes++)] = g.nodes[size_t(v)];
        }
    g.nodes.resize(size_t(kept_nodes));
    size_t kept_edges = 0;
    for (size_t i = 0; i < g.edges.size(); ++i) {
        const int from = renumber[g.edges[i].from], to = renumber[g.edges[i].to];
        if (from < 0 || to < 0) continue;
        if (kept_edges != i) g.edges[kept_edges] = g.edges[i];
        g.edges[kept_edges].from = from;
        g.edges[kept_edges].to = to;
        ++kept_edges;
    }
    g.edges.resize(kept_edges);
    g.rebuild_adjacency();
}

}  // namespace mograph
