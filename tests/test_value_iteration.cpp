// Value iteration (value_iteration.hpp) on hand-made graphs whose optimum is worked out by hand:
// a choice that needs lookahead (and flips with gamma), per-second discounting, the relative
// model's full Q-table, the first sweeps, the greedy policy and its model mean reward.
#include <gtest/gtest.h>

#include <cmath>

#include "mograph/detmath.hpp"
#include "mograph/error.hpp"
#include "mograph/schedule.hpp"
#include "mograph/value_iteration.hpp"
#include "hand_graphs.hpp"

using namespace mograph;

namespace {
using test::edge;
using test::steerable;

// Target +z, headings never change (no edge turns), so rewards are fixed per edge:
//   e0: 0 -> 0 walks (1, 1): r = cos 45 deg = sqrt(1/2)   e1: 0 -> 1 walks (1, 0): r = 0
//   e2: 1 -> 1 walks (0, 1): r = 1                         e3: 1 -> 0 walks (0, -1): r = -1
MotionGraph lookahead() {
    MotionGraph g;
    g.nodes.resize(2);
    g.edges = {edge(0, 0, 1, 1, 0), edge(0, 1, 1, 0, 0), edge(1, 1, 0, 1, 0), edge(1, 0, 0, -1, 0)};
    g.rebuild_adjacency();
    return g;
}
const double kTol = 1e-9;  // VI stops when a sweep changes V by < 1e-12
}  // namespace

TEST(ValueIteration, LookaheadBeatsTheBestFirstStep_AndFlipsWithGamma) {
    MotionGraph g = lookahead();
    Environment env(g);
    const double plus_z = parse_direction("+z"), h = std::sqrt(0.5);
    // gamma 0.9: at node 0, e1 (reward 0) leads to node 1's e2 loop worth 1 / (1 - 0.9) = 10, so
    // V*(0) = 0.9 * 10 = 9 beats looping on e0 (h / 0.1 = 7.07).
    ViResult vi = value_iteration_fixed_direction(env, plus_z);
    ASSERT_TRUE(vi.converged);
    ASSERT_EQ(vi.v.size(), 2u);
    ASSERT_EQ(vi.q.size(), 4u);
    EXPECT_NEAR(vi.v[0], 9, kTol);
    EXPECT_NEAR(vi.v[1], 10, kTol);
    EXPECT_NEAR(vi.q[0], h + 0.9 * 9, kTol);
    EXPECT_NEAR(vi.q[1], 9, kTol);
    EXPECT_NEAR(vi.q[2], 10, kTol);
    EXPECT_NEAR(vi.q[3], -1 + 0.9 * 9, kTol);
    // gamma 0.5: node 1 is worth only 2, so e1 gives 1 and looping on e0 gives h / 0.5 = sqrt 2.
    ViParams p;
    p.gamma = 0.5;
    vi = value_iteration_fixed_direction(env, plus_z, p);
    EXPECT_NEAR(vi.v[0], std::sqrt(2.0), kTol);
    EXPECT_NEAR(vi.v[1], 2, kTol);
    EXPECT_NEAR(vi.q[0], std::sqrt(2.0), kTol);
    EXPECT_NEAR(vi.q[1], 1, kTol);
    EXPECT_NEAR(vi.q[3], -1 + 0.5 * std::sqrt(2.0), kTol);
}

TEST(ValueIteration, PerSecondDiscountPrefersTheShortLoop) {
    // Two self loops that both walk +z (reward 1): 0.5 s and 2 s. Discounting per step they are
    // worth the same; per second the short one collects reward faster:
    // V* = 1 / (1 - 0.9^0.5), Q*(long) = 1 + 0.9^2 V*.
    MotionGraph g;
    g.nodes.resize(1);
    g.edges = {edge(0, 0, 0, 1, 0, 0.5), edge(0, 0, 0, 1, 0, 2.0)};
    g.rebuild_adjacency();
    Environment env(g);
    const double plus_z = parse_direction("+z");
    ViResult step = value_iteration_fixed_direction(env, plus_z);
    EXPECT_NEAR(step.q[0], 10, kTol);
    EXPECT_NEAR(step.q[1], 10, kTol);
    ViParams p;
    p.gamma_per_second = true;
    ViResult sec = value_iteration_fixed_direction(env, plus_z, p);
    const double v = 1 / (1 - std::sqrt(0.9));
    EXPECT_NEAR(sec.v[0], v, 1e-8);
    EXPECT_NEAR(sec.q[0], v, 1e-8);
    EXPECT_NEAR(sec.q[1], 1 + 0.81 * v, 1e-8);
}

namespace {
// The steerable graph (straight, +90 deg, -90 deg; each walks 1 m forward) with 4 bins. Bin b
// holds targets at b * 90 deg in the heading frame (from local +x toward local +z), so walking
// forward scores sin(b * 90 deg) = 0, 1, 0, -1, and turning by +-90 deg moves to bin b +- 1.
// V* = [9, 10, 9, 7.1]: bin 1 walks straight forever (1 / (1 - 0.9)); bins 0 and 2 turn toward
// it (0 + 0.9 * 10); bin 3 (target behind) turns either way (-1 + 0.9 * 9).
const double kV[4] = {9, 10, 9, 7.1};
const double kQ[4][3] = {{0.9 * 9, 0.9 * 10, 0.9 * 7.1},       // bin 0: straight, left, right
                         {1 + 0.9 * 10, 1 + 0.9 * 9, 1 + 0.9 * 9},
                         {0.9 * 9, 0.9 * 7.1, 0.9 * 10},
                         {-1 + 0.9 * 7.1, -1 + 0.9 * 9, -1 + 0.9 * 9}};
Environment steer_env(const MotionGraph& g) {
    EnvOptions o;
    o.mode = StateMode::Relative;
    o.bins = 4;
    return Environment(g, o);
}
}  // namespace

TEST(ValueIteration, RelativeModelFullTableByHand) {
    MotionGraph g = steerable();
    Environment env = steer_env(g);
    ViResult vi = value_iteration_relative(env);
    ASSERT_TRUE(vi.converged);
    EXPECT_LT(vi.residual, 1e-12);
    ASSERT_EQ(vi.q.size(), 12u);
    for (int b = 0; b < 4; ++b) {
        EXPECT_NEAR(vi.v[b], kV[b], kTol) << "bin " << b;
        for (int e = 0; e < 3; ++e) EXPECT_NEAR(vi.q[b * 3 + e], kQ[b][e], kTol) << "bin " << b << " edge " << e;
    }
    // The optimum as a policy: turn left from bin 0, straight in bin 1, right from bin 2, and
    // turn (either way) when the target is behind.
    Policy p = vi_policy(env, vi);
    EXPECT_EQ(p.mode, StateMode::Relative);
    EXPECT_EQ(p.bins, 4);
    EXPECT_EQ(p.graph_shape, graph_shape_hash(g));
    EXPECT_EQ(p.greedy_edge(g, 0, 0), 1);
    EXPECT_EQ(p.greedy_edge(g, 0, 1), 0);
    EXPECT_EQ(p.greedy_edge(g, 0, 2), 2);
    EXPECT_NE(p.greedy_edge(g, 0, 3), 0);
    // Its model mean reward from every bin: step 1 scores 0, 1, 0, -1; step 2 starts in bins 1,
    // 1, 1 and 0 or 2, scoring 1, 1, 1, 0. Over 1 step: 0; over 2 steps: 3 / 8.
    EXPECT_NEAR(model_mean_reward(env, vi.q, 1), 0, 1e-12);
    EXPECT_NEAR(model_mean_reward(env, vi.q, 2), 0.375, 1e-12);
}

TEST(ValueIteration, FirstSweepsByHand) {
    // From V = 0: sweep 1 gives the best immediate rewards [0, 1, 0, -1]; sweep 2 adds 0.9 times
    // the best next value: [0.9, 1.9, 0.9, -1]. The last change is 0.9.
    MotionGraph g = steerable();
    Environment env = steer_env(g);
    ViParams p;
    p.max_iterations = 2;
    ViResult vi = value_iteration_relative(env, p);
    EXPECT_FALSE(vi.converged);
    EXPECT_EQ(vi.iterations, 2);
    EXPECT_NEAR(vi.residual, 0.9, 1e-12);
    const double want[4] = {0.9, 1.9, 0.9, -1};
    for (int b = 0; b < 4; ++b) EXPECT_NEAR(vi.v[b], want[b], 1e-12) << b;
    // Q is made consistent with the last V: Q(bin 1, straight) = 1 + 0.9 * 1.9.
    EXPECT_NEAR(vi.q[1 * 3 + 0], 1 + 0.9 * 1.9, 1e-12);
}

TEST(ValueIteration, BadParametersAreClearErrors) {
    MotionGraph g = steerable();
    Environment env = steer_env(g);
    ViParams p;
    p.gamma = 1.0;
    EXPECT_THROW(value_iteration_relative(env, p), InputError);
    p.gamma = -0.1;
    EXPECT_THROW(value_iteration_fixed_direction(env, 0.0, p), InputError);
    EXPECT_THROW(model_mean_reward(env, std::vector<double>(5, 0.0), 10), InputError);
}

// Paper mode has no bins (the environment makes no bin tables for it): the relative model's
// value iteration and mean reward say so instead of reading tables that are not there.
TEST(ValueIteration, APaperModeEnvironmentIsAClearError) {
    MotionGraph g = steerable();
    EnvOptions eo;
    eo.mode = StateMode::Paper;
    const Environment paper(g, eo);
    try {
        value_iteration_relative(paper, ViParams{});
        FAIL() << "value iteration ran on a paper-mode environment";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("relative mode"), std::string::npos) << e.what();
    }
    EXPECT_THROW(model_mean_reward(paper, std::vector<double>(size_t(paper.bins()) * paper.edges(), 0.0), 10), InputError);
    // the same graph in relative mode still works
    eo.mode = StateMode::Relative;
    const Environment rel(g, eo);
    EXPECT_NO_THROW(value_iteration_relative(rel, ViParams{}));
}
