// Tarjan's SCC on graphs whose components are known by hand, and the motion-graph pruning.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <set>

#include "mograph/error.hpp"
#include "mograph/scc.hpp"

using namespace mograph;

namespace {
// The partition as sets of nodes, independent of the component numbering.
std::set<std::set<int>> partition(const std::vector<int>& comp) {
    std::map<int, std::set<int>> by;
    for (int v = 0; v < int(comp.size()); ++v) by[comp[v]].insert(v);
    std::set<std::set<int>> out;
    for (auto& [c, s] : by) out.insert(s);
    return out;
}
}  // namespace

TEST(Scc, OneCycleIsOneComponent) {
    int count = 0;
    auto comp = strongly_connected_components(4, {{0, 1}, {1, 2}, {2, 3}, {3, 0}}, &count);
    EXPECT_EQ(count, 1);
    EXPECT_EQ(partition(comp), (std::set<std::set<int>>{{0, 1, 2, 3}}));
}

TEST(Scc, ChainIsAllSingletons) {
    int count = 0;
    auto comp = strongly_connected_components(5, {{0, 1}, {1, 2}, {2, 3}, {3, 4}}, &count);
    EXPECT_EQ(count, 5);
    EXPECT_EQ(partition(comp), (std::set<std::set<int>>{{0}, {1}, {2}, {3}, {4}}));
    // Tarjan completes sinks first: the chain's end gets id 0, its start the last id.
    EXPECT_EQ(comp[4], 0);
    EXPECT_EQ(comp[0], 4);
}

TEST(Scc, SelfLoopsAndIsolatedNodes) {
    int count = 0;
    auto comp = strongly_connected_components(3, {{0, 0}, {1, 1}, {0, 1}}, &count);
    EXPECT_EQ(count, 3);
    EXPECT_EQ(partition(comp), (std::set<std::set<int>>{{0}, {1}, {2}}));
    auto none = strongly_connected_components(0, {}, &count);
    EXPECT_EQ(count, 0);
    EXPECT_TRUE(none.empty());
}

TEST(Scc, TwoComponentsOfKnownSizeJoinedOneWay) {
    // {0,1,2} a triangle, {3,4,5,6} a cycle with a chord, 2 -> 3 one way, 7 a dangling tail.
    std::vector<std::pair<int, int>> e = {{0, 1}, {1, 2}, {2, 0}, {2, 3}, {3, 4}, {4, 5},
                                          {5, 6}, {6, 3}, {4, 6}, {6, 7}};
    int count = 0;
    auto comp = strongly_connected_components(8, e, &count);
    EXPECT_EQ(count, 3);
    EXPECT_EQ(partition(comp), (std::set<std::set<int>>{{0, 1, 2}, {3, 4, 5, 6}, {7}}));
}

TEST(Scc, NestedCyclesAndParallelEdges) {
    // Figure eight through node 0 plus duplicates: one component.
    std::vector<std::pair<int, int>> e = {{0, 1}, {1, 0}, {0, 2}, {2, 3}, {3, 0}, {0, 1}, {3, 0}};
    int count = 0;
    auto comp = strongly_connected_components(4, e, &count);
    EXPECT_EQ(count, 1);
    EXPECT_EQ(partition(comp).size(), 1u);
}

TEST(Scc, LongChainAndLongCycleDoNotRecurse) {
    const int n = 1'000'000;  // recursion this deep would overflow the stack
    std::vector<std::pair<int, int>> e;
    for (int v = 0; v + 1 < n; ++v) e.push_back({v, v + 1});
    int count = 0;
    strongly_connected_components(n, e, &count);
    EXPECT_EQ(count, n);
    e.push_back({n - 1, 0});
    auto comp = strongly_connected_components(n, e, &count);
    EXPECT_EQ(count, 1);
    EXPECT_TRUE(std::all_of(comp.begin(), comp.end(), [](int c) { return c == 0; }));
}

TEST(Scc, BadEdgeIsAnInputError) {
    EXPECT_THROW(strongly_connected_components(3, {{0, 3}}), InputError);
    EXPECT_THROW(strongly_connected_components(3, {{-1, 0}}), InputError);
}

TEST(Scc, KeepLargestComponentRenumbers) {
    MotionGraph g;
    g.nodes.resize(6);
    for (int v = 0; v < 6; ++v) g.nodes[v].frame = 10 * v;
    auto edge = [&](int a, int b) { GraphEdge e; e.from = a; e.to = b; e.a_first = 100 * a + b; g.edges.push_back(e); };
    edge(0, 1);           // 0 is a source: dropped
    edge(1, 2); edge(2, 3); edge(3, 1);  // the largest component {1,2,3}
    edge(3, 4);           // into {4,5}: dropped with it
    edge(4, 5); edge(5, 4);
    edge(2, 2);           // a self loop inside the component stays
    g.rebuild_adjacency();
    keep_largest_component(g);
    ASSERT_EQ(g.node_count(), 3);
    EXPECT_EQ(g.nodes[0].frame, 10);
    EXPECT_EQ(g.nodes[1].frame, 20);
    EXPECT_EQ(g.nodes[2].frame, 30);
    ASSERT_EQ(g.edge_count(), 4);
    // Old order kept: 1->2, 2->3, 3->1, 2->2 became 0->1, 1->2, 2->0, 1->1.
    EXPECT_EQ(g.edges[0].a_first, 102);
    EXPECT_EQ(g.edges[0].from, 0); EXPECT_EQ(g.edges[0].to, 1);
    EXPECT_EQ(g.edges[2].from, 2); EXPECT_EQ(g.edges[2].to, 0);
    EXPECT_EQ(g.edges[3].from, 1); EXPECT_EQ(g.edges[3].to, 1);
    ASSERT_EQ(g.out.size(), 3u);
    EXPECT_EQ(g.out[1], (std::vector<int>{1, 3}));
}
