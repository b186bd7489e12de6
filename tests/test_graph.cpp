// Building the motion graph on the built-in walker: conventions, the rigid-copy diagonal, SCC
// pruning, bad input, and the JSON / binary formats (round trips and malformed files).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <set>

#include "mograph/alignment.hpp"
#include "mograph/detmath.hpp"
#include "mograph/error.hpp"
#include "mograph/graph_build.hpp"
#include "mograph/graph_io.hpp"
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

// ---------------------------------------------------------------- formats
TEST(GraphIo, JsonAndBinaryRoundTripsAreExact) {
    MotionGraph g = walker_graph();
    g.clips[0].translation.assign(g.clips[0].rotation.size(), Vec3(0.1, 1.0 / 3.0, -2e-7));
    const std::string json = graph_to_json(g);
    const std::string bin = graph_to_binary(g);
    MotionGraph from_json = graph_from_json(json, "g.json");
    MotionGraph from_bin = graph_from_binary(bin, "g.bin");
    // Exact: re-serialising gives the same bytes, and the two readers agree.
    EXPECT_EQ(graph_to_json(from_json), json);
    EXPECT_EQ(graph_to_binary(from_bin), bin);
    EXPECT_EQ(graph_to_binary(from_json), bin);
    // Spot checks on the values themselves.
    ASSERT_EQ(from_bin.edge_count(), g.edge_count());
    for (int e = 0; e < g.edge_count(); ++e) {
        EXPECT_EQ(from_json.edges[e].dx, g.edges[e].dx);
        EXPECT_EQ(from_bin.edges[e].align.theta, g.edges[e].align.theta);
        EXPECT_EQ(from_json.edges[e].kind, g.edges[e].kind);
    }
    EXPECT_EQ(from_json.clips[0].rotation[1234].coeffs(), g.clips[0].rotation[1234].coeffs());
    EXPECT_EQ(from_bin.clips[0].translation[99], g.clips[0].translation[99]);
    EXPECT_EQ(from_bin.clips[0].skeleton.joints[5].name, g.clips[0].skeleton.joints[5].name);
    EXPECT_EQ(from_bin.out, g.out);
    EXPECT_EQ(graph_from_bytes(bin).edge_count(), g.edge_count());
    EXPECT_EQ(graph_from_bytes(json).edge_count(), g.edge_count());
    std::printf("walker graph: JSON %zu bytes, binary %zu bytes\n", json.size(), bin.size());
    // The summary has the edges but no poses.
    auto s = graph_summary_json(g);
    EXPECT_EQ(s["edges"].size(), size_t(g.edge_count()));
    EXPECT_EQ(s["nodes"].size(), size_t(g.node_count()));
    EXPECT_EQ(s["edges"][0]["dz"].get<double>(), g.edges[0].dz);
    EXPECT_FALSE(s["clips"][0].contains("rotation"));
}

namespace {
std::string error_of(const std::function<void()>& f) {
    try {
        f();
    } catch (const ParseError& e) {
        return e.what();
    } catch (const std::exception& e) {
        return std::string("WRONG TYPE: ") + e.what();
    }
    return "NO ERROR";
}
}  // namespace

TEST(GraphIo, MalformedJsonNamesTheField) {
    const MotionGraph& g = walker_graph();
    const nlohmann::json good = nlohmann::json::parse(graph_to_json(g));
    auto read = [](const nlohmann::json& j) { return error_of([&] { graph_from_json(j.dump(), "bad.json"); }); };
    auto contains = [](const std::string& s, const char* t) { return s.find(t) != std::string::npos; };

    EXPECT_TRUE(contains(error_of([] { graph_from_json("{\"format\": ", "bad.json"); }), "bad.json: byte"));
    EXPECT_TRUE(contains(error_of([] { graph_from_json("[1,2]", "bad.json"); }), "object"));
    nlohmann::json j = good;
    j["version"] = 99;
    EXPECT_TRUE(contains(read(j), "unsupported format version 99")) << read(j);
    j = good;
    j["format"] = "something";
    EXPECT_TRUE(contains(read(j), "not a motion graph"));
    j = good;
    j["edges"][3]["to"] = 100000;
    EXPECT_TRUE(contains(read(j), "edges[3].to")) << read(j);
    j = good;
    j["edges"][2]["a_first"] = -4;
    EXPECT_TRUE(contains(read(j), "edges[2].a_first")) << read(j);
    j = good;
    j["edges"][1].erase("dyaw");
    EXPECT_TRUE(contains(read(j), "edges[1].dyaw: missing")) << read(j);
    j = good;
    j["edges"][0]["dx"] = nullptr;  // what a NaN becomes in JSON
    EXPECT_TRUE(contains(read(j), "edges[0].dx: expected a number")) << read(j);
    j = good;
    j["nodes"][0][1] = 99999;
    EXPECT_TRUE(contains(read(j), "nodes[0].frame")) << read(j);
    j = good;
    j["clips"][0]["rotation"].erase(j["clips"][0]["rotation"].size() - 1);
    EXPECT_TRUE(contains(read(j), "clips[0].rotation: expected")) << read(j);
    j = good;
    j["clips"][0]["joints"][4]["parent"] = 9;
    EXPECT_TRUE(contains(read(j), "clips[0].joints[4].parent")) << read(j);
    j = good;
    j["clips"][0]["rotation"][8] = 5.0;
    EXPECT_TRUE(contains(read(j), "unit quaternion")) << read(j);
    j = good;
    j["edges"][0]["kind"] = "teleport";
    EXPECT_TRUE(contains(read(j), "edges[0].kind")) << read(j);
}

TEST(GraphIo, MalformedBinaryNeverCrashes) {
    const MotionGraph& g = walker_graph();
    const std::string bin = graph_to_binary(g);
    // Every truncation is a ParseError with a byte offset.
    for (size_t cut : {size_t(0), size_t(3), size_t(8), size_t(11), size_t(20), size_t(60), bin.size() / 3,
                       bin.size() / 2, bin.size() - 200, bin.size() - 1}) {
        std::string e = error_of([&] { graph_from_binary(std::string_view(bin).substr(0, cut), "g.bin"); });
        EXPECT_NE(e.find("g.bin"), std::string::npos) << "cut " << cut << ": " << e;
        EXPECT_EQ(e.find("NO ERROR"), std::string::npos) << "cut " << cut;
        EXPECT_EQ(e.find("WRONG TYPE"), std::string::npos) << "cut " << cut << ": " << e;
    }
    std::string b = bin;
    b[8] = 7;  // version 7
    EXPECT_NE(error_of([&] { graph_from_binary(b, "g.bin"); }).find("unsupported format version 7"), std::string::npos);
    b = bin;
    b[0] = 'X';
    EXPECT_NE(error_of([&] { graph_from_binary(b, "g.bin"); }).find("bad magic"), std::string::npos);
    // A huge clip count is refused before anything is allocated.
    b = bin;
    const size_t clip_count_at = 8 + 4 + 5 * 8 + 4;
    uint32_t huge = 0xFFFFFFFFu;
    std::memcpy(&b[clip_count_at], &huge, 4);
    EXPECT_NE(error_of([&] { graph_from_binary(b, "g.bin"); }).find("cannot fit"), std::string::npos);
    // NaN in params.fps.
    b = bin;
    double nan = std::nan("");
    std::memcpy(&b[12], &nan, 8);
    EXPECT_NE(error_of([&] { graph_from_binary(b, "g.bin"); }).find("byte 12: params.fps is not a finite number"),
              std::string::npos)
        << error_of([&] { graph_from_binary(b, "g.bin"); });
    // Trailing garbage.
    EXPECT_NE(error_of([&] { graph_from_binary(bin + "xx", "g.bin"); }).find("unexpected bytes"), std::string::npos);
    // Random byte flips: an error or a valid graph, never a crash.
    uint64_t s = 12345;
    for (int trial = 0; trial < 300; ++trial) {
        b = bin;
        s = s * 6364136223846793005ULL + 1442695040888963407ULL;
        size_t at = size_t(s >> 33) % b.size();
        b[at] = char(b[at] ^ (1 + ((s >> 20) & 0x7f)));
        try {
            graph_from_binary(b, "g.bin");
        } catch (const ParseError&) {
        }
    }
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
