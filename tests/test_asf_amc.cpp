// ASF/AMC loader: the real CMU subject-16 walks, a tiny hand-written skeleton whose forward
// kinematics is computed by hand below, and a malformed corpus.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cmath>
#include <filesystem>
#include <map>

#include "mograph/asf_amc.hpp"
#include "mograph/error.hpp"
#include "mograph/kinematics.hpp"
#include "mograph/limits.hpp"
#include "number_tokens.hpp"
#include "test_support.hpp"

using namespace mograph;
using mograph::test::mocap;
using mograph::test::test_data;

namespace {

const double kInch = 0.0254;

void expect_point(const Vec3& got, const Vec3& want, const char* what, double tol = 1e-9) {
    EXPECT_NEAR((got - want).norm(), 0.0, tol) << what << ": got (" << got.transpose() << ") want ("
                                               << want.transpose() << ")";
}

// Runs f, which must throw a ParseError naming `file` with a line > 0 (and no other exception).
template <class F>
ParseError expect_parse_error(F f, const std::string& file) {
    try {
        f();
    } catch (const ParseError& e) {
        EXPECT_GT(e.line, 0) << e.what();
        EXPECT_NE(std::string(e.what()).find(file + ":" + std::to_string(e.line) + ":"), std::string::npos)
            << e.what();
        return e;
    } catch (const std::exception& e) {
        ADD_FAILURE() << file << ": expected ParseError, got another exception: " << e.what();
        return ParseError(file, 0, "wrong exception");
    }
    ADD_FAILURE() << file << ": expected ParseError, but it parsed";
    return ParseError(file, 0, "no exception");
}

std::string tiny_asf() { return mograph::test::read_file(test_data("asf_amc/tiny.asf")); }
std::string tiny_amc() { return mograph::test::read_file(test_data("asf_amc/tiny.amc")); }

// Cut points inside the frame that occupies [start, end) of an AMC text (start = its number's
// line): after the number, at each later line start (the bones from there on are missing), and
// right after each bone name (the bone has no values). Every such cut must fail.
std::vector<size_t> frame_cuts(const std::string& amc, size_t start, size_t end) {
    std::vector<size_t> cuts;
    size_t ls = amc.find('\n', start) + 1;
    cuts.push_back(ls - 2);  // just after the number (before its CR)
    for (; ls < end && ls < amc.size(); ls = amc.find('\n', ls) + 1) {
        cuts.push_back(ls);
        size_t sp = amc.find_first_of(" \t", ls);
        if (sp < amc.find('\n', ls)) cuts.push_back(sp);
        if (amc.find('\n', ls) == std::string::npos) break;
    }
    return cuts;
}

std::string replace(std::string s, const std::string& a, const std::string& b) {
    size_t p = s.find(a);
    EXPECT_NE(p, std::string::npos) << a;
    if (p != std::string::npos) s.replace(p, a.size(), b);
    return s;
}

}  // namespace

// ---- the hand-written skeleton ---------------------------------------------------------------

TEST(AsfAmc, TinyAsfParses) {
    AsfSkeleton s = parse_asf(tiny_asf(), "tiny.asf");
    EXPECT_EQ(s.name, "tiny.asf");
    EXPECT_EQ(s.length_unit, 1.0);
    EXPECT_TRUE(s.degrees);
    EXPECT_EQ(s.root_order, (std::vector<std::string>{"TX", "TY", "TZ", "RX", "RY", "RZ"}));
    ASSERT_EQ(s.bones.size(), 4u);
    // Depth-first from the root in :hierarchy order: up, arm, hand, leg.
    EXPECT_EQ(s.bones[0].name, "up");
    EXPECT_EQ(s.bones[1].name, "arm");
    EXPECT_EQ(s.bones[2].name, "hand");
    EXPECT_EQ(s.bones[3].name, "leg");
    EXPECT_EQ(s.bones[0].parent, -1);
    EXPECT_EQ(s.bones[1].parent, 0);
    EXPECT_EQ(s.bones[2].parent, 1);
    EXPECT_EQ(s.bones[3].parent, -1);
    EXPECT_EQ(s.bones[2].dof, (std::vector<std::string>{"rx", "rz"}));
    EXPECT_TRUE(s.bones[0].dof.empty());
    expect_point(s.bones[1].axis_deg, Vec3(0, 0, 90), "arm axis");
    EXPECT_EQ(s.bones[3].id, 4);
}

// Rotations used below (right-handed, angles in degrees):
//   Rx(90): (x,y,z) -> (x,-z,y)    Ry(90): (x,y,z) -> (z,y,-x)    Rz(90): (x,y,z) -> (-y,x,z)
//   Ry(-90): (x,y,z) -> (-z,y,x)
// Joints: 0 root, 1 up (at the root), 2 arm (end of up), 3 hand (end of arm), 4 hand_end,
//         5 leg (at the root), 6 leg_end.
TEST(AsfAmc, TinyForwardKinematicsByHand) {
    AmcOptions o;
    o.unit_scale = 1.0;  // 1 unit = 1 m
    AsfSkeleton s = parse_asf(tiny_asf(), "tiny.asf");
    Motion m = parse_amc(tiny_amc(), s, "dir/tiny.amc", o);
    EXPECT_EQ(m.name, "tiny.amc");
    EXPECT_EQ(m.format, "asf/amc");
    EXPECT_EQ(m.fps, 120.0);
    ASSERT_EQ(m.frames(), 3);
    ASSERT_EQ(m.joints(), 7);
    const char* names[7] = {"root", "up", "arm", "hand", "hand_end", "leg", "leg_end"};
    for (int j = 0; j < 7; ++j) EXPECT_EQ(m.skeleton.joints[j].name, names[j]);
    EXPECT_TRUE(m.skeleton.joints[4].end_site);
    EXPECT_TRUE(m.skeleton.joints[6].end_site);
    EXPECT_FALSE(m.skeleton.joints[3].end_site);
    // Offsets: a bone's joint sits at its parent's end.
    expect_point(m.skeleton.joints[2].offset, Vec3(0, 2, 0), "arm offset = up dir * length");
    expect_point(m.skeleton.joints[4].offset, Vec3(0, 0, 1), "hand_end offset");

    // Frame 1: root at rest; arm rx 90; hand rx 90 rz 90; leg rz 90.
    //  arm: C = Rz(90), M = Rx(90), L = C M C^-1 = a 90 deg turn about C x = +y, i.e. Ry(90).
    //       hand joint = arm joint + Ry(90) (1,0,0) = (0,2,0) + (0,0,-1).
    //  hand: M = Rz(90) Rx(90) (rx listed first, applied first): (0,0,1) -Rx-> (0,-1,0) -Rz-> (1,0,0);
    //       then the arm's Ry(90): (0,0,-1). hand_end = (0,2,-1) + (0,0,-1).
    //  leg: C = Ry(90) Rx(90) (XYZ: x first); C z = Ry(90)(0,-1,0) = (0,-1,0), so L = a 90 deg turn
    //       about -y = Ry(-90); leg_end = Ry(-90) (1,0,0) = (0,0,1).
    auto p = forward_kinematics(m, 0);
    expect_point(p[0], Vec3(0, 0, 0), "f1 root");
    expect_point(p[1], Vec3(0, 0, 0), "f1 up");
    expect_point(p[2], Vec3(0, 2, 0), "f1 arm");
    expect_point(p[3], Vec3(0, 2, -1), "f1 hand");
    expect_point(p[4], Vec3(0, 2, -2), "f1 hand_end");
    expect_point(p[5], Vec3(0, 0, 0), "f1 leg");
    expect_point(p[6], Vec3(0, 0, 1), "f1 leg_end");

    // Frame 2: root at (1,2,3) turned Ry(90); bones at rest.
    p = forward_kinematics(m, 1);
    expect_point(p[0], Vec3(1, 2, 3), "f2 root");
    expect_point(p[2], Vec3(1, 4, 3), "f2 arm");      // + Ry(90)(0,2,0)
    expect_point(p[3], Vec3(1, 4, 2), "f2 hand");     // + Ry(90)(1,0,0) = (0,0,-1)
    expect_point(p[4], Vec3(2, 4, 2), "f2 hand_end"); // + Ry(90)(0,0,1) = (1,0,0)
    expect_point(p[6], Vec3(1, 2, 2), "f2 leg_end");  // + Ry(90)(1,0,0)

    // Frame 3: root rx 90 ry 90 (order RX RY RZ): R = Ry(90) Rx(90).
    //  up (0,2,0) -Rx-> (0,0,2) -Ry-> (2,0,0);  x -> x -> (0,0,-1);  z -> (0,-1,0) -> (0,-1,0).
    p = forward_kinematics(m, 2);
    expect_point(p[2], Vec3(2, 0, 0), "f3 arm");
    expect_point(p[3], Vec3(2, 0, -1), "f3 hand");
    expect_point(p[4], Vec3(2, -1, -1), "f3 hand_end");
    expect_point(p[6], Vec3(0, 0, -1), "f3 leg_end");
}

TEST(AsfAmc, RadiansGiveTheSameMotion) {
    AmcOptions o;
    o.unit_scale = 1.0;
    std::string asf = replace(tiny_asf(), "angle deg", "angle rad");
    asf = replace(asf, "axis 0 0 90 XYZ", "axis 0 0 1.5707963267948966 XYZ");
    asf = replace(asf, "axis 90 90 0 XYZ", "axis 1.5707963267948966 1.5707963267948966 0 XYZ");
    const std::string h = "1.5707963267948966";
    std::string amc = replace(tiny_amc(), ":DEGREES", ":RADIANS");
    amc = replace(amc, "arm 90", "arm " + h);
    amc = replace(amc, "hand 90 90", "hand " + h + " " + h);
    amc = replace(amc, "leg 90", "leg " + h);
    amc = replace(amc, "root 1 2 3 0 90 0", "root 1 2 3 0 " + h + " 0");
    amc = replace(amc, "root 0 0 0 90 90 0", "root 0 0 0 " + h + " " + h + " 0");
    AsfSkeleton s = parse_asf(asf, "tiny_rad.asf");
    EXPECT_FALSE(s.degrees);
    expect_point(s.bones[1].axis_deg, Vec3(0, 0, 90), "axis stored in degrees", 1e-12);
    Motion r = parse_amc(amc, s, "tiny_rad.amc", o);
    Motion d = parse_amc(tiny_amc(), parse_asf(tiny_asf()), "tiny.amc", o);
    ASSERT_EQ(r.frames(), d.frames());
    for (int f = 0; f < r.frames(); ++f) {
        auto a = forward_kinematics(r, f), b = forward_kinematics(d, f);
        for (int j = 0; j < r.joints(); ++j) expect_point(a[j], b[j], "rad vs deg", 1e-12);
    }
    // An AMC saying :DEGREES overrides an ASF in radians (the CMU files carry :DEGREES).
    Motion o2 = parse_amc(tiny_amc(), s, "tiny.amc", o);
    auto p = forward_kinematics(o2, 0);
    expect_point(p[4], Vec3(0, 2, -2), "ASF rad + AMC :DEGREES");
}

TEST(AsfAmc, CmuLengthUnitConvention) {
    // length 0.45: 1 unit = 1/0.45 inch. The arm joint sits 2 units above the root.
    std::string asf = replace(tiny_asf(), "length 1.0", "length 0.45");
    Motion m = parse_amc(tiny_amc(), parse_asf(asf), "tiny.amc");
    EXPECT_EQ(m.unit, "inch/0.45");
    EXPECT_NEAR(m.unit_scale, kInch / 0.45, 1e-15);
    auto p = forward_kinematics(m, 1);
    expect_point(p[0], Vec3(1, 2, 3) / 0.45 * kInch, "root translation in metres");
    expect_point(p[2], Vec3(1, 4, 3) / 0.45 * kInch, "arm in metres");
    // An explicit scale wins.
    AmcOptions o;
    o.unit_scale = 0.5;
    o.fps = 60;
    Motion h = parse_amc(tiny_amc(), parse_asf(asf), "tiny.amc", o);
    EXPECT_EQ(h.fps, 60.0);
    EXPECT_EQ(h.unit, "0.5 m per unit");
    EXPECT_EQ(h.unit_scale, 0.5);
    expect_point(forward_kinematics(h, 1)[2], Vec3(0.5, 2, 1.5), "scale 0.5");
}

TEST(AsfAmc, TranslationAndLengthDofs) {
    // slide: dof tx l. tx moves the bone's start along its C frame x axis (C = Rz(90): +y);
    // l lengthens it along its direction (1,0,0). Both in units; scale 1.
    std::string asf = replace(tiny_asf(), "    dof rz\n  end", "    dof rz\n  end\n  begin\n     name slide\n"
                                                               "     direction 1 0 0\n     length 1\n"
                                                               "     axis 0 0 90 XYZ\n     dof tx l\n  end");
    asf = replace(asf, "    arm hand\n", "    arm hand\n    leg slide\n");
    const std::string amc = ":DEGREES\n1\nroot 0 0 0 0 0 0\narm 0\nhand 0 0\nleg 0\nslide 0.5 2\n"
                            "2\nroot 0 0 0 0 90 0\narm 0\nhand 0 0\nleg 0\nslide 0 0\n";
    AmcOptions o;
    o.unit_scale = 1.0;
    Motion m = parse_amc(amc, parse_asf(asf), "slide.amc", o);
    ASSERT_EQ(m.joints(), 8);  // leg is no longer a leaf: no leg_end
    const int slide = m.skeleton.find("slide"), end = m.skeleton.find("slide_end");
    ASSERT_GT(slide, 0);
    ASSERT_GT(end, slide);
    // Frame 1 (leg at rest): slide starts at leg's end (1,0,0) + tx 0.5 along +y, and ends
    // 1 + 2 units along +x from there.
    auto p = forward_kinematics(m, 0);
    expect_point(p[slide], Vec3(1, 0.5, 0), "slide start");
    expect_point(p[end], Vec3(4, 0.5, 0), "slide end");
    p = forward_kinematics(m, 1);
    expect_point(p[end] - p[slide], Vec3(0, 0, -1), "frame 2: rest length, turned by the root's Ry(90)");
}

// ---- malformed input -------------------------------------------------------------------------

TEST(AsfAmc, MalformedCorpus) {
    // Each file with the line the error must name.
    const std::map<std::string, long> expected = {
        {"unknown_hierarchy_bone.asf", 56}, {"cycle.asf", 56},        {"two_parents.asf", 57},
        {"no_direction.asf", 42},           {"no_length.asf", 23},    {"nan_length.asf", 22},
        {"inf_direction.asf", 28},          {"bad_number.asf", 37},   {"bad_dof.asf", 40},
        {"bad_angle_unit.asf", 8},          {"truncated.asf", 36},    {"not_connected.asf", 34},
        {"missing_end.asf", 51},            {"bad_axis_order.asf", 30},
        {"unknown_bone.amc", 7},            {"wrong_count.amc", 7},   {"missing_frame_number.amc", 4},
        {"non_number.amc", 6},              {"nan.amc", 7},           {"inf.amc", 8},
        {"out_of_order.amc", 15},           {"missing_bone.amc", 9},  {"duplicate_bone.amc", 7},
        {"frame_number_extra.amc", 9},      {"truncated.amc", 18},    {"no_frames.amc", 2},
        {"keyword_after_frames.amc", 16},   {"root_values.amc", 13},
    };
    const AsfSkeleton tiny = parse_asf(tiny_asf(), "tiny.asf");
    int seen = 0;
    for (const auto& entry : std::filesystem::directory_iterator(test_data("malformed/asf_amc"))) {
        const std::string path = entry.path().string(), file = entry.path().filename().string();
        const std::string text = mograph::test::read_file(path);
        ParseError e = expect_parse_error(
            [&] {
                if (entry.path().extension() == ".asf") parse_asf(text, path);
                else parse_amc(text, tiny, path, {});
            },
            path);
        auto it = expected.find(file);
        if (it == expected.end()) {
            ADD_FAILURE() << "no expected line for " << file;
        } else {
            EXPECT_EQ(e.line, it->second) << e.what();
            ++seen;
        }
        std::printf("  %s\n", e.what() + path.size() - file.size());
    }
    EXPECT_EQ(seen, int(expected.size()));
    EXPECT_GE(seen, 10);
}

TEST(AsfAmc, MalformedFilesThroughTheLoader) {
    // load_asf_amc names the file that failed: the ASF or the AMC.
    const std::string asf = test_data("asf_amc/tiny.asf");
    expect_parse_error([&] { load_asf_amc(asf, test_data("malformed/asf_amc/unknown_bone.amc")); },
                       test_data("malformed/asf_amc/unknown_bone.amc"));
    expect_parse_error([&] { load_asf_amc(test_data("malformed/asf_amc/cycle.asf"), test_data("asf_amc/tiny.amc")); },
                       test_data("malformed/asf_amc/cycle.asf"));
    EXPECT_THROW(load_asf_amc(asf, test_data("asf_amc/no_such.amc")), ParseError);
}

TEST(AsfAmc, EveryTruncationOfTheTinyAsfFails) {
    const std::string asf = tiny_asf();
    const size_t end = asf.rfind("end");  // the hierarchy's closing 'end'
    ASSERT_NE(end, std::string::npos);
    for (size_t n = 0; n < end + 3; ++n)
        expect_parse_error([&] { parse_asf(std::string_view(asf).substr(0, n), "cut.asf"); }, "cut.asf");
    EXPECT_NO_THROW(parse_asf(std::string_view(asf).substr(0, end + 3), "cut.asf"));
}

TEST(AsfAmc, TruncationsOfTheTinyAmcFail) {
    const AsfSkeleton s = parse_asf(tiny_asf());
    const std::string amc = tiny_amc();
    const std::vector<size_t> cuts = frame_cuts(amc, amc.find("\r\n3\r\n") + 2, amc.size());
    EXPECT_GE(cuts.size(), 8u);
    for (size_t n : cuts)
        expect_parse_error([&] { parse_amc(std::string_view(amc).substr(0, n), s, "cut.amc"); }, "cut.amc");
    // Every cut, anywhere, is either a clean ParseError or a valid motion: never another exception.
    for (size_t n = 0; n < amc.size(); ++n) {
        try {
            parse_amc(std::string_view(amc).substr(0, n), s, "cut.amc");
        } catch (const ParseError& e) {
            EXPECT_GT(e.line, 0);
        }
    }
}

TEST(AsfAmc, LimitsGiveClearErrors) {
    // More bones than the cap.
    std::string many = ":bonedata\n";
    const int max_bones = Limits{}.max_joints;
    for (int i = 0; i <= max_bones; ++i)
        many += "begin\nname b" + std::to_string(i) + "\ndirection 1 0 0\nlength 1\nend\n";
    ParseError e = expect_parse_error([&] { parse_asf(many, "many.asf"); }, "many.asf");
    EXPECT_NE(e.reason.find("10000"), std::string::npos) << e.what();
    EXPECT_EQ(e.line, 1 + 5L * max_bones + 1);
    // A line longer than 1 MiB.
    std::string longline = ":version 1.10\n:name " + std::string(Limits{}.max_line_bytes + 1, 'x') + "\n";
    e = expect_parse_error([&] { parse_asf(longline, "long.asf"); }, "long.asf");
    EXPECT_EQ(e.line, 2);
    // Bad options are InputError, not a crash.
    AmcOptions bad;
    bad.fps = 0;
    EXPECT_THROW(parse_amc(tiny_amc(), parse_asf(tiny_asf()), "x.amc", bad), InputError);
    bad.fps = 120;
    bad.unit_scale = -1;
    EXPECT_THROW(parse_amc(tiny_amc(), parse_asf(tiny_asf()), "x.amc", bad), InputError);
}

TEST(AsfAmc, OddButValidInput) {
    // Lone CR line endings, tabs, a bone with no dof given an empty line, frames starting at 0.
    std::string amc = ":DEGREES\r0\rroot\t0 0 0 0 0 0\rup\rarm 0\rhand 0 0\rleg 0\r1\rroot 0 0 0 0 0 0\rarm 0\rhand 0 0\rleg 0";
    Motion m = parse_amc(amc, parse_asf(tiny_asf()), "odd.amc");
    EXPECT_EQ(m.frames(), 2);
}

// ---- the real CMU subject-16 files -----------------------------------------------------------

namespace {
struct Trial {
    const char* file;
    int frames;  // SOURCES.md
};
const Trial kTrials[] = {{"16_12.amc", 441}, {"16_13.amc", 444}, {"16_14.amc", 476}, {"16_15.amc", 471},
                         {"16_16.amc", 510}, {"16_17.amc", 518}, {"16_18.amc", 520}, {"16_24.amc", 297},
                         {"16_26.amc", 269}, {"16_29.amc", 282}};
}  // namespace

TEST(AsfAmc, Cmu16Skeleton) {
    MOGRAPH_REQUIRE_MOCAP("cmu/asf_amc/16.asf");
    AsfSkeleton s = parse_asf(mograph::test::read_file(mocap("cmu/asf_amc/16.asf")), "16.asf");
    EXPECT_EQ(s.length_unit, 0.45);
    EXPECT_TRUE(s.degrees);
    ASSERT_EQ(s.bones.size(), 30u);
    int with_dof = 0;
    for (size_t b = 0; b < s.bones.size(); ++b) {
        with_dof += !s.bones[b].dof.empty();
        EXPECT_LT(s.bones[b].parent, int(b)) << "parents first";
    }
    EXPECT_EQ(with_dof, 28);  // SOURCES.md: 28 of the 30 bones have dof
    const AsfBone& lfemur = *std::find_if(s.bones.begin(), s.bones.end(), [](const AsfBone& b) { return b.name == "lfemur"; });
    expect_point(lfemur.axis_deg, Vec3(0, 0, 20), "lfemur axis");
    EXPECT_EQ(lfemur.dof, (std::vector<std::string>{"rx", "ry", "rz"}));
    EXPECT_NEAR(lfemur.length, 7.03469, 1e-12);
    EXPECT_EQ(s.bones[size_t(lfemur.parent)].name, "lhipjoint");
}

TEST(AsfAmc, Cmu16AllWalksLoadAndArePhysical) {
    MOGRAPH_REQUIRE_MOCAP("cmu/asf_amc/16.asf");
    const std::string dir = mocap("cmu/asf_amc/");
    const AsfSkeleton asf = parse_asf(mograph::test::read_file(dir + "16.asf"), dir + "16.asf");
    const double scale = kInch / 0.45;
    for (const Trial& t : kTrials) {
        SCOPED_TRACE(t.file);
        MOGRAPH_REQUIRE_MOCAP(std::string("cmu/asf_amc/") + t.file);
        Motion m = load_asf_amc(dir + "16.asf", dir + t.file);
        EXPECT_EQ(m.frames(), t.frames);
        EXPECT_EQ(m.fps, 120.0);
        EXPECT_EQ(m.unit, "inch/0.45");
        // root + 30 bones + 7 end sites (ltoes, rtoes, head, lfingers, lthumb, rfingers, rthumb).
        int ends = 0;
        for (const Joint& j : m.skeleton.joints) ends += j.end_site;
        EXPECT_EQ(ends, 7);
        EXPECT_EQ(m.joints(), 38);

        // Expected length of each joint's bone from the ASF: a bone joint's parent segment is
        // its parent bone; an end site's is its own bone.
        std::vector<double> want(size_t(m.joints()), 0.0);
        for (int j = 1; j < m.joints(); ++j) {
            std::string n = m.skeleton.joints[j].name;
            bool end = m.skeleton.joints[j].end_site;
            if (end) n = n.substr(0, n.size() - 4);
            auto it = std::find_if(asf.bones.begin(), asf.bones.end(), [&](const AsfBone& b) { return b.name == n; });
            ASSERT_NE(it, asf.bones.end()) << n;
            if (end) want[j] = it->length * scale;
            else if (it->parent >= 0) want[j] = asf.bones[size_t(it->parent)].length * scale;
        }
        double worst = 0;
        for (int f = 0; f < m.frames(); f += 1) {
            auto len = bone_lengths(m, f);  // joints 1..J-1
            for (int j = 1; j < m.joints(); ++j) {
                double err = std::abs(len[size_t(j - 1)] - want[j]);  // len[0] is joint 1
                worst = std::max(worst, want[j] > 0 ? err / want[j] : err);
            }
        }
        EXPECT_LT(worst, 1e-9) << "bone length (relative) vs the ASF length x scale, over all frames";

        // Floor = the lowest joint over the whole clip. The lowest foot point (foot, toes, toe
        // tip on either side) is within 10 cm of it in at least 90% of frames.
        const char* foot_names[] = {"lfoot", "ltoes", "ltoes_end", "rfoot", "rtoes", "rtoes_end"};
        std::vector<int> feet;
        for (const char* n : foot_names) feet.push_back(m.skeleton.find(n));
        for (int j : feet) ASSERT_GE(j, 0);
        const int head = m.skeleton.find("head_end");
        ASSERT_GE(head, 0);
        double floor = 1e9;
        std::vector<std::vector<Vec3>> pos(size_t(m.frames()));
        for (int f = 0; f < m.frames(); ++f) {
            pos[f] = forward_kinematics(m, f);
            for (const Vec3& p : pos[f]) floor = std::min(floor, p.y());
        }
        int grounded = 0;
        for (int f = 0; f < m.frames(); ++f) {
            double low = 1e9, high = -1e9;
            for (int j : feet) {
                low = std::min(low, pos[f][j].y());
                high = std::max(high, pos[f][j].y());
            }
            grounded += (low - floor < 0.10);
            EXPECT_GT(pos[f][head].y(), high + 1.0) << "head above the feet (Y up), frame " << f;
        }
        EXPECT_GE(grounded, int(0.9 * m.frames()));
        EXPECT_LT(std::abs(floor), 0.05) << "CMU floor is y = 0";
        double height = standing_height(m), dist = distance_travelled(m);
        EXPECT_GT(height, 1.4);
        EXPECT_LT(height, 2.0);
        EXPECT_GT(dist, 1.0);
        std::printf("  %s: %d frames, height %.3f m, travelled %.2f m, foot near floor in %d%% of frames, "
                    "bone length error %.1e, floor y %.3f m\n",
                    t.file, m.frames(), height, dist, 100 * grounded / m.frames(), worst, floor);
    }
}

TEST(AsfAmc, Cmu16FirstFrameRootByHand) {
    MOGRAPH_REQUIRE_MOCAP("cmu/asf_amc/16_15.amc");
    const std::string dir = mocap("cmu/asf_amc/");
    Motion m = load_asf_amc(dir + "16.asf", dir + "16_15.amc");
    // 16_15.amc frame 1: "root 1.22935 17.2598 -26.9208 0.489518 -4.81374 -3.87663"
    expect_point(m.root_position[0], Vec3(1.22935, 17.2598, -26.9208) / 0.45 * kInch, "root position", 1e-12);
    const double d = M_PI / 180;
    Quat q = Eigen::AngleAxisd(-3.87663 * d, Vec3::UnitZ()) * Eigen::AngleAxisd(-4.81374 * d, Vec3::UnitY()) *
             Eigen::AngleAxisd(0.489518 * d, Vec3::UnitX());
    EXPECT_NEAR(m.rot(0, 0).angularDistance(q), 0.0, 1e-12);
}

TEST(AsfAmc, Cmu16TruncatedAsfAlwaysFails) {
    MOGRAPH_REQUIRE_MOCAP("cmu/asf_amc/16.asf");
    const std::string asf = mograph::test::read_file(mocap("cmu/asf_amc/16.asf"));
    const size_t end = asf.rfind("end");
    ASSERT_NE(end, std::string::npos);
    for (size_t n = 0; n < end + 3; n += 7)
        expect_parse_error([&] { parse_asf(std::string_view(asf).substr(0, n), "16cut.asf"); }, "16cut.asf");
}

TEST(AsfAmc, Cmu16TruncatedAmcFails) {
    MOGRAPH_REQUIRE_MOCAP("cmu/asf_amc/16_15.amc");
    const std::string dir = mocap("cmu/asf_amc/");
    const AsfSkeleton s = parse_asf(mograph::test::read_file(dir + "16.asf"));
    const std::string amc = mograph::test::read_file(dir + "16_15.amc");
    // Frame 3 starts after "\r\n3\r\n"; cut inside it (29 lines: root + 28 bones).
    const size_t f3 = amc.find("\r\n3\r\n") + 2, f4 = amc.find("\r\n4\r\n") + 2;
    ASSERT_LT(f3, f4);
    int cuts = 0;
    for (size_t n : frame_cuts(amc, f3, f4 - 1)) {
        expect_parse_error([&] { parse_amc(std::string_view(amc).substr(0, n), s, "16cut.amc"); }, "16cut.amc");
        ++cuts;
    }
    EXPECT_EQ(cuts, 1 + 2 * 29);
}

// Turns: the change of heading from the root's rotation (the loader's rotation convention) agrees
// with the change of the direction of travel (raw root translations), and has the sign the CMU
// index gives: a left turn is a positive turn about +Y.
TEST(AsfAmc, Cmu16TurnsAgreeWithTravel) {
    MOGRAPH_REQUIRE_MOCAP("cmu/asf_amc/16.asf");
    const std::string dir = mocap("cmu/asf_amc/");
    struct Turn {
        const char* file;
        double lo, hi;  // expected heading change, degrees
    };
    const Turn turns[] = {{"16_17.amc", 60, 120}, {"16_18.amc", 60, 120}, {"16_29.amc", -120, -60},
                          {"16_12.amc", 5, 60},   {"16_13.amc", -60, -5}, {"16_15.amc", -15, 15}};
    for (const Turn& t : turns) {
        SCOPED_TRACE(t.file);
        MOGRAPH_REQUIRE_MOCAP(std::string("cmu/asf_amc/") + t.file);
        Motion m = load_asf_amc(dir + "16.asf", dir + t.file);
        auto head = root_heading(m);
        auto wrap = [](double a) { return std::remainder(a, 2 * M_PI); };
        double turn_rot = 0;
        for (int f = 1; f < m.frames(); ++f) turn_rot += wrap(head[f] - head[f - 1]);
        const int w = 60;  // half a second
        Vec3 a = m.root_position[w] - m.root_position[0];
        Vec3 b = m.root_position[m.frames() - 1] - m.root_position[m.frames() - 1 - w];
        double turn_travel = wrap(std::atan2(b.x(), b.z()) - std::atan2(a.x(), a.z()));
        double deg = 180 / M_PI;
        std::printf("  %s: heading change %.1f deg (root rotation), %.1f deg (travel)\n", t.file,
                    turn_rot * deg, turn_travel * deg);
        EXPECT_GT(turn_rot * deg, t.lo);
        EXPECT_LT(turn_rot * deg, t.hi);
        EXPECT_NEAR(turn_rot * deg, turn_travel * deg, 30);
    }
}

// ---- the number grammar (text_scan.hpp), a byte order mark -----------------------------------

namespace {
// The tiny skeleton with its root position's x (line 15) replaced by `x`.
std::string tiny_asf_with_root_x(const std::string& x) { return replace(tiny_asf(), "position 0 0 0", "position " + x + " 0 0"); }
// The tiny motion with frame 1's root TX (line 5) replaced by `x`.
std::string tiny_amc_with_root_x(const std::string& x) { return replace(tiny_amc(), "root 0 0 0 0 0 0", "root " + x + " 0 0 0 0 0"); }
std::vector<std::string> all_accepted() {
    std::vector<std::string> ok = test::accepted_numbers();
    for (const std::string& t : test::signed_numbers()) ok.push_back(t);
    return ok;
}
}  // namespace

TEST(AsfAmc, NumberGrammar) {
    const AsfSkeleton s = parse_asf(tiny_asf(), "tiny.asf");
    AmcOptions metres;
    metres.unit_scale = 1;
    LimitsOverride o;  // the grammar's values, not coordinates: 1e29 m roots are absurd but well formed here
    limits().max_coordinate_m = HUGE_VAL;
    for (const std::string& t : all_accepted()) {
        SCOPED_TRACE(t);
        EXPECT_EQ(parse_asf(tiny_asf_with_root_x(t), "tiny.asf").root_position.x(), test::strtod_value(t));
        EXPECT_EQ(parse_amc(tiny_amc_with_root_x(t), s, "tiny.amc", metres).root_position[0].x(), test::strtod_value(t));
    }
    // Hexadecimal ("0x10") was read by strtod before text_scan.hpp; now it is not a number either.
    const std::pair<std::vector<std::string>, std::string> refused[] = {
        {test::not_numbers(), "expected a number"}, {test::non_finite_numbers(), "expected a finite number"}};
    for (const auto& [tokens, expected] : refused)
        for (const std::string& t : tokens) {
            SCOPED_TRACE(t);
            ParseError e = expect_parse_error([&] { parse_asf(tiny_asf_with_root_x(t), "tiny.asf"); }, "tiny.asf");
            EXPECT_EQ(std::string(e.what()), "tiny.asf:15: root position: " + expected + ", got '" + t + "'");
            e = expect_parse_error([&] { parse_amc(tiny_amc_with_root_x(t), s, "tiny.amc"); }, "tiny.amc");
            EXPECT_EQ(std::string(e.what()), "tiny.amc:5: bone 'root': " + expected + ", got '" + t + "'");
        }
    // Limits may be infinite (tiny.asf has "(-inf inf)"), never NaN.
    EXPECT_NO_THROW(parse_asf(replace(tiny_asf(), "(-180.0 180.0)", "(-Infinity 1e999)"), "tiny.asf"));
    ParseError e = expect_parse_error([&] { parse_asf(replace(tiny_asf(), "(-180.0 180.0)", "(nan 1)"), "tiny.asf"); }, "tiny.asf");
    EXPECT_EQ(std::string(e.what()), "tiny.asf:32: a limit: expected a finite number, got 'nan'");
}

// A UTF-8 byte order mark at the start is skipped, as BVH always did (before text_scan.hpp an
// ASF or AMC file with one was refused at line 1).
TEST(AsfAmc, ByteOrderMarkIsSkipped) {
    const AsfSkeleton plain = parse_asf(tiny_asf(), "tiny.asf");
    const AsfSkeleton bom = parse_asf("\xEF\xBB\xBF" + tiny_asf(), "tiny.asf");
    ASSERT_EQ(bom.bones.size(), plain.bones.size());
    for (size_t b = 0; b < bom.bones.size(); ++b) EXPECT_EQ(bom.bones[b].name, plain.bones[b].name);
    const Motion a = parse_amc(tiny_amc(), plain, "tiny.amc"), b = parse_amc("\xEF\xBB\xBF" + tiny_amc(), plain, "tiny.amc");
    ASSERT_EQ(a.frames(), b.frames());
    EXPECT_EQ(a.root_position, b.root_position);
    for (size_t i = 0; i < a.rotation.size(); ++i) EXPECT_EQ(a.rotation[i].coeffs(), b.rotation[i].coeffs());
}
