#include <gtest/gtest.h>

#include <cmath>

#include "mograph/detmath.hpp"
#include "mograph/error.hpp"
#include "mograph/q_learning.hpp"
#include "mograph/value_iteration.hpp"
#include "hand_graphs.hpp"

using namespace mograph;

namespace {
using test::edge;
using test::small_graph;
double max_abs_diff(const std::vector<double>& a, const std::vector<double>& b) {
    double m = 0;
    for (size_t i = 0; i < a.size(); ++i) m = std::max(m, std::fabs(a[i] - b[i]));
    return m;
}
}  // namespace

TEST(QLearning, RelativeModeConvergesToValueIteration) {
    MotionGraph g = small_graph();
    EnvOptions o;
    o.mode = StateMode::Relative;
    o.bins = 4;
    Environment env(g, o);
    QParams p;
    p.epsilon = 0.5;
    p.mu = 0.2;
    p.seed = 7;
    QLearner ql(env, parse_training_schedule("4000:+x"), p);
    ql.train();
    ViParams vp;
    vp.gamma = p.gamma;
    ViResult vi = value_iteration_relative(env, vp);
    ASSERT_TRUE(vi.converged);
    double d = max_abs_diff(ql.q(), vi.q);
    std::printf("relative: max |Q - Q*| = %.3g after %ld episodes (VI %d sweeps)\n", d, ql.episodes_done(), vi.iterations);
    EXPECT_LT(d, 1e-3);
    // Independent check of one VI entry: Q*(bin 1, edge 0) = r + gamma V*(bin 1, node 1).
    EXPECT_NEAR(vi.q[1 * 7 + 0], env.bin_reward(1, 0) + 0.9 * vi.v[1 * 3 + 1], 1e-12);
    EXPECT_NEAR(model_mean_reward(env, ql.q(), 50), model_mean_reward(env, vi.q, 50), 1e-12);
}

TEST(QLearning, PaperModeWithoutTurnsConvergesToValueIteration_PerSecondDiscount) {
    MotionGraph g = small_graph();
    for (auto& e : g.edges) e.dyaw = 0;  // headings never drift: the paper state is Markov
    Environment env(g);
    QParams p;
    p.epsilon = 0.5;
    p.mu = 0.2;
    p.gamma_per_second = true;
    QLearner ql(env, parse_training_schedule("3000:30deg"), p);
    ql.train();
    ViParams vp;
    vp.gamma_per_second = true;
    ViResult vi = value_iteration_fixed_direction(env, parse_direction("30deg"), vp);
    double d = max_abs_diff(ql.q(), vi.q);
    std::printf("paper, gamma^duration: max |Q - Q*| = %.3g\n", d);
    EXPECT_LT(d, 1e-3);
    // Hand check: edge 6 (self loop, 0.3 s): Q* = r + 0.9^0.3 V*(2).
    double r6 = reward_eq4(-0.2, 0.3, std::cos(det::kPi / 6), std::sin(det::kPi / 6));
    EXPECT_NEAR(vi.q[6], r6 + std::pow(0.9, 0.3) * vi.v[2], 1e-9);
}

TEST(QLearning, GreedyTakesTheOnlyEdgeThatWalksPlusX) {
    // One hub node with four self loops; only edge 2 walks +x (the character faces +z, yaw 0,
    // so local +x is world +x). Edge 2 is not the lowest index, so "lowest index" cannot pass.
    MotionGraph g;
    g.nodes.resize(2);
    g.edges = {edge(0, 0, 0, 1, 0), edge(0, 0, -1, 0, 0), edge(0, 1, 1, 0, 0), edge(0, 0, 0, -1, 0),
               edge(1, 0, 0, 1, 0), edge(1, 0, 1, 0, 0)};
    g.rebuild_adjacency();
    Environment env(g);
    QLearner ql(env, training_preset("exp1"), QParams{});
    ql.train();
    Policy pol = ql.policy();
    EXPECT_EQ(pol.greedy_edge(g, 0, 0), 2);
    EXPECT_EQ(pol.greedy_edge(g, 1, 0), 5);
    EXPECT_EQ(ql.returns().size(), 10000u);
    // The last training episode walks +x almost all the time (epsilon = 0.1 explores).
    double sum = 0;
    for (double r : ql.last_episode().rewards) sum += r;
    EXPECT_GT(sum / ql.last_episode().rewards.size(), 0.7);
    EXPECT_EQ(ql.last_episode().episode, 9999);
    EXPECT_EQ(ql.first_episode().episode, 0);
    EXPECT_EQ(ql.first_episode().poses.size(), 51u);
}

TEST(QLearning, SameSeedSameHash_DifferentSeedDifferent_ChunksEqualOneGo) {
    MotionGraph g = small_graph();
    Environment env(g);
    Schedule s = training_preset("exp2-2");
    QParams p;
    p.seed = 42;
    QLearner a(env, s, p), b(env, s, p);
    a.train();
    long chunks = 0;
    double last_fraction = -1;
    while (!b.done()) {
        b.train_some(777, [&](const std::string&, double f) { last_fraction = f; });
        ++chunks;
    }
    EXPECT_EQ(chunks, 13);
    EXPECT_EQ(last_fraction, 1.0);
    std::string ha = q_table_hash(a.policy()), hb = q_table_hash(b.policy());
    std::printf("hash seed 42: %s / %s\n", ha.c_str(), hb.c_str());
    EXPECT_EQ(ha, hb);
    p.seed = 43;
    QLearner c(env, s, p);
    c.train();
    EXPECT_NE(q_table_hash(c.policy()), ha);
}

TEST(QLearning, BadParametersAreClearErrors) {
    MotionGraph g = small_graph();
    Environment env(g);
    Schedule none;
    EXPECT_THROW(QLearner(env, none, QParams{}), InputError);
    QParams p;
    p.gamma = 1.0;
    EXPECT_THROW(QLearner(env, training_preset("exp1"), p), InputError);
    p = QParams{};
    p.max_steps = 0;
    EXPECT_THROW(QLearner(env, training_preset("exp1"), p), InputError);
    EXPECT_THROW(parse_training_schedule("0:+x"), InputError);
    EXPECT_THROW(training_preset("exp9"), InputError);
}
