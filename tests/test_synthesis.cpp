// Synthesis on the walker's graph: edge clips, exact joins over long paths (no drift), random
// walks, and NO POP: every join and every transition frame moves no joint more than 3x the
// source data's median per-frame jump.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "mograph/blend.hpp"
#include "mograph/error.hpp"
#include "mograph/graph_build.hpp"
#include "mograph/kinematics.hpp"
#include "mograph/synthesis.hpp"
#include "mograph/synthetic.hpp"
#include "pop_check.hpp"

using namespace mograph;

namespace {
const MotionGraph& graph() {
    static MotionGraph g = [] {
        WalkerOptions o;
        o.seconds = 12;
        return build_motion_graph({make_walker(o)}, GraphParams{});
    }();
    return g;
}

}  // namespace

TEST(Synthesis, EdgeClipsStartAndEndAtTheirNodes) {
    const MotionGraph& g = graph();
    for (int e = 0; e < g.edge_count(); ++e) {
        const GraphEdge& ed = g.edges[e];
        Motion m = edge_clip(g, e);
        ASSERT_EQ(m.frames(), ed.frames);
        const Motion& a = g.clips[ed.clip_a];
        EXPECT_EQ(m.root_position[0], a.root_position[ed.a_first]);   // bit-exact from-node pose
        EXPECT_EQ(m.rot(0, 3).coeffs(), a.rot(ed.a_first, 3).coeffs());
        if (ed.kind == EdgeKind::Original) {
            EXPECT_EQ(m.root_position.back(), a.root_position[ed.a_last]);
        } else {
            const Motion& b = g.clips[ed.clip_b];
            EXPECT_EQ(m.root_position.back(), ed.align.apply(b.root_position[ed.b_last]));
            EXPECT_EQ(m.rot(m.frames() - 1, 5).coeffs(), b.rot(ed.b_last, 5).coeffs());
        }
        // The edge's dx/dz/dyaw describe exactly the frames it plays.
        const int L = m.frames() - 1;
        const double h0 = yaw_of(m.rot(0, 0));
        const Vec3 d = m.root_position[L] - m.root_position[0];
        const Vec3 local = yaw_rotation(-h0) * Vec3(d.x(), 0, d.z());
        EXPECT_NEAR(ed.dx, local.x(), 1e-9);
        EXPECT_NEAR(ed.dz, local.z(), 1e-9);
        EXPECT_NEAR(std::remainder(ed.dyaw - (yaw_of(m.rot(L, 0)) - h0), 2 * M_PI), 0, 1e-9);
        EXPECT_GT(ed.dyaw, -M_PI);
        EXPECT_LE(ed.dyaw, M_PI);
    }
    EXPECT_THROW(edge_clip(g, -1), InputError);
    EXPECT_THROW(edge_clip(g, g.edge_count()), InputError);
}

TEST(Synthesis, JoinTransformRecoversAKnownMotion) {
    const Motion& a = graph().clips[0];
    Motion cur = a, next = a;
    cur.root_position.resize(40);
    cur.rotation.resize(size_t(40) * a.joints());
    const PlanarTransform t{-2.5, 7.0, -3.0};
    // next starts at frame 39 of a, moved by t^-1: the join must undo it.
    const PlanarTransform inv = t.inverse();
    next.root_position.assign(a.root_position.begin() + 39, a.root_position.begin() + 60);
    next.rotation.assign(a.rotation.begin() + 39 * a.joints(), a.rotation.begin() + 60 * a.joints());
    for (int f = 0; f < next.frames(); ++f) transform_frame(next, f, inv);
    PlanarTransform j = join_transform(cur, next);
    EXPECT_NEAR(std::remainder(j.theta - t.theta, 2 * M_PI), 0, 1e-12);
    EXPECT_NEAR(j.x0, t.x0, 1e-11);
    EXPECT_NEAR(j.z0, t.z0, 1e-11);
}

TEST(Synthesis, LongPathJoinsStayExactWithoutDrift) {
    const MotionGraph& g = graph();
    std::vector<int> path = random_walk(g, 1500, 7);
    ASSERT_EQ(path.size(), 1500u);
    SynthesisTrace trace;
    const PlanarTransform start{0.4, -1.0, 2.0};
    Motion out = synthesize(g, path, start, &trace);
    int expect_frames = 1;
    for (int e : path) expect_frames += g.edges[e].frames - 1;
    EXPECT_EQ(out.frames(), expect_frames);
    EXPECT_LT(trace.max_join_error, 1e-9) << "two poses of one shared frame differ";
    // No drift: each edge's placement equals the exact chain of known transforms (a transition
    // ends at align * b[j], an original piece at its own frame), composed from `start`.
    PlanarTransform exact = start;
    double worst = 0;
    for (size_t n = 0; n < path.size(); ++n) {
        const PlanarTransform& got = trace.edge_transform[n];
        worst = std::max({worst, std::abs(std::remainder(got.theta - exact.theta, 2 * M_PI)),
                          std::abs(got.x0 - exact.x0), std::abs(got.z0 - exact.z0)});
        const GraphEdge& e = g.edges[path[n]];
        if (e.kind == EdgeKind::Transition) exact = exact.compose(e.align);
    }
    std::printf("1500 edges, %d frames, %.0f m from the start; largest shared-frame mismatch %.2e m, "
                "largest deviation from the exact transform chain %.2e\n",
                out.frames(), (out.root_position.back() - out.root_position.front()).norm(),
                trace.max_join_error, worst);
    EXPECT_LT(worst, 1e-8);
    // The first frame is the first edge's first frame placed by `start`.
    EXPECT_NEAR((out.root_position[0] - start.apply(g.clips[0].root_position[g.edges[path[0]].a_first])).norm(), 0, 1e-12);
}

TEST(Synthesis, RandomWalkOnTheWalkerHasNoPop) {
    const MotionGraph& g = graph();
    std::vector<int> path = random_walk(g, 300, 2024);
    ASSERT_EQ(path.size(), 300u);
    SynthesisTrace trace;
    Motion out = synthesize(g, path, {}, &trace);
    const test::Pops p = test::measure_pops(g, path, out, trace);
    std::printf("walker: median per-frame jump %.4f m; worst at %zu joins %.4f m (%.2fx), worst inside %d "
                "transition clips %.4f m (%.2fx)\n",
                p.median, path.size() - 1, p.worst_join, p.worst_join / p.median, p.transitions, p.worst_inside,
                p.worst_inside / p.median);
    EXPECT_LE(p.worst_join, 3 * p.median);
    EXPECT_LE(p.worst_inside, 3 * p.median);
}

TEST(Synthesis, RandomWalkIsSeededAndConnected) {
    const MotionGraph& g = graph();
    auto a = random_walk(g, 200, 11), b = random_walk(g, 200, 11), c = random_walk(g, 200, 12);
    EXPECT_EQ(a, b);
    EXPECT_NE(a, c);
    for (size_t n = 1; n < a.size(); ++n) EXPECT_EQ(g.edges[a[n - 1]].to, g.edges[a[n]].from);
    auto d = random_walk(g, 50, 3, 5);
    ASSERT_FALSE(d.empty());
    EXPECT_EQ(g.edges[d[0]].from, 5);
    EXPECT_TRUE(random_walk(g, 0, 1).empty());
    EXPECT_THROW(random_walk(g, 10, 1, g.node_count()), InputError);
    EXPECT_THROW(random_walk(g, -1, 1), InputError);
    EXPECT_THROW(random_walk(MotionGraph{}, 10, 1), InputError);
}

TEST(Synthesis, BadPathsAreInputErrors) {
    const MotionGraph& g = graph();
    EXPECT_THROW(synthesize(g, {}), InputError);
    EXPECT_THROW(synthesize(g, {g.edge_count()}), InputError);
    // Two edges that do not meet.
    int e0 = 0, e1 = -1;
    for (int e = 0; e < g.edge_count(); ++e)
        if (g.edges[e].from != g.edges[e0].to) { e1 = e; break; }
    ASSERT_GE(e1, 0);
    try {
        synthesize(g, {e0, e1});
        ADD_FAILURE() << "no error";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("path step 1"), std::string::npos) << e.what();
    }
}
