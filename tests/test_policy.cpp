// Policies (policy.hpp): the greedy edge by hand on a hand-made table, the Q-table and graph-shape
// hashes, and the JSON file (exact doubles, every field validated by name).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "mograph/error.hpp"
#include "mograph/policy.hpp"
#include "mograph/q_learning.hpp"
#include "hand_graphs.hpp"

using namespace mograph;

namespace {
using test::edge;
using test::small_graph;

// Node 0 leaves by edges 0 and 1, node 1 by edges 2 and 3.
MotionGraph two_nodes() {
    MotionGraph g;
    g.nodes.resize(2);
    g.edges = {edge(0, 1, 0, 1, 0), edge(0, 0, 1, 0, 0), edge(1, 0, 0, 1, 0), edge(1, 1, -1, 0, 0)};
    g.rebuild_adjacency();
    return g;
}

Policy table(const MotionGraph& g, std::vector<double> q) {
    Policy p;
    p.mode = StateMode::Paper;
    p.directions = {0.0, 1.0};
    p.nodes = g.node_count();
    p.edges = g.edge_count();
    p.q = std::move(q);
    p.graph_shape = graph_shape_hash(g);
    return p;
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }
}  // namespace

TEST(Policy, GreedyEdgeIsTheLargestQAmongTheNodesOwnEdges) {
    MotionGraph g = two_nodes();
    //                       ctx 0: e0   e1   e2   e3      ctx 1: e0   e1   e2    e3
    Policy p = table(g, {0.1, 0.5, 9.0, 0.2, /**/ 0.3, 0.3, -1.0, -2.0});
    EXPECT_EQ(p.contexts(), 2);
    EXPECT_EQ(p.at(1, 2), -1.0);
    EXPECT_EQ(p.greedy_edge(g, 0, 0), 1);  // edge 2 has the larger Q, but it leaves node 1
    EXPECT_EQ(p.greedy_edge(g, 1, 0), 2);
    EXPECT_EQ(p.greedy_edge(g, 0, 1), 0);  // a tie goes to the lower edge index
    EXPECT_EQ(p.greedy_edge(g, 1, 1), 2);  // all negative: still the largest
    p.q[0] = -0.0;
    p.q[1] = 0.0;
    p.q[2] = p.q[3] = 0;
    EXPECT_EQ(p.greedy_edge(g, 0, 0), 0);  // -0 == +0: a tie
}

TEST(Policy, HashesSeeEveryBitAndTheWiring) {
    MotionGraph g = two_nodes();
    Policy a = table(g, {0.1, 0.5, 9.0, 0.2, 0.3, 0.3, -1.0, -2.0});
    Policy b = a;
    EXPECT_EQ(q_table_hash(a), q_table_hash(b));
    EXPECT_EQ(q_table_hash(a).size(), 16u);
    b.q[5] = std::nextafter(b.q[5], 1.0);  // one ulp
    EXPECT_NE(q_table_hash(a), q_table_hash(b));
    b = a;
    b.schedule = "other provenance";  // not part of the table
    b.seed = 99;
    EXPECT_EQ(q_table_hash(a), q_table_hash(b));
    b = a;
    b.mode = StateMode::Relative;
    b.bins = 2;  // same number of contexts, other state model
    EXPECT_NE(q_table_hash(a), q_table_hash(b));
    // The shape hash: the same counts wired differently differ; a copy does not.
    MotionGraph rewired = two_nodes();
    std::swap(rewired.edges[0].to, rewired.edges[1].to);
    rewired.rebuild_adjacency();
    EXPECT_EQ(graph_shape_hash(two_nodes()), graph_shape_hash(g));
    EXPECT_NE(graph_shape_hash(rewired), graph_shape_hash(g));
    EXPECT_NO_THROW(check_policy_matches(a, g));
    EXPECT_THROW(check_policy_matches(a, rewired), InputError);
}

TEST(Policy, JsonKeepsEveryDoubleAndFieldExactly) {
    MotionGraph g = two_nodes();
    const double tiny = std::numeric_limits<double>::denorm_min();
    Policy p = table(g, {0.1, 1.0 / 3, -1e-300, tiny, 1e300, -0.0, 2.0 / 3, -7.25});
    p.directions = {0.0, 2.0943951023931953};
    p.schedule = "2500:+x,2500:120deg";
    p.seed = 18446744073709551557ull;  // above 2^63
    p.mu = 0.1;
    p.gamma = 0.9;
    p.epsilon = 1.0 / 7;
    p.gamma_per_second = true;
    p.episodes = 5000;
    p.max_steps = 50;
    Policy r = policy_from_text(policy_to_json(p).dump(), "p.json");
    ASSERT_EQ(r.q.size(), p.q.size());
    for (size_t i = 0; i < p.q.size(); ++i) EXPECT_TRUE(same_bits(r.q[i], p.q[i])) << i << ": " << r.q[i];
    EXPECT_EQ(q_table_hash(r), q_table_hash(p));
    EXPECT_TRUE(same_bits(r.directions[1], p.directions[1]));
    EXPECT_EQ(r.schedule, p.schedule);
    EXPECT_EQ(r.seed, p.seed);
    EXPECT_TRUE(same_bits(r.epsilon, p.epsilon));
    EXPECT_EQ(r.gamma_per_second, true);
    EXPECT_EQ(r.episodes, 5000);
    EXPECT_EQ(r.max_steps, 50);
    EXPECT_EQ(r.graph_shape, graph_shape_hash(g));
    EXPECT_EQ(r.greedy_edge(g, 0, 1), p.greedy_edge(g, 0, 1));
}

TEST(Policy, JsonRoundTripsAndValidates) {
    MotionGraph g = small_graph();
    Environment env(g);
    QLearner ql(env, training_preset("exp2-1"), QParams{});
    ql.train_some(500);
    Policy p = ql.policy();
    std::string text = policy_to_json(p).dump();
    Policy r = policy_from_text(text, "p.json");
    EXPECT_EQ(q_table_hash(r), q_table_hash(p));
    EXPECT_EQ(r.directions.size(), 4u);
    EXPECT_EQ(r.episodes, 500);
    check_policy_matches(r, g);

    auto error_of = [](const nlohmann::json& j) {
        try { policy_from_json(j, "p.json"); } catch (const ParseError& e) { return std::string(e.what()); }
        return std::string();
    };
    nlohmann::json j = policy_to_json(p);
    j["q"].erase(0);
    EXPECT_NE(error_of(j).find("p.json: field 'q': expected 28 values"), std::string::npos) << error_of(j);
    j = policy_to_json(p);
    j["q"][3] = 1.5;
    EXPECT_NE(error_of(j).find("field 'q_hash'"), std::string::npos);
    j = policy_to_json(p);
    j["mode"] = "sideways";
    EXPECT_NE(error_of(j).find("field 'mode'"), std::string::npos);
    j = policy_to_json(p);
    j.erase("edges");
    EXPECT_NE(error_of(j).find("field 'edges': missing"), std::string::npos);
    EXPECT_THROW(policy_from_text("{not json", "p.json"), ParseError);
    MotionGraph other = small_graph();
    other.edges.pop_back();
    other.rebuild_adjacency();
    EXPECT_THROW(check_policy_matches(r, other), InputError);
    MotionGraph rewired = small_graph();
    std::swap(rewired.edges[0].to, rewired.edges[1].to);  // same counts, other wiring
    rewired.rebuild_adjacency();
    EXPECT_THROW(check_policy_matches(r, rewired), InputError);
}
