// Files as other tools write them (tests/data/other_tools, made by make_fixtures.py): BVH position
// channels that repeat the OFFSETs, a ROOT that never moves, a ROOT OFFSET with absolute
// positions, all three at once, and the walk as C3D markers. The truth is the generator's design
// (bones in cm, 169 cm tall, feet on the floor, 6.6 m on an arc turning 126 degrees), not
// mograph's output. Each fixture is also read the way mograph read it before issue 11 (positions
// added to OFFSETs, the ROOT as the trajectory), and must fail there.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "mograph/bvh.hpp"
#include "mograph/c3d.hpp"
#include "mograph/error.hpp"
#include "mograph/kinematics.hpp"
#include "mograph/markers.hpp"
#include "mograph/motion_io.hpp"
#include "test_support.hpp"

using namespace mograph;

namespace {

const char* kBvhFixtures[] = {"six_channels.bvh", "static_root.bvh", "root_offset.bvh", "game_export.bvh"};

std::string fixture(const std::string& name) { return test::test_data("other_tools/" + name); }

Motion load(const std::string& name, BvhPositions rule = BvhPositions::Auto, const std::string& root = "") {
    LoadOptions o;
    o.bvh_positions = rule;
    o.root_joint = root;
    return load_motions({fixture(name)}, o).at(0);
}

// What the tests measure, each against the generator's design.
struct Figures {
    double thigh_max_error = 0;  // |bone - 43 cm|, worst frame, both legs
    double shin_max_error = 0;   // |bone - 42 cm|
    double height = 0;           // standing_height
    double floor_share = 0;      // frames whose lowest foot point is within 5 cm of y = 0
    double distance = 0;         // distance_travelled (the ground joint)
    double turn_deg = 0;         // heading change of the ground joint, first to last frame
};

Figures measure(const Motion& m) {
    Figures r;
    const int feet[] = {m.skeleton.find("LeftFoot"), m.skeleton.find("LeftFoot_end"), m.skeleton.find("RightFoot"),
                        m.skeleton.find("RightFoot_end")};
    const int lu = m.skeleton.find("LeftUpLeg"), ll = m.skeleton.find("LeftLeg"), lf = feet[0];
    const int ru = m.skeleton.find("RightUpLeg"), rl = m.skeleton.find("RightLeg"), rf = feet[2];
    int on_floor = 0;
    for (int f = 0; f < m.frames(); ++f) {
        const auto p = forward_kinematics(m, f);
        r.thigh_max_error = std::max({r.thigh_max_error, std::fabs((p[ll] - p[lu]).norm() - 0.43),
                                      std::fabs((p[rl] - p[ru]).norm() - 0.43)});
        r.shin_max_error = std::max({r.shin_max_error, std::fabs((p[lf] - p[ll]).norm() - 0.42),
                                     std::fabs((p[rf] - p[rl]).norm() - 0.42)});
        double low = 1e300;
        for (int j : feet) low = std::min(low, p[j].y());
        on_floor += std::fabs(low) < 0.05;
    }
    r.height = standing_height(m);
    r.floor_share = double(on_floor) / m.frames();
    r.distance = distance_travelled(m);
    const auto h = root_heading(m);
    r.turn_deg = std::remainder(h.back() - h.front(), 2 * M_PI) * 180 / M_PI;
    return r;
}

// The bar: bones equal to the OFFSETs, 1.4-2.0 m tall, the lowest foot on the floor in most
// frames, more than 1 m travelled; here also the design's 6.6 m and its left turn of 126 degrees
// (heading from +x toward +z is a negative yaw_of: yaw_of measures from +z toward +x).
void expect_design(const Figures& f) {
    EXPECT_LT(f.thigh_max_error, 1e-6);
    EXPECT_LT(f.shin_max_error, 1e-6);
    EXPECT_GT(f.height, 1.4);
    EXPECT_LT(f.height, 2.0);
    EXPECT_GT(f.floor_share, 0.9);
    EXPECT_GT(f.distance, 1.0);
    EXPECT_NEAR(f.distance, 6.6, 0.05);
    EXPECT_NEAR(f.turn_deg, -126.05, 0.5);
}

bool meets_design(const Figures& f) {
    return f.thigh_max_error < 1e-6 && f.shin_max_error < 1e-6 && f.height > 1.4 && f.height < 2.0 &&
           f.floor_share > 0.9 && f.distance > 1.0;
}

std::string root_of(const Motion& m) { return m.skeleton.joints[0].name; }

}  // namespace

TEST(OtherTools, EveryBvhFixtureReadsAsDesigned) {
    for (const char* name : kBvhFixtures) {
        SCOPED_TRACE(name);
        const Motion m = load(name);
        EXPECT_EQ(m.frames(), 181);
        EXPECT_NEAR(m.fps, 30.0, 1e-5);
        EXPECT_EQ(m.unit, "cm");
        EXPECT_EQ(m.skeleton.joints[size_t(m.skeleton.ground_joint)].name, "Hips");
        expect_design(measure(m));
    }
}

// Before issue 11 position channels were added to OFFSETs and the ROOT was the trajectory: read
// that way, every fixture misses the design (the figures: bones doubled, 0 m travelled,
// feet 0.97 m above the floor).
TEST(OtherTools, TheOldReadingFailsEveryBvhFixture) {
    for (const char* name : kBvhFixtures) {
        SCOPED_TRACE(name);
        const Motion probe = load(name);
        const Figures old = measure(load(name, BvhPositions::Add, root_of(probe)));
        EXPECT_FALSE(meets_design(old));
        std::printf("  %-17s old: thigh %+.3f m, height %.2f m, floor %.0f%%, distance %.2f m; now: height %.2f m, "
                    "floor %.0f%%, distance %.2f m\n",
                    name, old.thigh_max_error, old.height, 100 * old.floor_share, old.distance,
                    measure(probe).height, 100 * measure(probe).floor_share, measure(probe).distance);
    }
    const Figures six = measure(load("six_channels.bvh", BvhPositions::Add));
    EXPECT_NEAR(six.thigh_max_error, 0.43, 1e-6);  // doubled
    EXPECT_GT(six.height, 2.5);
    EXPECT_EQ(measure(load("static_root.bvh", BvhPositions::Auto, "Reference")).distance, 0.0);
    const Figures offset = measure(load("root_offset.bvh", BvhPositions::Add));
    EXPECT_EQ(offset.floor_share, 0.0);  // floating 0.97 m up
}

// Each convention on its own: the rule per joint (bvh.hpp) picks replace exactly where the channels
// repeat or contain the OFFSET, and replace everywhere reads the same as auto for these files.
TEST(OtherTools, ReplaceEverywhereAgreesWithAuto) {
    for (const char* name : kBvhFixtures) {
        SCOPED_TRACE(name);
        const Motion a = load(name), r = load(name, BvhPositions::Replace);
        double worst = 0;
        for (int f = 0; f < a.frames(); ++f) {
            const auto pa = forward_kinematics(a, f), pr = forward_kinematics(r, f);
            for (int j = 0; j < a.joints(); ++j) worst = std::max(worst, (pa[j] - pr[j]).norm());
        }
        EXPECT_LT(worst, 1e-12);
    }
    // Channels equal to the OFFSETs leave no translation at all: the motion is a plain rotation BVH.
    EXPECT_TRUE(load("six_channels.bvh").translation.empty());
    EXPECT_TRUE(load("game_export.bvh").translation.size() > 0);  // Hips still moves under Root
}

// A ROOT with an OFFSET and channels holding displacements from it (what mograph wrote before
// issue 11: channel = root - OFFSET) is still added.
TEST(OtherTools, DisplacementChannelsAreAdded) {
    const std::string text =
        "HIERARCHY\nROOT hip\n{\n  OFFSET 0 0.9 0\n  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
        "  End Site\n  {\n    OFFSET 0 0.8 0\n  }\n}\nMOTION\nFrames: 3\nFrame Time: 0.1\n"
        "0 0.02 0 0 0 0\n0.5 -0.03 0 0 0 0\n1.0 0.01 0.2 0 0 0\n";
    BvhOptions o;
    o.unit_scale = 1;
    const Motion m = parse_bvh(text, "old.bvh", o);
    EXPECT_NEAR(m.root_position[0].y(), 0.92, 1e-12);
    EXPECT_NEAR(m.root_position[2].x(), 1.0, 1e-12);
    EXPECT_EQ(m.skeleton.ground_joint, 0);
}

// write_bvh writes ROOT OFFSET 0 with absolute positions and no position channels where nothing
// moves, so readers that add and readers that replace read the same file the same way.
TEST(OtherTools, WrittenFilesReadTheSameAddedOrReplaced) {
    std::vector<Motion> motions;
    for (const char* name : kBvhFixtures) motions.push_back(load(name));
    motions.push_back(markers_to_motion(load_c3d(fixture("walk_markers.c3d"))));
    for (const Motion& m : motions) {
        SCOPED_TRACE(m.name);
        const std::string text = write_bvh(m);
        EXPECT_NE(text.find("ROOT " + m.skeleton.joints[0].name + "\n{\n  OFFSET 0 0 0\n"), std::string::npos);
        double worst = 0;
        for (BvhPositions rule : {BvhPositions::Add, BvhPositions::Replace, BvhPositions::Auto}) {
            BvhOptions o;
            o.unit_scale = 1;
            o.positions = rule;
            const Motion back = parse_bvh(text, "w.bvh", o);
            ASSERT_EQ(back.frames(), m.frames());
            for (int f = 0; f < m.frames(); ++f) {
                const auto pa = forward_kinematics(m, f), pb = forward_kinematics(back, f);
                for (int j = 0; j < m.joints(); ++j) worst = std::max(worst, (pa[j] - pb[j]).norm());
            }
            EXPECT_EQ(back.skeleton.ground_joint, m.skeleton.ground_joint) << bvh_positions_name(rule);
        }
        EXPECT_LT(worst, 1e-7);
    }
}

// The ground joint: detected (Hips under a static ROOT), named by --root-joint, refused when the
// skeleton has no such joint (naming the file).
TEST(OtherTools, GroundJointDetectedOrNamed) {
    const Motion s = load("static_root.bvh");
    EXPECT_EQ(s.skeleton.joints[0].name, "Reference");
    EXPECT_EQ(s.skeleton.joints[size_t(s.skeleton.ground_joint)].name, "Hips");
    EXPECT_EQ(load("static_root.bvh", BvhPositions::Auto, "Spine").skeleton.ground_joint, s.skeleton.find("Spine"));
    try {
        load("static_root.bvh", BvhPositions::Auto, "Pelvis");
        FAIL() << "no error";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("static_root.bvh: --root-joint 'Pelvis' is not a joint"), std::string::npos)
            << e.what();
    }
    EXPECT_EQ(load("six_channels.bvh").skeleton.ground_joint, 0);  // the ROOT moves: it is the ground joint
    // The ground joint's world pose: Hips of static_root equals the ROOT of six_channels (same walk).
    const Motion six = load("six_channels.bvh");
    for (int f : {0, 90, 180}) {
        EXPECT_LT((ground_position(s, f) - ground_position(six, f)).norm(), 1e-9);
        EXPECT_NEAR(ground_heading(s, f), ground_heading(six, f), 1e-12);
    }
}

// The walk as markers: the root is the pelvis centroid, the ground joint, and it travels the arc.
TEST(OtherTools, MarkerWalkHasItsPelvisAsGroundJoint) {
    const MarkerMotion mm = load_c3d(fixture("walk_markers.c3d"));
    EXPECT_EQ(mm.markers(), 26);
    EXPECT_EQ(mm.frames(), 181);
    EXPECT_EQ(std::string(marker_root_name(mm)), "pelvis");
    const Motion m = markers_to_motion(mm);
    EXPECT_EQ(m.skeleton.ground_joint, 0);
    EXPECT_NEAR(distance_travelled(m), 6.6, 0.1);
    const auto h = root_heading(m);
    EXPECT_NEAR(std::remainder(h.back() - h.front(), 2 * M_PI) * 180 / M_PI, -126.05, 1.0);
    // A label that is not UTF-8 is kept byte for byte.
    const MarkerMotion latin = load_c3d(fixture("latin1_label.c3d"));
    EXPECT_NE(std::find(latin.labels.begin(), latin.labels.end(), "M\xfcller:C7"), latin.labels.end());
}

// ---- the ground joint through the graph, the learner and synthesis ------------------------------

#include "mograph/environment.hpp"
#include "mograph/graph_build.hpp"
#include "mograph/graph_io.hpp"
#include "mograph/synthesis.hpp"

namespace {
int turning_edges(const MotionGraph& g) {
    int n = 0;
    for (const GraphEdge& e : g.edges) n += std::fabs(e.dyaw) > 1e-9;
    return n;
}
}  // namespace

// static_root.bvh is six_channels.bvh's walk hung below a ROOT at the origin: with the ground joint
// (and the point clouds of the body alone) its graph is the same graph, and it can turn. Read the
// old way (the ROOT as the trajectory) every original edge has dx = dz = dyaw = 0.
TEST(OtherTools, StaticRootGivesTheSameGraphAsItsWalk) {
    const MotionGraph six = build_motion_graph({load("six_channels.bvh")}, GraphParams{});
    for (const char* name : {"static_root.bvh", "game_export.bvh"}) {
        SCOPED_TRACE(name);
        const MotionGraph g = build_motion_graph({load(name)}, GraphParams{});
        ASSERT_EQ(g.node_count(), six.node_count());
        ASSERT_EQ(g.edge_count(), six.edge_count());
        for (int e = 0; e < g.edge_count(); ++e) {
            EXPECT_EQ(g.edges[e].from, six.edges[e].from);
            EXPECT_EQ(g.edges[e].to, six.edges[e].to);
            EXPECT_NEAR(g.edges[e].dx, six.edges[e].dx, 1e-9);
            EXPECT_NEAR(g.edges[e].dz, six.edges[e].dz, 1e-9);
            EXPECT_NEAR(g.edges[e].dyaw, six.edges[e].dyaw, 1e-9);
        }
        EXPECT_GT(turning_edges(g), g.edge_count() / 2);
        std::printf("  %s: %d nodes, %d edges, %d with dyaw != 0\n", name, g.node_count(), g.edge_count(), turning_edges(g));
    }
    const MotionGraph old = build_motion_graph({load("static_root.bvh", BvhPositions::Add, "Reference")}, GraphParams{});
    int original = 0;
    for (const GraphEdge& e : old.edges)
        if (e.kind == EdgeKind::Original) {  // (transitions turn by their alignment alone)
            ++original;
            EXPECT_EQ(std::hypot(e.dx, e.dz), 0.0);
            EXPECT_EQ(e.dyaw, 0.0);
        }
    EXPECT_GT(original, 0);
    std::printf("  static_root.bvh read the old way: %d nodes, %d edges, %d with dyaw != 0\n", old.node_count(),
                old.edge_count(), turning_edges(old));
}

// The same random walk synthesized from both graphs moves the body the same way (the blend follows
// the ground joint, not the ROOT at the origin), and the learner starts each node where the hips are.
TEST(OtherTools, StaticRootSynthesizesItsWalk) {
    const MotionGraph six = build_motion_graph({load("six_channels.bvh")}, GraphParams{});
    const MotionGraph st = build_motion_graph({load("static_root.bvh")}, GraphParams{});
    const std::vector<int> path = random_walk(six, 60, 2, -1);
    ASSERT_EQ(path, random_walk(st, 60, 2, -1));
    const Motion a = synthesize(six, path), b = synthesize(st, path);
    ASSERT_EQ(a.frames(), b.frames());
    double worst = 0;
    for (int f = 0; f < a.frames(); ++f) {
        const auto pa = forward_kinematics(a, f), pb = forward_kinematics(b, f);
        for (int j = 0; j < a.joints(); ++j) worst = std::max(worst, (pa[j] - pb[size_t(b.skeleton.find(a.skeleton.joints[j].name))]).norm());
    }
    EXPECT_LT(worst, 1e-9);
    const Environment ea(six, EnvOptions{}), eb(st, EnvOptions{});
    for (int n = 0; n < six.node_count(); ++n) {
        EXPECT_NEAR(ea.start_pose(n).x, eb.start_pose(n).x, 1e-9);
        EXPECT_NEAR(ea.start_pose(n).z, eb.start_pose(n).z, 1e-9);
        EXPECT_NEAR(ea.start_pose(n).yaw, eb.start_pose(n).yaw, 1e-12);
    }
    EXPECT_GT(std::hypot(eb.start_pose(st.node_count() - 1).x, eb.start_pose(st.node_count() - 1).z), 1.0);
}

// Graph files keep the ground joint (JSON and binary); a graph whose ground joint is the root is
// written as before (no field), and a C3D label in Latin-1 is written to JSON as U+FFFD.
TEST(OtherTools, GraphFilesKeepTheGroundJointAndSurviveLatin1) {
    const MotionGraph g = build_motion_graph({load("static_root.bvh")}, GraphParams{});
    const int hips = g.clips[0].skeleton.find("Hips");
    EXPECT_EQ(graph_from_json(graph_to_json(g), "g.json").clips[0].skeleton.ground_joint, hips);
    EXPECT_EQ(graph_from_binary(graph_to_binary(g), "g.bin").clips[0].skeleton.ground_joint, hips);
    const MotionGraph six = build_motion_graph({load("six_channels.bvh")}, GraphParams{});
    EXPECT_EQ(graph_to_json(six).find("ground_joint"), std::string::npos);
    const MotionGraph latin = build_motion_graph({markers_to_motion(load_c3d(fixture("latin1_label.c3d")))}, GraphParams{});
    std::string json;
    ASSERT_NO_THROW(json = graph_to_json(latin));
    EXPECT_NE(json.find("M\xef\xbf\xbdller:C7"), std::string::npos);  // U+FFFD for the byte 0xFC
    EXPECT_EQ(graph_from_json(json, "l.json").clips[0].skeleton.find("M\xef\xbf\xbdller:C7"), latin.clips[0].skeleton.find("M\xfcller:C7"));
    EXPECT_EQ(graph_from_binary(graph_to_binary(latin), "l.bin").clips[0].skeleton.find("M\xfcller:C7"), latin.clips[0].skeleton.find("M\xfcller:C7"));
}
