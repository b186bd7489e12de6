// The motion graph of the ten CMU subject-16 walks (ASF/AMC): graph sizes for the paper's
// selection ratios, and no pop in a long random walk through it.
#include <gtest/gtest.h>

#include <algorithm>

#include "mograph/asf_amc.hpp"
#include "mograph/graph_build.hpp"
#include "mograph/kinematics.hpp"
#include "mograph/synthesis.hpp"
#include "test_support.hpp"
#include "pop_check.hpp"

using namespace mograph;

namespace {
const char* kWalks[] = {"16_12", "16_13", "16_14", "16_15", "16_16", "16_17", "16_18", "16_24", "16_26", "16_29"};

std::vector<Motion> subject16() {
    std::vector<Motion> clips;
    for (const char* w : kWalks)
        clips.push_back(load_asf_amc(test::mocap("cmu/asf_amc/16.asf"), test::mocap(std::string("cmu/asf_amc/") + w + ".amc")));
    return clips;
}

}  // namespace

TEST(GraphReal, Subject16WalksAtThePapersRatios) {
    MOGRAPH_REQUIRE_MOCAP("cmu/asf_amc/16.asf");
    MOGRAPH_REQUIRE_MOCAP("cmu/asf_amc/16_29.amc");
    std::vector<Motion> clips = subject16();
    ASSERT_EQ(clips.size(), 10u);
    int source_frames = 0;
    for (auto& m : clips) source_frames += m.frames();
    EXPECT_EQ(source_frames, 441 + 444 + 476 + 471 + 510 + 518 + 520 + 297 + 269 + 282);  // SOURCES.md
    double best_share = 0;
    std::printf("subject 16, 10 walks, %d frames at 120 Hz -> 30 fps\n", source_frames);
    std::printf("%6s %8s %8s %6s %6s %7s %7s %6s %8s %7s\n", "r", "minima", "selected", "nodes", "edges", "SCC n",
                "SCC e", "trans", "frames", "kept");
    for (double r : {0.20, 0.25, 0.50}) {
        GraphParams p;
        p.ratio = r;
        GraphBuildReport rep;
        MotionGraph g = build_motion_graph(clips, p, {}, &rep);
        std::printf("%5.0f%% %8d %8d %6d %6d %7d %7d %6d %8d %6.1f%%\n", 100 * r, rep.local_minima, rep.selected,
                    rep.nodes_before, rep.edges_before, rep.nodes_after, rep.edges_after, rep.transition_edges_after,
                    rep.frames, 100 * rep.frames_kept_share);
        EXPECT_GT(rep.selected, 0);
        EXPECT_GE(rep.local_minima, rep.selected);
        EXPECT_LE(rep.nodes_after, rep.nodes_before);
        EXPECT_GT(rep.nodes_after, 0) << rep.message;
        best_share = std::max(best_share, rep.frames_kept_share);
    }
    EXPECT_GT(best_share, 0.5) << "the SCC keeps more than half the frames for at least one ratio";
}

TEST(GraphReal, RandomWalkThroughSubject16HasNoPop) {
    MOGRAPH_REQUIRE_MOCAP("cmu/asf_amc/16.asf");
    MOGRAPH_REQUIRE_MOCAP("cmu/asf_amc/16_29.amc");
    GraphParams params;
    params.ratio = 0.5;
    MotionGraph g = build_motion_graph(subject16(), params);
    ASSERT_GT(g.edge_count(), 0);
    std::vector<int> path = random_walk(g, 250, 16);
    ASSERT_EQ(path.size(), 250u);
    SynthesisTrace trace;
    Motion out = synthesize(g, path, {}, &trace);
    const test::Pops p = test::measure_pops(g, path, out, trace);
    std::printf("subject 16 (r = 50%%): median per-frame jump %.4f m; worst at %zu joins %.4f m (%.2fx); worst "
                "inside %d transition clips %.4f m (%.2fx); shared-frame mismatch %.1e m\n",
                p.median, path.size() - 1, p.worst_join, p.worst_join / p.median, p.transitions, p.worst_inside,
                p.worst_inside / p.median, trace.max_join_error);
    EXPECT_LE(p.worst_join, 3 * p.median);
    EXPECT_LE(p.worst_inside, 3 * p.median);
    EXPECT_LT(trace.max_join_error, 1e-9);
}
