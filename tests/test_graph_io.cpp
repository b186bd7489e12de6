// The motion-graph file formats (graph_io): the binary layout byte by byte on a hand-made graph,
// exact JSON / binary round trips of the walker's graph, the summary, and malformed files
// (ParseError naming the field or the byte; never a crash).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <functional>

#include "mograph/error.hpp"
#include "mograph/graph_build.hpp"
#include "mograph/graph_io.hpp"
#include "mograph/params_json.hpp"
#include "mograph/motion_graph.hpp"
#include "mograph/synthetic.hpp"
#include "test_support.hpp"

using namespace mograph;

namespace {
const MotionGraph& walker_graph() {
    static MotionGraph g = [] {
        WalkerOptions o;
        o.seconds = 12.0;
        return build_motion_graph({make_walker(o)}, GraphParams{});
    }();
    return g;
}
}  // namespace

namespace {
// Little-endian, no padding: the layout graph_io.cpp documents, written here on its own.
struct Bytes {
    std::string b;
    template <class T> Bytes& put(T v) { b.append(reinterpret_cast<const char*>(&v), sizeof v); return *this; }
    Bytes& str(const std::string& s) { put(uint32_t(s.size())); b += s; return *this; }
    Bytes& vec(const Vec3& v) { return put(v.x()).put(v.y()).put(v.z()); }
};

// One 5-frame clip of two joints; nodes at frames 1 and 3; an original edge 1..3 and a
// transition from frame 3 back to frame 1 (window 3..4 onto 0..1).
MotionGraph tiny_graph() {
    MotionGraph g;
    g.params.fps = 30;
    g.params.window_seconds = 2.0 / 30;
    g.params.blend_seconds = 0;
    g.params.ratio = 0.5;
    g.params.threshold = 0.25;
    g.params.min_clip_gap_frames = 3;
    Motion m;
    m.name = "tiny";
    m.format = "bvh";
    m.fps = 30;
    m.unit = "cm";
    m.unit_scale = 0.01;
    m.skeleton.joints = {Joint{"Hips", -1, Vec3(0, 0.9, 0), {Channel::Xposition, Channel::Zrotation}, false},
                         Joint{"Head", 0, Vec3(0, 0.7, 0.1), {}, true}};
    for (int f = 0; f < 5; ++f) {
        m.root_position.push_back(Vec3(0.1 * f, 0.9, -0.2 * f));
        m.rotation.push_back(Quat(Eigen::AngleAxisd(0.1 * f, Vec3::UnitY())));
        m.rotation.push_back(Quat::Identity());
    }
    g.clips = {m};
    g.nodes = {GraphNode{0, 1}, GraphNode{0, 3}};
    GraphEdge a;
    a.from = 0; a.to = 1; a.kind = EdgeKind::Original; a.clip_a = 0; a.a_first = 1; a.a_last = 3;
    a.frames = 3; a.duration = 2.0 / 30; a.dx = 0.01; a.dz = 0.3; a.dyaw = 0.2;
    GraphEdge t;
    t.from = 1; t.to = 0; t.kind = EdgeKind::Transition; t.clip_a = 0; t.a_first = 3; t.a_last = 4;
    t.clip_b = 0; t.b_first = 0; t.b_last = 1; t.frames = 2; t.duration = 1.0 / 30; t.dz = 0.1;
    t.distance = 0.125; t.align = PlanarTransform{0.5, -1.0, 2.0};
    g.edges = {a, t};
    g.rebuild_adjacency();
    return g;
}
}  // namespace

TEST(GraphIo, BinaryLayoutByHand) {
    const MotionGraph g = tiny_graph();
    ASSERT_NO_THROW(validate_graph(g, "tiny"));
    Bytes w;
    w.b = "MOGRAPHG";
    w.put(uint32_t(1));
    w.put(30.0).put(2.0 / 30).put(0.0).put(0.5).put(0.25).put(int32_t(3));
    w.put(uint32_t(1));  // clips
    const Motion& m = g.clips[0];
    w.str("tiny").str("bvh").put(30.0).str("cm").put(0.01).put(uint32_t(2));
    w.str("Hips").put(int32_t(-1)).vec(Vec3(0, 0.9, 0)).put(uint8_t(2)).put(uint8_t(0)).put(uint8_t(5)).put(uint8_t(0));
    w.str("Head").put(int32_t(0)).vec(Vec3(0, 0.7, 0.1)).put(uint8_t(0)).put(uint8_t(1));
    w.put(uint32_t(5));
    for (const Vec3& p : m.root_position) w.vec(p);
    for (const Quat& q : m.rotation) w.put(q.w()).put(q.x()).put(q.y()).put(q.z());
    w.put(uint8_t(0));  // no translations
    w.put(uint32_t(2)).put(int32_t(0)).put(int32_t(1)).put(int32_t(0)).put(int32_t(3));
    w.put(uint32_t(2));
    w.put(int32_t(0)).put(int32_t(1)).put(uint8_t(0));
    for (int v : {0, 1, 3, -1, -1, -1, 3}) w.put(int32_t(v));
    for (double v : {2.0 / 30, 0.01, 0.3, 0.2, 0.0, 0.0, 0.0, 0.0}) w.put(v);
    w.put(int32_t(1)).put(int32_t(0)).put(uint8_t(1));
    for (int v : {0, 3, 4, 0, 0, 1, 2}) w.put(int32_t(v));
    for (double v : {1.0 / 30, 0.0, 0.1, 0.0, 0.125, 0.5, -1.0, 2.0}) w.put(v);

    const std::string bin = graph_to_binary(g);
    ASSERT_EQ(bin.size(), w.b.size());
    EXPECT_EQ(bin, w.b);
    // Offsets the malformed-file tests rely on: params.fps at byte 12, the clip count at 56.
    double fps;
    std::memcpy(&fps, bin.data() + 12, 8);
    EXPECT_EQ(fps, 30.0);
    uint32_t clips;
    std::memcpy(&clips, bin.data() + 56, 4);
    EXPECT_EQ(clips, 1u);
    // And back: every field as written.
    MotionGraph r = graph_from_binary(w.b, "tiny.bin");
    EXPECT_EQ(graph_to_binary(r), w.b);
    EXPECT_EQ(r.params.min_clip_gap_frames, 3);
    EXPECT_EQ(r.clips[0].unit, "cm");
    EXPECT_TRUE(r.clips[0].skeleton.joints[1].end_site);
    EXPECT_EQ(r.clips[0].skeleton.joints[0].channels, (std::vector<Channel>{Channel::Xposition, Channel::Zrotation}));
    EXPECT_EQ(r.edges[1].kind, EdgeKind::Transition);
    EXPECT_EQ(r.edges[1].align.z0, 2.0);
    EXPECT_EQ(r.out, (std::vector<std::vector<int>>{{0}, {1}}));
    // The JSON file names the same values.
    nlohmann::json j = nlohmann::json::parse(graph_to_json(g));
    EXPECT_EQ(j["format"], "mograph-graph");
    EXPECT_EQ(j["version"], 1);
    EXPECT_EQ(j["params"]["window_seconds"].get<double>(), 2.0 / 30);
    EXPECT_EQ(j["edges"][1]["kind"], "transition");
    EXPECT_EQ(j["edges"][1]["align"], nlohmann::json({0.5, -1.0, 2.0}));
    EXPECT_EQ(graph_to_binary(graph_from_json(j.dump(), "tiny.json")), w.b);
}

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
