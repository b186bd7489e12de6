// Every resource limit (limits.hpp): an input just over it gives a clear error that names the
// file (and line / byte offset / field), the limit's value and its name; one just under it loads.
// Each test lowers one limit to the size of a small known input (counted independently: by
// hand, from the seed files' build report, or from SOURCES.md) and restores the limits after.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <string>

#include "mograph/asf_amc.hpp"
#include "mograph/bvh.hpp"
#include "mograph/c3d.hpp"
#include "mograph/error.hpp"
#include "mograph/file_io.hpp"
#include "mograph/graph_io.hpp"
#include "mograph/limits.hpp"
#include "mograph/policy.hpp"
#include "mograph/q_learning.hpp"
#include "mograph/schedule.hpp"
#include "test_support.hpp"

namespace mograph {
namespace {

// The error text of f(), or "" when f() did not throw.
template <class F> std::string error_of(F f) {
    try {
        f();
    } catch (const InputError& e) {
        return e.what();
    }
    return "";
}

#define EXPECT_HAS(text, part) EXPECT_NE(std::string(text).find(part), std::string::npos) << (text)

// Hips (6 channels) -> Chest (3) -> End Site: 3 joints; 3 frames -> 9 joint poses.
// Line numbers: ROOT 2, JOINT 6, End Site 10, Frames: 17.
const char* kBvh =
    "HIERARCHY\n"
    "ROOT Hips\n"
    "{\n"
    "  OFFSET 0 0 0\n"
    "  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
    "  JOINT Chest\n"
    "  {\n"
    "    OFFSET 0 10 0\n"
    "    CHANNELS 3 Zrotation Xrotation Yrotation\n"
    "    End Site\n"
    "    {\n"
    "      OFFSET 0 10 0\n"
    "    }\n"
    "  }\n"
    "}\n"
    "MOTION\n"
    "Frames: 3\n"
    "Frame Time: 0.0333333\n"
    "0 90 0 0 0 0 0 0 0\n"
    "1 90 0 0 10 0 0 0 0\n"
    "2 90 0 0 20 0 0 0 0\n";

Motion bvh() {
    BvhOptions o;
    o.unit_scale = 0.01;
    return parse_bvh(kBvh, "limits.bvh", o);
}

TEST(Limits, DefaultsAreTheDocumentedValues) {
    const Limits d;
    EXPECT_EQ(d.max_file_bytes, 512ull * 1024 * 1024);
    EXPECT_EQ(d.max_frames, 10000000);
    EXPECT_EQ(d.max_joints, 10000);
    EXPECT_EQ(d.max_markers, 10000);
    EXPECT_EQ(d.max_poses, 50000000);
    EXPECT_EQ(d.max_line_bytes, 1024u * 1024u);
    EXPECT_EQ(d.max_string_bytes, 1024u * 1024u);
    EXPECT_EQ(d.max_steps, 1000000);
    EXPECT_EQ(d.max_episodes, 1000000000);
}

TEST(Limits, OverrideIsRestored) {
    const int64_t before = limits().max_frames;
    {
        LimitsOverride o;
        limits().max_frames = 2;
        EXPECT_EQ(limits().max_frames, 2);
    }
    EXPECT_EQ(limits().max_frames, before);
}

TEST(Limits, FileBytes) {
    const std::string path = mograph::test::scratch_dir() + "limits_100_bytes.bin";
    { std::ofstream(path, std::ios::binary) << std::string(100, 'x'); }
    LimitsOverride o;
    limits().max_file_bytes = 100;
    EXPECT_EQ(read_file(path).size(), 100u);
    limits().max_file_bytes = 99;
    std::string e = error_of([&] { read_file(path); });
    EXPECT_HAS(e, path + ": file is larger than the limit of 99 bytes (limits().max_file_bytes)");
    // The loaders read through it too.
    e = error_of([&] { load_bvh(path); });
    EXPECT_HAS(e, "limits().max_file_bytes");
    std::remove(path.c_str());
}

TEST(Limits, BvhJoints) {
    ASSERT_EQ(bvh().joints(), 3);
    LimitsOverride o;
    limits().max_joints = 3;
    EXPECT_EQ(bvh().joints(), 3);
    limits().max_joints = 2;
    std::string e = error_of(bvh);
    EXPECT_HAS(e, "limits.bvh:10:");  // the End Site, the third joint
    EXPECT_HAS(e, "more than 2 joints (the limit, limits().max_joints)");
}

TEST(Limits, BvhFrames) {
    LimitsOverride o;
    limits().max_frames = 3;
    EXPECT_EQ(bvh().frames(), 3);
    limits().max_frames = 2;
    std::string e = error_of(bvh);
    EXPECT_HAS(e, "limits.bvh:17: Frames: 3 is more than the limit of 2 frames (limits().max_frames)");
}

TEST(Limits, BvhPoses) {
    LimitsOverride o;
    limits().max_poses = 9;  // 3 frames x 3 joints
    EXPECT_EQ(bvh().frames(), 3);
    limits().max_poses = 8;
    std::string e = error_of(bvh);
    EXPECT_HAS(e, "limits.bvh:17: Frames: 3 x 3 joints is more than the limit of 8 joint poses (limits().max_poses)");
}

// tests/data/asf_amc/tiny.asf: 4 bones; tiny.amc: 3 frames.
AsfSkeleton tiny_asf() { return parse_asf(test::read_file(test::test_data("asf_amc/tiny.asf")), "tiny.asf"); }
Motion tiny_amc(const AsfSkeleton& asf) {
    AmcOptions o;
    o.unit_scale = 1;
    return parse_amc(test::read_file(test::test_data("asf_amc/tiny.amc")), asf, "tiny.amc", o);
}

TEST(Limits, AsfBones) {
    LimitsOverride o;
    limits().max_joints = 4;
    EXPECT_EQ(tiny_asf().bones.size(), 4u);
    limits().max_joints = 3;
    std::string e = error_of(tiny_asf);
    EXPECT_HAS(e, "tiny.asf:");
    EXPECT_HAS(e, "more than 3 bones (the limit, limits().max_joints)");
    // A skeleton built under a larger limit is refused by the AMC reader too.
    limits().max_joints = 4;
    AsfSkeleton asf = tiny_asf();
    limits().max_joints = 3;
    e = error_of([&] { tiny_amc(asf); });
    EXPECT_HAS(e, "ASF skeleton has 4 bones, more than the limit of 3 (limits().max_joints)");
}

TEST(Limits, AmcFrames) {
    AsfSkeleton asf = tiny_asf();
    LimitsOverride o;
    limits().max_frames = 3;
    EXPECT_EQ(tiny_amc(asf).frames(), 3);
    limits().max_frames = 2;
    std::string e = error_of([&] { tiny_amc(asf); });
    EXPECT_HAS(e, "tiny.amc:");
    EXPECT_HAS(e, "more than 2 frames (the limit, limits().max_frames)");
}

TEST(Limits, AmcPoses) {
    AsfSkeleton asf = tiny_asf();
    const int J = tiny_amc(asf).joints();
    ASSERT_GE(J, 5);  // root + 4 bones (+ end sites)
    LimitsOverride o;
    limits().max_poses = 3 * J;
    EXPECT_EQ(tiny_amc(asf).frames(), 3);
    limits().max_poses = 3 * J - 1;
    std::string e = error_of([&] { tiny_amc(asf); });
    EXPECT_HAS(e, "tiny.amc:");
    EXPECT_HAS(e, "more than the limit of " + std::to_string(3 * J - 1) + " joint poses");
    EXPECT_HAS(e, "(limits().max_poses)");
}

TEST(Limits, AsfLineBytes) {
    // The longest line of tiny.asf, counted here without its line ending.
    const std::string text = test::read_file(test::test_data("asf_amc/tiny.asf"));
    size_t longest = 0, longest_line = 0, line = 0, start = 0;
    while (start < text.size()) {
        size_t end = text.find('\n', start);
        if (end == std::string::npos) end = text.size();
        size_t n = end - start;
        if (n > 0 && text[end - 1] == '\r') --n;
        ++line;
        if (n > longest) longest = n, longest_line = line;
        start = end + 1;
    }
    ASSERT_GT(longest, 10u);
    LimitsOverride o;
    limits().max_line_bytes = longest;
    EXPECT_EQ(tiny_asf().bones.size(), 4u);
    limits().max_line_bytes = longest - 1;
    std::string e = error_of(tiny_asf);
    EXPECT_HAS(e, "tiny.asf:" + std::to_string(longest_line) + ": line is longer than the limit of " +
                      std::to_string(longest - 1) + " bytes (limits().max_line_bytes)");
}

// 85_02.c3d: 41 markers, frames 1..810 (SOURCES.md).
TEST(Limits, C3dMarkersAndFrames) {
    MOGRAPH_REQUIRE_MOCAP("cmu/c3d/85_02.c3d");
    const std::string bytes = test::read_file(test::mocap("cmu/c3d/85_02.c3d"));
    LimitsOverride o;
    limits().max_markers = 41;
    limits().max_frames = 810;
    MarkerMotion m = parse_c3d(bytes, "85_02.c3d");
    EXPECT_EQ(m.markers(), 41);
    EXPECT_EQ(m.frames(), 810);
    limits().max_markers = 40;
    std::string e = error_of([&] { parse_c3d(bytes, "85_02.c3d"); });
    EXPECT_HAS(e, "85_02.c3d: byte ");
    EXPECT_HAS(e, "POINT:USED = 41 markers is more than the limit of 40 (limits().max_markers)");
    limits().max_markers = 41;
    limits().max_frames = 809;
    e = error_of([&] { parse_c3d(bytes, "85_02.c3d"); });
    EXPECT_HAS(e, "85_02.c3d: byte ");
    EXPECT_HAS(e, "frame count 810 is more than the limit of 809 (limits().max_frames)");
}

// The committed fuzz seed graphs: 5 nodes, 6 edges (mograph graph build's report, README there).
std::string seed(const std::string& rel) { return test::read_file(test::test_data("fuzz-seeds/" + rel)); }

TEST(Limits, GraphNodesAndEdges) {
    for (const char* rel : {"graph_json/walker-1joint.json", "graph_binary/walker-1joint.bin"}) {
        SCOPED_TRACE(rel);
        const std::string bytes = seed(rel);
        LimitsOverride o;
        limits().max_graph_nodes = 5;
        limits().max_graph_edges = 6;
        MotionGraph g = graph_from_bytes(bytes, "g");
        EXPECT_EQ(g.node_count(), 5);
        EXPECT_EQ(g.edges.size(), 6u);
        limits().max_graph_nodes = 4;
        std::string e = error_of([&] { graph_from_bytes(bytes, "g"); });
        EXPECT_HAS(e, "is more than the limit of 4 (limits().max_graph_nodes)");
        limits().max_graph_nodes = 5;
        limits().max_graph_edges = 5;
        e = error_of([&] { graph_from_bytes(bytes, "g"); });
        EXPECT_HAS(e, "is more than the limit of 5 (limits().max_graph_edges)");
        // Where: the JSON reader names the field, the binary one the byte offset of the count.
        EXPECT_HAS(e, std::string(rel).find(".bin") != std::string::npos ? "g: byte " : "g: edges: 6 edges");
    }
}

TEST(Limits, GraphStringBytes) {
    const std::string bytes = seed("graph_binary/walker-1joint.bin");
    MotionGraph g = graph_from_binary(bytes, "g.bin");
    // Longest string in the file: the clip's name, format, unit or a joint name.
    size_t longest = std::max({g.clips[0].name.size(), g.clips[0].format.size(), g.clips[0].unit.size()});
    for (const Joint& j : g.clips[0].skeleton.joints) longest = std::max(longest, j.name.size());
    ASSERT_EQ(longest, std::string("synthetic").size());
    LimitsOverride o;
    limits().max_string_bytes = uint32_t(longest);
    EXPECT_EQ(graph_from_binary(bytes, "g.bin").node_count(), 5);
    limits().max_string_bytes = uint32_t(longest - 1);
    std::string e = error_of([&] { graph_from_binary(bytes, "g.bin"); });
    EXPECT_HAS(e, "g.bin: byte ");
    EXPECT_HAS(e, "string length 9 is more than the limit of 8 bytes (limits().max_string_bytes)");
}

TEST(Limits, PolicyNodesAndEdges) {
    const std::string text = seed("policy/paper.json");  // trained on the 5-node, 6-edge seed graph
    LimitsOverride o;
    limits().max_graph_nodes = 5;
    limits().max_graph_edges = 6;
    Policy p = policy_from_text(text, "paper.json");
    EXPECT_EQ(p.nodes, 5);
    EXPECT_EQ(p.edges, 6);
    limits().max_graph_nodes = 4;
    EXPECT_HAS(error_of([&] { policy_from_text(text, "paper.json"); }),
               "paper.json: field 'nodes': 5 is more than the limit of 4 (limits().max_graph_nodes)");
    limits().max_graph_nodes = 5;
    limits().max_graph_edges = 5;
    EXPECT_HAS(error_of([&] { policy_from_text(text, "paper.json"); }),
               "paper.json: field 'edges': 6 is more than the limit of 5 (limits().max_graph_edges)");
}

TEST(Limits, ScheduleEpisodes) {
    LimitsOverride o;
    limits().max_episodes = 1000;
    EXPECT_EQ(parse_training_schedule("600:+x,400:+z").total(), 1000);
    limits().max_episodes = 999;
    std::string e = error_of([] { parse_training_schedule("600:+x,400:+z"); });
    EXPECT_HAS(e, "at character 8 (segment 2, '400:+z'): the schedule has 1000 episodes, more than the limit of 999 "
                  "(limits().max_episodes)");
    // Replay schedules count steps, not episodes.
    EXPECT_EQ(parse_replay_schedule("600:+x,400:+z").total(), 1000);
}

TEST(Limits, ScheduleCount) {
    LimitsOverride o;
    limits().max_schedule_count = 500;
    EXPECT_EQ(parse_replay_schedule("500:+x").total(), 500);
    std::string e = error_of([] { parse_replay_schedule("10:+z,501:+x"); });
    EXPECT_HAS(e, "at character 7 (segment 2, '501:+x'): count is more than the limit of 500 (limits().max_schedule_count)");
}

TEST(Limits, ScheduleSegments) {
    LimitsOverride o;
    limits().max_schedule_segments = 3;
    EXPECT_EQ(parse_training_schedule("1:+x,1:+z,1:-x").segments.size(), 3u);
    std::string e = error_of([] { parse_training_schedule("1:+x,1:+z,1:-x,1:-z"); });
    EXPECT_HAS(e, "at character 16 (segment 4, ''): more than the limit of 3 segments (limits().max_schedule_segments)");
}

TEST(Limits, StepsPerEpisode) {
    QParams p;
    p.mu = 0.1;
    p.epsilon = 0.1;
    LimitsOverride o;
    limits().max_steps = 200;
    p.max_steps = 200;
    EXPECT_EQ(error_of([&] { check_q_params(p); }), "");
    p.max_steps = 201;
    EXPECT_HAS(error_of([&] { check_q_params(p); }), "steps per episode must be in [1, 200] (limits().max_steps), got 201");
}

}  // namespace
}  // namespace mograph
