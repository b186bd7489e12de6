// The paper's experiments (figures, metrics) on the built-in walker and the ten CMU subject-16
// walks. (Rollouts on their own: test_rollout.cpp.)
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "mograph/asf_amc.hpp"
#include "mograph/experiment.hpp"
#include "mograph/graph_build.hpp"
#include "mograph/svg_plot.hpp"
#include "mograph/synthetic.hpp"
#include "cmu16.hpp"
#include "test_support.hpp"

using namespace mograph;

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

TEST(PaperExperiments, Cmu16Walks_RelativeMode) {
    std::vector<Motion> clips;
    test::load_subject16_walks(clips);
    if (IsSkipped() || HasFatalFailure()) return;
    MotionGraph g = build_motion_graph(clips, GraphParams{});
    ASSERT_GT(g.edge_count(), 0);
    PaperChecks rel = run_checks(g, StateMode::Relative, "CMU subject 16");
    expect_paper_results(rel);
    PaperChecks pap = run_checks(g, StateMode::Paper, "CMU subject 16");
    EXPECT_EQ(pap.hash1, pap.hash2);
}
