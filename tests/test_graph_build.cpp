// Building the motion graph on the built-in walker: conventions, the rigid-copy diagonal, SCC
// pruning, bad input, a blend longer than the window. (The file formats: test_graph_io.cpp.)
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "mograph/alignment.hpp"
#include "mograph/detmath.hpp"
#include "mograph/error.hpp"
#include "mograph/graph_build.hpp"
#include "mograph/graph_io.hpp"  // validate_graph
#include "mograph/kinematics.hpp"
#include "mograph/scc.hpp"
#include "mograph/synthesis.hpp"
#include "mograph/synthetic.hpp"
#include "test_support.hpp"

using namespace mograph;

namespace {
Motion walker(double seconds = 12.0) {
    WalkerOptions o;
    o.seconds = seconds;
    return make_walker(o);
}

const MotionGraph& walker_graph(GraphBuildReport* report = nullptr) {
    static GraphBuildReport r;
    static MotionGraph g = build_motion_graph({walker()}, GraphParams{}, {}, &r);
    if (report) *report = r;
    return g;
}

Motion moved(const Motion& m, const PlanarTransform& t, const std::string& name) {
    Motion c = m;
    c.name = name;
    for (int f = 0; f < c.frames(); ++f) {
        c.root_position[f] = t.apply(c.root_position[f]);
        c.rot(f, 0) = t.apply(c.rot(f, 0));
    }
    return c;
}
}  // namespace

TEST(Graph, WalkerGraphFollowsTheFrameConvention) {
    GraphBuildReport r;
    const MotionGraph& g = walker_graph(&r);
    std::printf("walker 12 s: %d frames, %d local minima, %d selected; before SCC %d nodes %d edges; "
                "after %d nodes %d edges (%d transitions), frames kept %.1f %%\n",
                r.frames, r.local_minima, r.selected, r.nodes_before, r.edges_before, r.nodes_after,
                r.edges_after, r.transition_edges_after, 100 * r.frames_kept_share);
    ASSERT_GT(g.node_count(), 2);
    ASSERT_GT(r.selected, 0);
    EXPECT_EQ(r.frames, 361);
    EXPECT_EQ(r.window_frames, 10);
    EXPECT_LE(r.nodes_after, r.nodes_before);
    EXPECT_LE(r.edges_after, r.edges_before);
    EXPECT_GT(r.transition_edges_after, 0);
    EXPECT_TRUE(r.message.empty());
    EXPECT_NO_THROW(validate_graph(g, "walker"));
    // Nodes sorted per clip, no duplicates.
    for (int n = 1; n < g.node_count(); ++n)
        EXPECT_TRUE(std::make_pair(g.nodes[n - 1].clip, g.nodes[n - 1].frame) <
                    std::make_pair(g.nodes[n].clip, g.nodes[n].frame));
    const Motion& m = g.clips[0];
    for (const GraphEdge& e : g.edges) {
        EXPECT_EQ(g.nodes[e.from].frame, e.a_first);
        EXPECT_EQ(e.duration, (e.frames - 1) / 30.0);
        if (e.kind == EdgeKind::Original) {
            EXPECT_EQ(g.nodes[e.to].frame, e.a_last);
            // dx/dz/dyaw by hand: the world displacement turned back by the first heading.
            double h0 = yaw_of(m.rot(e.a_first, 0)), h1 = yaw_of(m.rot(e.a_last, 0));
            Vec3 d = m.root_position[e.a_last] - m.root_position[e.a_first];
            Vec3 local = yaw_rotation(-h0) * Vec3(d.x(), 0, d.z());
            EXPECT_NEAR(e.dx, local.x(), 1e-9);
            EXPECT_NEAR(e.dz, local.z(), 1e-9);
            double dy = h1 - h0;
            while (dy > det::kPi) dy -= 2 * det::kPi;
            while (dy <= -det::kPi) dy += 2 * det::kPi;
            EXPECT_NEAR(e.dyaw, dy, 1e-9);
            EXPECT_GT(e.dz, 0);  // the walker walks forwards
        } else {
            EXPECT_EQ(e.frames, 10);
            EXPECT_EQ(g.nodes[e.to].frame, e.b_last);
            EXPECT_EQ(e.b_last - e.b_first, 9);
            EXPECT_GE(e.distance, 0);
            if (e.clip_a == e.clip_b)  // not a trivial pair: the windows start >= k frames apart
                EXPECT_GE(std::abs(e.b_first - e.a_first), 10);
        }
    }
    // After pruning: one strongly connected component.
    std::vector<std::pair<int, int>> pairs;
    for (auto& e : g.edges) pairs.push_back({e.from, e.to});
    int count = 0;
    strongly_connected_components(g.node_count(), pairs, &count);
    EXPECT_EQ(count, 1);
    for (int n = 0; n < g.node_count(); ++n) EXPECT_FALSE(g.out[n].empty());
}

TEST(Graph, RigidCopyGivesTransitionsOnItsDiagonal) {
    Motion a = walker(8.0);
    PlanarTransform move{2.0, 3.0, -5.0};
    Motion b = moved(a, move, "copy");
    GraphParams p;
    p.ratio = 0.5;
    GraphBuildReport r;
    MotionGraph g = build_motion_graph({a, b}, p, {}, &r);
    const PlanarTransform back = move.inverse();  // maps the copy onto the original
    int diagonal = 0, cross = 0;
    for (const GraphEdge& e : g.edges) {
        if (e.kind != EdgeKind::Transition || e.clip_a == e.clip_b) continue;
        ++cross;
        // a's window [i, i+k-1] against the copy's [j-k+1, j]: the same frames when j-k+1 = i.
        if (e.b_first == e.a_first) {
            ++diagonal;
            EXPECT_LT(e.distance, 1e-6);
            const PlanarTransform expect = e.clip_a == 0 ? back : move;
            EXPECT_NEAR(std::remainder(e.align.theta - expect.theta, 2 * det::kPi), 0, 1e-6);
            EXPECT_NEAR(e.align.x0, expect.x0, 1e-4);
            EXPECT_NEAR(e.align.z0, expect.z0, 1e-4);
        }
    }
    std::printf("original + rigid copy: %d cross-clip transitions kept, %d on the copy's diagonal; "
                "after SCC %d nodes, %d edges, %.1f %% of frames\n",
                cross, diagonal, r.nodes_after, r.edges_after, 100 * r.frames_kept_share);
    EXPECT_GT(diagonal, 5);
    // The zero-distance diagonal ones are the best: the cross-clip minimum is on the diagonal.
    double best = 1e300;
    bool best_on_diagonal = false;
    for (const GraphEdge& e : g.edges)
        if (e.kind == EdgeKind::Transition && e.clip_a != e.clip_b && e.distance < best) {
            best = e.distance;
            best_on_diagonal = e.b_first == e.a_first;
        }
    EXPECT_TRUE(best_on_diagonal);
    // Both copies survive pruning.
    std::set<int> clips;
    for (auto& v : g.nodes) clips.insert(v.clip);
    EXPECT_EQ(clips, (std::set<int>{0, 1}));
    int kept0 = 0, kept1 = 0;
    for (auto& e : g.edges)
        if (e.kind == EdgeKind::Original) (e.clip_a == 0 ? kept0 : kept1) += e.frames - 1;
    EXPECT_GT(kept0, a.frames() / 2);
    EXPECT_GT(kept1, a.frames() / 2);
}

TEST(Graph, BadInputIsAClearError) {
    Motion w = walker(4.0);
    GraphParams p;
    auto expect_error = [&](const std::vector<Motion>& clips, const GraphParams& params, const char* text) {
        try {
            build_motion_graph(clips, params);
            ADD_FAILURE() << "no error; expected one mentioning '" << text << "'";
        } catch (const InputError& e) {
            EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
        }
    };
    expect_error({}, p, "no clips");
    Motion empty = w;
    empty.root_position.clear();
    empty.rotation.clear();
    expect_error({w, empty}, p, "clip 1 ('walker') is empty");
    Motion one = w;
    one.root_position.resize(1);
    one.rotation.resize(one.joints());
    expect_error({one}, p, "only one frame");
    Motion shorty = w;
    shorty.root_position.resize(6);
    shorty.rotation.resize(size_t(6) * w.joints());
    expect_error({w, shorty}, p, "fewer than the 10-frame");
    Motion nan = w;
    nan.rot(17, 3).x() = std::nan("");
    expect_error({nan}, p, "frame 17");
    Motion other = w;
    other.skeleton.joints[2].name = "Elsewhere";
    expect_error({w, other}, p, "same skeleton");
    GraphParams bad = p;
    bad.ratio = 0;
    expect_error({w}, bad, "ratio");
    bad = p;
    bad.fps = std::nan("");
    expect_error({w}, bad, "fps");
    // A threshold no local minimum is under: an empty graph and a message, not an error.
    GraphParams tight = p;
    tight.threshold = 1e-12;
    GraphBuildReport r;
    MotionGraph g = build_motion_graph({w}, tight, {}, &r);
    EXPECT_EQ(g.node_count(), 0);
    EXPECT_EQ(g.edge_count(), 0);
    EXPECT_NE(r.message.find("threshold"), std::string::npos) << r.message;
}

TEST(Graph, BlendLongerThanTheWindow) {
    GraphParams p;
    p.blend_seconds = 0.5;  // 15 frames, the window stays 10
    GraphBuildReport r;
    MotionGraph g = build_motion_graph({walker()}, p, {}, &r);
    EXPECT_EQ(r.blend_frames, 15);
    ASSERT_GT(r.transition_edges_after, 0);
    for (const GraphEdge& e : g.edges)
        if (e.kind == EdgeKind::Transition) {
            EXPECT_EQ(e.frames, 15);
            EXPECT_EQ(e.b_last - e.b_first, 14);
            EXPECT_EQ(g.nodes[e.to].frame, e.b_last);
        }
    EXPECT_NO_THROW(validate_graph(g, "blend"));
    EXPECT_NO_THROW(graph_from_binary(graph_to_binary(g), "blend.bin"));
}
