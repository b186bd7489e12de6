// Rollouts and the paper's experiments: hand-made graphs with known answers, then the built-in
// walker and the ten CMU subject-16 walks.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "mograph/asf_amc.hpp"
#include "mograph/detmath.hpp"
#include "mograph/error.hpp"
#include "mograph/experiment.hpp"
#include "mograph/graph_build.hpp"
#include "mograph/q_learning.hpp"
#include "mograph/rollout.hpp"
#include "mograph/svg_plot.hpp"
#include "mograph/synthetic.hpp"
#include "mograph/value_iteration.hpp"
#include "test_support.hpp"
#include "hand_graphs.hpp"

using namespace mograph;

namespace {
using test::edge;
// One node; walk 1 m forward, or turn a quarter left / right while walking 1 m.
MotionGraph steerable() {
    MotionGraph g;
    g.nodes.resize(1);
    g.edges = {edge(0, 0, 0, 1, 0), edge(0, 0, 0, 1, det::kHalfPi), edge(0, 0, 0, 1, -det::kHalfPi)};
    g.rebuild_adjacency();
    return g;
}
double deg(double r) { return r * 180.0 / det::kPi; }
}  // namespace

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

TEST(SvgPlot, TrajectoryMarksStartAndEndWithZUp) {
    std::vector<Pose> poses = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}};
    std::string svg = trajectory_svg(poses, {0, 1}, {"+x", "+z"}, "a <test>");
    EXPECT_NE(svg.find("<svg"), std::string::npos);
    EXPECT_NE(svg.find("a &lt;test&gt;"), std::string::npos);
    EXPECT_NE(svg.find(">start<"), std::string::npos);
    EXPECT_NE(svg.find("target +z"), std::string::npos);
    // z up: the point (1, 1) is drawn above (smaller SVG y than) the point (1, 0).
    size_t a = svg.find("<polyline", svg.find("<polyline") + 1);  // second segment: (1,0) -> (1,1)
    ASSERT_NE(a, std::string::npos);
    size_t q = svg.find("points=\"", a) + 8;
    double x1, y1, x2, y2;
    ASSERT_EQ(std::sscanf(svg.c_str() + q, "%lf,%lf %lf,%lf", &x1, &y1, &x2, &y2), 4);
    EXPECT_NEAR(x1, x2, 1e-9);
    EXPECT_LT(y2, y1);
    std::string curve = learning_curve_svg({1, 2, 3, 4}, 2, "curve");
    EXPECT_NE(curve.find("moving average (2)"), std::string::npos);
}

// ---- the paper's experiments on real motion graphs ----------------------------------------------


namespace {

struct PaperChecks {
    double exp1_reward = 0;
    std::vector<double> turns;
    double end_over_path = 0;
    double vi_gap = 0, vi_optimum = 0, q_model = 0;
    std::string hash1, hash2;
};

// exp 1 and exp 2-2 (the seed's presets, 10000 x 50), replayed greedily from node 0.
PaperChecks run_checks(const MotionGraph& g, StateMode mode, const char* what) {
    ExperimentOptions opt;
    PaperChecks c;
    ExperimentRun e1 = run_experiment(g, "exp1", mode, g.params.ratio, opt);
    ExperimentRun e22 = run_experiment(g, "exp2-2", mode, g.params.ratio, opt);
    ExperimentRun again = run_experiment(g, "exp2-2", mode, g.params.ratio, opt);
    c.exp1_reward = e1.metrics["replay"]["mean_reward"];
    for (const auto& t : e22.metrics["replay"]["turns_deg"]) c.turns.push_back(t);
    c.end_over_path = e22.metrics["replay"]["end_distance_over_path"];
    c.hash1 = e22.q_hash;
    c.hash2 = again.q_hash;
    if (e22.metrics.contains("value_iteration")) {
        c.vi_gap = e22.metrics["value_iteration"]["gap"];
        c.vi_optimum = e22.metrics["value_iteration"]["model_mean_reward_optimum"];
        c.q_model = e22.metrics["value_iteration"]["model_mean_reward_q_learning"];
    }
    std::printf("%s, %s mode (%d nodes, %d edges): exp1 replay mean reward %.3f; exp2-2 turns", what, mode_name(mode),
                g.node_count(), g.edge_count(), c.exp1_reward);
    for (double t : c.turns) std::printf(" %.1f", t);
    std::printf(" deg, end/path %.3f; VI optimum %.3f vs Q %.3f (gap %.3f); hash %s %s %s\n", c.end_over_path, c.vi_optimum,
                c.q_model, c.vi_gap, c.hash1.c_str(), c.hash1 == c.hash2 ? "==" : "!=", c.hash2.c_str());
    return c;
}

void expect_paper_results(const PaperChecks& c) {
    EXPECT_GE(c.exp1_reward, 0.9);
    ASSERT_EQ(c.turns.size(), 3u);
    for (double t : c.turns) EXPECT_NEAR(t, 90.0, 30.0);  // x -> z -> -x -> -z: left quarter turns
    EXPECT_LE(c.end_over_path, 0.25);
    EXPECT_LE(c.vi_gap, 0.05);
    EXPECT_EQ(c.hash1, c.hash2);
}

MotionGraph walker_graph() {
    static MotionGraph g = build_motion_graph({make_walker()}, GraphParams{});
    return g;
}

}  // namespace

TEST(PaperExperiments, Walker_RelativeMode) {
    MotionGraph g = walker_graph();
    ASSERT_GT(g.edge_count(), 0);
    expect_paper_results(run_checks(g, StateMode::Relative, "walker"));
}

TEST(PaperExperiments, Walker_PaperMode_Reported) {
    MotionGraph g = walker_graph();
    PaperChecks c = run_checks(g, StateMode::Paper, "walker");
    EXPECT_EQ(c.hash1, c.hash2);  // the paper-mode figures are reported, not asserted (see README)
}

TEST(PaperExperiments, Walker_SynthesizedRolloutFollowsThePoses) {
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

TEST(PaperExperiments, Cmu16Walks_RelativeMode) {
    const char* trials[] = {"12", "13", "14", "15", "16", "17", "18", "24", "26", "29"};
    MOGRAPH_REQUIRE_MOCAP("cmu/asf_amc/16.asf");
    std::vector<Motion> clips;
    for (const char* t : trials) {
        std::string amc = std::string("cmu/asf_amc/16_") + t + ".amc";
        MOGRAPH_REQUIRE_MOCAP(amc);
        clips.push_back(load_asf_amc(test::mocap("cmu/asf_amc/16.asf"), test::mocap(amc)));
    }
    MotionGraph g = build_motion_graph(clips, GraphParams{});
    ASSERT_GT(g.edge_count(), 0);
    PaperChecks rel = run_checks(g, StateMode::Relative, "CMU subject 16");
    expect_paper_results(rel);
    PaperChecks pap = run_checks(g, StateMode::Paper, "CMU subject 16");
    EXPECT_EQ(pap.hash1, pap.hash2);
}
