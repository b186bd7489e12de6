// Rollouts (rollout.hpp): a policy played under a replay schedule. Hand-made graphs whose poses,
// rewards and segment figures are worked out by hand, then the walker's graph against the motion
// synthesize() plays.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "mograph/detmath.hpp"
#include "mograph/error.hpp"
#include "mograph/graph_build.hpp"
#include "mograph/q_learning.hpp"
#include "mograph/rollout.hpp"
#include "mograph/synthesis.hpp"
#include "mograph/synthetic.hpp"
#include "mograph/value_iteration.hpp"
#include "hand_graphs.hpp"

using namespace mograph;

namespace {
using test::edge;
using test::steerable;

// A paper-mode policy trained for `directions` whose table prefers edge `best` everywhere.
Policy always(const MotionGraph& g, int best, std::vector<double> directions = {0.0}) {
    Policy p;
    p.mode = StateMode::Paper;
    p.directions = std::move(directions);
    p.nodes = g.node_count();
    p.edges = g.edge_count();
    p.q.assign(size_t(p.contexts()) * size_t(p.edges), 0.0);
    for (int c = 0; c < p.contexts(); ++c) p.q[size_t(c) * p.edges + best] = 1.0;
    p.graph_shape = graph_shape_hash(g);
    return p;
}

MotionGraph walker_graph() {
    static MotionGraph g = build_motion_graph({make_walker()}, GraphParams{});
    return g;
}

void expect_pose(const Pose& p, double x, double z, double yaw) {
    EXPECT_NEAR(p.x, x, 1e-12);
    EXPECT_NEAR(p.z, z, 1e-12);
    EXPECT_NEAR(p.yaw, yaw, 1e-12);
}
}  // namespace

TEST(Rollout, AlwaysTurningLeftWalksAUnitSquareByHand) {
    // Facing +z (yaw 0) and turning +90 deg after every metre: displacements R_y(yaw) (0, 1) are
    // (0, 1), (1, 0), (0, -1), (-1, 0); Eq.4 against +x scores them 0, 1, 0, -1.
    MotionGraph g = steerable();
    Environment env(g);
    RolloutResult r = rollout(env, always(g, 1), parse_replay_schedule("4:+x"));
    ASSERT_EQ(r.steps(), 4);
    EXPECT_EQ(r.edges, (std::vector<int>{1, 1, 1, 1}));
    ASSERT_EQ(r.poses.size(), 5u);
    const double h = det::kHalfPi;
    expect_pose(r.poses[0], 0, 0, 0);
    expect_pose(r.poses[1], 0, 1, h);
    expect_pose(r.poses[2], 1, 1, 2 * h);
    expect_pose(r.poses[3], 1, 0, 3 * h);
    expect_pose(r.poses[4], 0, 0, 4 * h);
    const double want[] = {0, 1, 0, -1};
    for (int i = 0; i < 4; ++i) EXPECT_NEAR(r.rewards[i], want[i], 1e-12) << i;
    EXPECT_NEAR(mean_reward(r), 0, 1e-12);
    EXPECT_NEAR(path_length(r), 4, 1e-12);
    EXPECT_DOUBLE_EQ(r.duration, 4.0);
    EXPECT_EQ(r.segment, (std::vector<int>(4, 0)));
    EXPECT_EQ(r.target, (std::vector<double>(4, 0.0)));
    // The JSON carries the same numbers.
    nlohmann::json j = rollout_to_json(r);
    EXPECT_EQ(j["edges"], nlohmann::json({1, 1, 1, 1}));
    EXPECT_EQ(j["x"].size(), 5u);
    EXPECT_EQ(j["z"][2].get<double>(), r.poses[2].z);
    EXPECT_EQ(j["rewards"][1].get<double>(), r.rewards[1]);
    EXPECT_EQ(j["duration"].get<double>(), 4.0);
    EXPECT_EQ(j["path_length"].get<double>(), path_length(r));
}

TEST(Rollout, AGivenStartPoseTurnsThePath) {
    // Starting at (2, 3) facing +x (yaw 90 deg), straight ahead is world +x: reward 1 per metre.
    MotionGraph g = steerable();
    Environment env(g);
    RolloutOptions o;
    o.start = Pose{2, 3, det::kHalfPi};
    RolloutResult r = rollout(env, always(g, 0), parse_replay_schedule("3:+x"), o);
    ASSERT_EQ(r.steps(), 3);
    expect_pose(r.poses[0], 2, 3, det::kHalfPi);
    expect_pose(r.poses[3], 5, 3, det::kHalfPi);
    for (double rw : r.rewards) EXPECT_NEAR(rw, 1, 1e-12);
    // Turning left from there: (1, 0), (0, -1), (-1, 0) against +x score 1, 0, -1.
    RolloutResult l = rollout(env, always(g, 1), parse_replay_schedule("3:+x"), o);
    expect_pose(l.poses[3], 2, 2, 4 * det::kHalfPi);
    EXPECT_NEAR(l.rewards[0], 1, 1e-12);
    EXPECT_NEAR(l.rewards[1], 0, 1e-12);
    EXPECT_NEAR(l.rewards[2], -1, 1e-12);
}

TEST(Rollout, SegmentStatsByHand) {
    // The square again, as two 2-step segments (+x, then +z). Segment 0 walks (0, 1), (1, 0):
    // rewards 0, 1 against +x; its second half (the last step) heads 0 deg. Segment 1 walks
    // (0, -1), (-1, 0): rewards -1, 0 against +z; its second half heads 180 deg.
    MotionGraph g = steerable();
    Environment env(g);
    Schedule replay = parse_replay_schedule("2:+x,2:+z");
    RolloutResult r = rollout(env, always(g, 1, {0.0, det::kHalfPi}), replay);
    ASSERT_EQ(r.steps(), 4);
    EXPECT_EQ(r.segment, (std::vector<int>{0, 0, 1, 1}));
    EXPECT_NEAR(r.target[2], det::kHalfPi, 1e-15);
    auto s = segment_stats(r, replay);
    ASSERT_EQ(s.size(), 2u);
    EXPECT_EQ(s[0].steps, 2);
    EXPECT_NEAR(s[0].mean_reward, 0.5, 1e-12);
    EXPECT_NEAR(s[0].length, 2, 1e-12);
    EXPECT_NEAR(angle_difference(0.0, s[0].walked_angle), 0, 1e-12);
    EXPECT_NEAR(s[1].mean_reward, -0.5, 1e-12);
    EXPECT_NEAR(std::fabs(angle_difference(det::kPi, s[1].walked_angle)), 0, 1e-12);
    EXPECT_NEAR(s[1].target, det::kHalfPi, 1e-15);
}

TEST(Rollout, EpsilonGreedyFollowsItsSeed) {
    MotionGraph g = steerable();
    Environment env(g);
    Policy p = always(g, 0);
    Schedule replay = parse_replay_schedule("60:+x");
    RolloutOptions o;
    o.epsilon = 1.0;  // every step a uniformly random edge
    o.seed = 11;
    RolloutResult a = rollout(env, p, replay, o), b = rollout(env, p, replay, o);
    EXPECT_EQ(a.edges, b.edges);
    int counts[3] = {0, 0, 0};
    for (int e : a.edges) ++counts[e];
    for (int c : counts) EXPECT_GT(c, 8) << "60 uniform draws over 3 edges";  // P(c <= 8) < 1e-3
    o.seed = 12;
    EXPECT_NE(rollout(env, p, replay, o).edges, a.edges);
    // Greedy: the seed does not matter.
    o.epsilon = 0;
    EXPECT_EQ(rollout(env, p, replay, o).edges, std::vector<int>(60, 0));
    o.epsilon = 1.5;
    EXPECT_THROW(rollout(env, p, replay, o), InputError);
}

TEST(Rollout, AngleDifferenceWrapsToMinusPiPi) {
    EXPECT_NEAR(angle_difference(0.1, -0.1), -0.2, 1e-15);
    EXPECT_NEAR(angle_difference(det::kPi - 0.1, -det::kPi + 0.1), 0.2, 1e-12);
    EXPECT_NEAR(angle_difference(-det::kPi + 0.1, det::kPi - 0.1), -0.2, 1e-12);
    EXPECT_NEAR(angle_difference(0, 3 * det::kHalfPi), -det::kHalfPi, 1e-12);
    EXPECT_NEAR(angle_difference(0, det::kPi), det::kPi, 1e-12);  // (-pi, pi]: +pi, not -pi
}

TEST(Rollout, OptimalRelativePolicyWalksTheSquare) {
    MotionGraph g = steerable();
    EnvOptions o;
    o.mode = StateMode::Relative;
    o.bins = 16;
    Environment env(g, o);
    ViResult vi = value_iteration_relative(env);
    ASSERT_TRUE(vi.converged);
    Policy p = vi_policy(env, vi);
    Schedule replay = parse_replay_schedule("8:+x,8:+z,8:-x,8:-z");
    RolloutResult r = rollout(env, p, replay);  // starts facing +z (yaw 0)
    ASSERT_EQ(r.steps(), 32);
    EXPECT_EQ(r.poses.size(), 33u);
    auto stats = segment_stats(r, replay);
    const double want[] = {0, 90, 180, -90};
    for (int s = 0; s < 4; ++s) {
        EXPECT_NEAR(angle_difference(det::kPi / 180 * want[s], stats[s].walked_angle), 0, 1e-9) << "segment " << s;
        EXPECT_NEAR(stats[s].length, 8, 1e-9);
    }
    // Each change of target needs exactly one quarter turn: 1 step at reward cos(90 deg) = 0 at the
    // first step (target +x while facing +z), then 1 for the rest; the side is 7 m after the turn.
    EXPECT_NEAR(r.rewards[0], 0.0, 1e-12);
    EXPECT_NEAR(r.rewards[1], 1.0, 1e-12);
    double end = std::hypot(r.poses.back().x - r.poses.front().x, r.poses.back().z - r.poses.front().z);
    EXPECT_LT(end, 0.25 * path_length(r));
    // By seconds: 2.5 s at 1 s per edge -> 3 steps per segment.
    RolloutResult t = rollout(env, p, parse_replay_schedule("2.5s:+x,2.5s:-z"));
    EXPECT_EQ(t.steps(), 5);  // 3 steps reach 3 s >= 2.5; the second segment ends at 5 s
    EXPECT_DOUBLE_EQ(t.duration, 5.0);
    nlohmann::json j = rollout_to_json(t);
    EXPECT_EQ(j["x"].size(), 6u);
}

TEST(Rollout, BadInputIsAClearError) {
    MotionGraph g = steerable();
    Environment env(g);  // paper mode
    QLearner ql(env, parse_training_schedule("100:+x,100:+z"), QParams{});
    ql.train();
    Policy p = ql.policy();
    try {
        rollout(env, p, parse_replay_schedule("5:-x"));
        FAIL();
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("direction -x is not one this paper-mode policy was trained for (+x, +z)"),
                  std::string::npos) << e.what();
    }
    RolloutOptions ro;
    ro.start_node = 5;
    EXPECT_THROW(rollout(env, p, parse_replay_schedule("5:+x"), ro), InputError);
    EnvOptions rel;
    rel.mode = StateMode::Relative;
    Environment env_rel(g, rel);
    EXPECT_THROW(rollout(env_rel, p, parse_replay_schedule("5:+x")), InputError);  // mode mismatch
    MotionGraph zero = steerable();
    for (auto& e : zero.edges) e.duration = 0;
    Environment envz(zero);
    ro = RolloutOptions{};
    ro.max_steps = 1000;
    EXPECT_THROW(rollout(envz, p, parse_replay_schedule("1s:+x"), ro), InputError);
    EXPECT_THROW(rollout_motion(env, rollout(env, p, parse_replay_schedule("3:+x")), 0), InputError);  // no clips
}

TEST(Rollout, WalkerSynthesizedMotionFollowsThePoses) {
    // The environment's pose bookkeeping (dx, dz, dyaw per edge) must agree with playing the clips
    // through synthesize(): the root of the synthesized motion at each edge's end is the pose.
    MotionGraph g = walker_graph();
    EnvOptions o;
    o.mode = StateMode::Relative;
    Environment env(g, o);
    ViResult vi = value_iteration_relative(env);
    Schedule replay = parse_replay_schedule("4s:+x,4s:+z,4s:-x");
    RolloutResult r = rollout(env, vi_policy(env, vi), replay);
    Motion m = rollout_motion(env, r, 0);
    int frame = 0;
    double worst = 0;
    for (int i = 0; i < r.steps(); ++i) {
        frame += g.edges[r.edges[i]].frames - 1;  // the shared frame is played once
        ASSERT_LT(frame, m.frames());
        worst = std::max(worst, std::hypot(m.root_position[frame].x() - r.poses[i + 1].x,
                                           m.root_position[frame].z() - r.poses[i + 1].z));
    }
    std::printf("walker: max |synthesized root - environment pose| = %.2e m over %d steps\n", worst, r.steps());
    EXPECT_LT(worst, 1e-3);
    // The figures' frame-by-frame path is the synthesized root, frame for frame.
    std::vector<Pose> dense = dense_path(env, r.poses.front(), r.edges);
    ASSERT_EQ(int(dense.size()), m.frames());
    double dworst = 0;
    for (int f = 0; f < m.frames(); ++f)
        dworst = std::max(dworst, std::hypot(m.root_position[f].x() - dense[f].x, m.root_position[f].z() - dense[f].z));
    EXPECT_LT(dworst, 1e-3);
}
