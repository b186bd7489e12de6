// BVH loader and writer: real CMU files (counts from SOURCES.md, physical sanity), rotation order
// against hand-computed forward kinematics, write -> read round trips, line-ending variants, and
// a malformed corpus that must give ParseError naming the file and a line.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <regex>

#include "mograph/bvh.hpp"
#include "mograph/error.hpp"
#include "mograph/kinematics.hpp"
#include "mograph/limits.hpp"
#include "number_tokens.hpp"
#include "test_support.hpp"

using namespace mograph;
namespace fs = std::filesystem;

namespace {

const double kPi = 3.14159265358979323846;
double rad(double deg) { return deg * kPi / 180.0; }

// Rotation matrices written out, independent of kinematics.cpp.
Eigen::Matrix3d Rx(double deg) {
    double c = std::cos(rad(deg)), s = std::sin(rad(deg));
    Eigen::Matrix3d m;
    m << 1, 0, 0,
         0, c, -s,
         0, s, c;
    return m;
}
Eigen::Matrix3d Ry(double deg) {
    double c = std::cos(rad(deg)), s = std::sin(rad(deg));
    Eigen::Matrix3d m;
    m << c, 0, s,
         0, 1, 0,
         -s, 0, c;
    return m;
}
Eigen::Matrix3d Rz(double deg) {
    double c = std::cos(rad(deg)), s = std::sin(rad(deg));
    Eigen::Matrix3d m;
    m << c, -s, 0,
         s, c, 0,
         0, 0, 1;
    return m;
}

void expect_near(const Vec3& got, const Vec3& want, double tol, const std::string& what) {
    EXPECT_LT((got - want).norm(), tol) << what << ": got " << got.transpose() << ", want " << want.transpose();
}

// FK positions of two motions agree in every frame (joint by joint, same order).
void expect_same_fk(const Motion& a, const Motion& b, double tol) {
    ASSERT_EQ(a.frames(), b.frames());
    ASSERT_EQ(a.joints(), b.joints());
    double worst = 0;
    for (int f = 0; f < a.frames(); ++f) {
        auto pa = forward_kinematics(a, f), pb = forward_kinematics(b, f);
        for (int j = 0; j < a.joints(); ++j) worst = std::max(worst, (pa[j] - pb[j]).norm());
    }
    EXPECT_LT(worst, tol) << "largest FK position difference (m)";
}

Motion load_orders(BvhOptions opt = {}) {
    opt.unit_scale = 1.0;  // the hand-made skeleton is in "metres" so the numbers stay readable
    return load_bvh(test::test_data("bvh/orders.bvh"), opt);
}

const char* kCmuFiles[] = {"07_01", "07_04", "08_02", "08_05", "09_01", "09_06"};
const std::map<std::string, int> kCmuFrames = {{"07_01", 317}, {"07_04", 450}, {"08_02", 310},
                                               {"08_05", 299}, {"09_01", 149}, {"09_06", 142}};

}  // namespace

// ---- rotation order, by hand ------------------------------------------------------------------

// orders.bvh: root (positions X Z Y, rotations ZYX), joint "zxy" (ZXY), joint "yxz" (YXZ),
// joint "slider" with 6 channels "Yposition Zrotation Zposition Yrotation Xposition Xrotation"
// (translation (Xp, Yp, Zp), rotation order ZYX), then an End Site.
TEST(BvhOrders, RestPoseIsTheOffsets) {
    Motion m = load_orders();
    ASSERT_EQ(m.joints(), 5);
    ASSERT_EQ(m.frames(), 4);
    EXPECT_TRUE(m.skeleton.joints[4].end_site);
    EXPECT_EQ(m.skeleton.joints[4].name, "slider_end");
    auto p = forward_kinematics(m, 0);
    expect_near(p[0], {1, 2, 3}, 1e-12, "root");
    expect_near(p[1], {1, 12, 3}, 1e-12, "zxy");
    expect_near(p[2], {1, 12, 13}, 1e-12, "yxz");
    expect_near(p[3], {11, 12, 13}, 1e-12, "slider");
    expect_near(p[4], {11, 17, 13}, 1e-12, "end site");
}

// Frame 2: only "zxy" turns, Zrotation 90 then Xrotation 90. Intrinsic ZXY means
// R = Rz(90) Rx(90), which maps (x, y, z) -> (z, x, y). yxz's offset (0,0,10) -> (10,0,0).
TEST(BvhOrders, ZxyQuarterTurnsByHand) {
    Motion m = load_orders();
    auto p = forward_kinematics(m, 2);
    expect_near(p[1], {1, 12, 3}, 1e-9, "zxy");
    expect_near(p[2], {11, 12, 3}, 1e-9, "yxz");      // + (10, 0, 0)
    expect_near(p[3], {11, 22, 3}, 1e-9, "slider");   // (10,0,0) -> (0,10,0)
    expect_near(p[4], {11, 22, 8}, 1e-9, "end site"); // (0,5,0) -> (0,0,5)
}

// Frame 3: only "yxz" turns, Yrotation 90 then Xrotation 90: R = Ry(90) Rx(90).
// (10,0,0): Rx leaves it, Ry(90) sends it to (0,0,-10). (0,5,0): Rx -> (0,0,5), Ry -> (5,0,0).
TEST(BvhOrders, YxzQuarterTurnsByHand) {
    Motion m = load_orders();
    auto p = forward_kinematics(m, 3);
    expect_near(p[2], {1, 12, 13}, 1e-9, "yxz");
    expect_near(p[3], {1, 12, 3}, 1e-9, "slider");
    expect_near(p[4], {6, 12, 3}, 1e-9, "end site");
}

// Frame 1: every channel set; positions computed with explicit matrix products.
TEST(BvhOrders, GeneralFrameMatchesMatrixProducts) {
    Motion m = load_orders();
    // Root: Xposition 0.5, Zposition 2, Yposition -1; Zrotation 30, Yrotation 60, Xrotation 45.
    Eigen::Matrix3d R0 = Rz(30) * Ry(60) * Rx(45);
    Vec3 p0 = Vec3(1, 2, 3) + Vec3(0.5, -1, 2);
    // zxy: Z 20, X -35, Y 50.
    Eigen::Matrix3d Ra = Rz(20) * Rx(-35) * Ry(50);
    Vec3 pa = p0 + R0 * Vec3(0, 10, 0);
    // yxz: Y 70, X 15, Z -25.
    Eigen::Matrix3d Rb = Ry(70) * Rx(15) * Rz(-25);
    Vec3 pb = pa + R0 * Ra * Vec3(0, 0, 10);
    // slider: Yposition 1.5, Zrotation 10, Zposition -2, Yrotation 40, Xposition 0.5, Xrotation -60.
    Eigen::Matrix3d Rc = Rz(10) * Ry(40) * Rx(-60);
    Vec3 pc = pb + R0 * Ra * Rb * (Vec3(10, 0, 0) + Vec3(0.5, 1.5, -2));
    Vec3 pe = pc + R0 * Ra * Rb * Rc * Vec3(0, 5, 0);

    auto p = forward_kinematics(m, 1);
    expect_near(p[0], p0, 1e-9, "root");
    expect_near(p[1], pa, 1e-9, "zxy");
    expect_near(p[2], pb, 1e-9, "yxz");
    expect_near(p[3], pc, 1e-9, "slider");
    expect_near(p[4], pe, 1e-9, "end site");
    // The slider's position channels are stored as translation, not folded into the offset.
    ASSERT_FALSE(m.translation.empty());
    expect_near(m.translation[1 * 5 + 3], {0.5, 1.5, -2}, 1e-12, "slider translation");
    expect_near(m.skeleton.joints[3].offset, {10, 0, 0}, 1e-12, "slider offset");
    EXPECT_NEAR(m.fps, 1 / 0.0083333, 1e-9);  // 1 / Frame Time, not rounded to 120
}

TEST(BvhOrders, ChannelListsAreKept) {
    Motion m = load_orders();
    using C = Channel;
    EXPECT_EQ(m.skeleton.joints[0].channels,
              (std::vector<C>{C::Xposition, C::Zposition, C::Yposition, C::Zrotation, C::Yrotation, C::Xrotation}));
    EXPECT_EQ(m.skeleton.joints[2].channels, (std::vector<C>{C::Yrotation, C::Xrotation, C::Zrotation}));
    EXPECT_TRUE(m.skeleton.joints[4].channels.empty());
    EXPECT_EQ(m.format, "bvh");
    EXPECT_EQ(m.name, "orders.bvh");
}

TEST(BvhOrders, UnitScaleAppliesToOffsetsAndPositions) {
    BvhOptions opt;
    opt.unit_scale = 0.01;
    Motion m = load_bvh(test::test_data("bvh/orders.bvh"), opt);
    EXPECT_EQ(m.unit, "cm");
    auto p = forward_kinematics(m, 1);
    auto q = forward_kinematics(load_orders(), 1);
    for (int j = 0; j < 5; ++j) expect_near(p[j], q[j] * 0.01, 1e-12, "scaled joint");
}

TEST(BvhOrders, DropTposeDropsFrameZero) {
    BvhOptions opt;
    opt.drop_tpose = true;
    Motion d = load_orders(opt), m = load_orders();
    ASSERT_EQ(d.frames(), 3);
    for (int f = 0; f < 3; ++f) {
        auto a = forward_kinematics(d, f), b = forward_kinematics(m, f + 1);
        for (int j = 0; j < 5; ++j) expect_near(a[j], b[j], 1e-15, "dropped");
    }
}

// ---- Euler decomposition and unit detection ---------------------------------------------------

TEST(BvhEuler, AnglesInvertEulerRotationInAllSixOrders) {
    const int orders[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
    uint64_t s = 12345;
    auto uni = [&]() { s = s * 6364136223846793005ull + 1442695040888963407ull; return double(s >> 11) / 9007199254740992.0; };
    for (auto& o : orders) {
        for (int t = 0; t < 400; ++t) {
            double a[3] = {(uni() * 2 - 1) * kPi, (uni() * 2 - 1) * kPi / 2, (uni() * 2 - 1) * kPi};
            if (t % 50 == 0) a[1] = (t % 100 ? 1 : -1) * kPi / 2;  // gimbal lock
            Quat q = euler_rotation(o, a);
            double b[3];
            euler_angles(q, o, b);
            Quat r = euler_rotation(o, b);
            EXPECT_LT((q.toRotationMatrix() - r.toRotationMatrix()).norm(), 1e-7)
                << "order " << o[0] << o[1] << o[2] << " angles " << a[0] << " " << a[1] << " " << a[2];
        }
    }
}

// A vertical chain `h` file units tall (one joint per unit step) is detected as the right unit.
TEST(BvhUnits, DetectsUnitFromSkeletonHeight) {
    auto chain = [](double h) {
        std::string s = "HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 3 Zrotation Xrotation Yrotation\n"
                        "JOINT b\n{\nOFFSET 0 " + std::to_string(h) + " 0\nCHANNELS 3 Zrotation Xrotation Yrotation\n"
                        "End Site\n{\nOFFSET 0 0 0\n}\n}\n}\nMOTION\nFrames: 1\nFrame Time: 0.1\n0 0 0 0 0 0\n";
        return parse_bvh(s, "chain.bvh");
    };
    struct Case { double h; const char* unit; double scale; };
    for (Case c : {Case{1.75, "m", 1.0}, Case{172, "cm", 0.01}, Case{1800, "mm", 0.001},
                   Case{68, "inch", 0.0254}, Case{30.5, "inch/0.45", 0.0254 / 0.45}}) {
        Motion m = chain(c.h);
        EXPECT_EQ(m.unit, c.unit) << c.h;
        EXPECT_NEAR(m.unit_scale, c.scale, 1e-12) << c.h;
        EXPECT_NEAR(forward_kinematics(m, 0)[1].y(), c.h * c.scale, 1e-9);
    }
}

// ---- line endings and whitespace ----------------------------------------------------------------

TEST(BvhText, LineEndingAndWhitespaceVariantsParseIdentically) {
    const std::string base = test::read_file(test::test_data("bvh/orders.bvh"));
    auto replace_all = [](std::string s, const std::string& a, const std::string& b) {
        for (size_t p = 0; (p = s.find(a, p)) != std::string::npos; p += b.size()) s.replace(p, a.size(), b);
        return s;
    };
    std::map<std::string, std::string> variants;
    variants["crlf"] = replace_all(base, "\n", "\r\n");
    variants["cr"] = replace_all(base, "\n", "\r");
    std::string mixed;
    int k = 0;
    for (char c : base) {
        if (c == '\n') mixed += (k++ % 3 == 0) ? "\r\n" : (k % 3 == 1 ? "\n" : "\r");
        else mixed += c;
    }
    variants["mixed"] = mixed;
    variants["tabs"] = replace_all(replace_all(base, "  ", "\t"), " ", "\t \t");
    variants["blank_lines"] = replace_all(base, "\n", "\n\n \t\n");
    variants["no_final_newline"] = base.substr(0, base.size() - 1);
    variants["bom_and_trailing_spaces"] = "\xEF\xBB\xBF" + replace_all(base, "\n", "   \n");
    variants["lowercase_keywords"] = replace_all(replace_all(base, "OFFSET", "offset"), "Frame Time", "frame time");

    BvhOptions opt;
    opt.unit_scale = 1;
    Motion ref = parse_bvh(base, "orders.bvh", opt);
    for (auto& [name, text] : variants) {
        SCOPED_TRACE(name);
        Motion m = parse_bvh(text, name, opt);
        ASSERT_EQ(m.joints(), ref.joints());
        ASSERT_EQ(m.frames(), ref.frames());
        EXPECT_EQ(m.fps, ref.fps);
        for (int j = 0; j < m.joints(); ++j) {
            EXPECT_EQ(m.skeleton.joints[j].name, ref.skeleton.joints[j].name);
            EXPECT_EQ(m.skeleton.joints[j].offset, ref.skeleton.joints[j].offset);
            EXPECT_EQ(m.skeleton.joints[j].channels, ref.skeleton.joints[j].channels);
        }
        for (size_t i = 0; i < m.rotation.size(); ++i) EXPECT_EQ(m.rotation[i].coeffs(), ref.rotation[i].coeffs());
        EXPECT_EQ(m.root_position, ref.root_position);
        EXPECT_EQ(m.translation, ref.translation);
    }
}

// ---- write -> read --------------------------------------------------------------------------------

TEST(BvhWrite, RoundTripHandMade) {
    Motion m = load_orders();
    std::string text = write_bvh(m);
    BvhOptions opt;
    opt.unit_scale = 1;
    Motion r = parse_bvh(text, "written.bvh", opt);
    expect_same_fk(m, r, 1e-5);
    EXPECT_NEAR(r.fps, m.fps, 1e-6);
    for (int j = 0; j < m.joints(); ++j) {
        EXPECT_EQ(r.skeleton.joints[j].name, m.skeleton.joints[j].name);
        EXPECT_EQ(r.skeleton.joints[j].channels, m.skeleton.joints[j].channels);
        EXPECT_EQ(r.skeleton.joints[j].end_site, m.skeleton.joints[j].end_site);
    }
    // And written again, the text is stable (a fixed point after one pass).
    EXPECT_EQ(write_bvh(r), text);
}

// A motion with no channel lists (as ASF or the synthetic walker give) gets the default
// channels and still round-trips, including a turned root and a translated joint.
TEST(BvhWrite, DefaultChannelsForMotionsWithoutChannelLists) {
    Motion m;
    m.fps = 30;
    m.skeleton.joints = {{"pelvis", -1, Vec3(0, 0.9, 0), {}, false},
                         {"spine", 0, Vec3(0, 0.3, 0), {}, false},
                         {"head", 1, Vec3(0, 0.5, 0.05), {}, false},
                         {"head_end", 2, Vec3(0, 0.2, 0), {}, true}};
    for (int f = 0; f < 3; ++f) {
        m.root_position.push_back(Vec3(0.1 * f, 0.9, -0.2 * f));
        for (int j = 0; j < 4; ++j) {
            const int ax[3] = {0, 1, 2};
            const double a[3] = {0.1 * f + j, -0.3 * j, 0.7 * f};
            m.rotation.push_back(euler_rotation(ax, a));
        }
    }
    m.translation.assign(12, Vec3::Zero());
    m.translation[1 * 4 + 2] = Vec3(0.01, 0.02, 0.03);
    std::string text = write_bvh(m);
    EXPECT_NE(text.find("CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation"), std::string::npos);
    EXPECT_NE(text.find("CHANNELS 3 Zrotation Xrotation Yrotation"), std::string::npos);
    auto count = [&](const std::string& w) {
        int n = 0;
        for (size_t p = 0; (p = text.find(w, p)) != std::string::npos; ++p) ++n;
        return n;
    };
    // Root and the translated head get position channels; the spine has rotations only.
    EXPECT_EQ(count("CHANNELS 6 "), 2);
    EXPECT_EQ(count("CHANNELS 3 "), 1);
    BvhOptions opt;
    opt.unit_scale = 1;
    Motion r = parse_bvh(text, "w.bvh", opt);
    expect_same_fk(m, r, 1e-9);
    EXPECT_NEAR(r.fps, 30, 1e-9);
}

TEST(BvhWrite, RoundTripRealFile) {
    MOGRAPH_REQUIRE_MOCAP("cmu/bvh/07_01.bvh");
    Motion m = load_bvh(test::mocap("cmu/bvh/07_01.bvh"));
    std::string text = write_bvh(m);
    BvhOptions opt;
    opt.unit_scale = 1;  // write_bvh writes metres
    Motion r = parse_bvh(text, "07_01_written.bvh", opt);
    expect_same_fk(m, r, 1e-5);
    EXPECT_NEAR(r.fps, m.fps, 1e-6);
    // Without the override the written file is detected as metres.
    EXPECT_EQ(parse_bvh(text, "again.bvh").unit, "m");
}

// ---- real CMU files ---------------------------------------------------------------------------

TEST(BvhCmu, CountsMatchSources) {
    for (const char* id : kCmuFiles) {
        std::string rel = std::string("cmu/bvh/") + id + ".bvh";
        SCOPED_TRACE(rel);
        MOGRAPH_REQUIRE_MOCAP(rel);
        Motion m = load_bvh(test::mocap(rel));
        int end_sites = 0, channels = 0;
        for (auto& j : m.skeleton.joints) {
            end_sites += j.end_site;
            channels += int(j.channels.size());
        }
        EXPECT_EQ(m.joints(), 57);  // 43 joints + 14 End Sites
        EXPECT_EQ(end_sites, 14);
        EXPECT_EQ(channels, 132);
        EXPECT_EQ(m.frames(), kCmuFrames.at(id));
        EXPECT_NEAR(m.fps, 120.0, 1e-3);
        EXPECT_EQ(m.unit, "cm");
        EXPECT_DOUBLE_EQ(m.unit_scale, 0.01);
        EXPECT_EQ(m.skeleton.joints[0].name, "hip");
        EXPECT_TRUE(m.translation.empty());  // only the root has position channels
        BvhOptions opt;
        opt.drop_tpose = true;
        EXPECT_EQ(load_bvh(test::mocap(rel), opt).frames(), kCmuFrames.at(id) - 1);
    }
}

// The lowest point of the body per frame, and a floor fitted to it: y = a + b s, where s is the
// ground distance along the clip's direction of travel. A single floor height does not fit: in
// these files the lowest point rises about 2 cm per metre walked (the capture floor is tilted
// about 1.3 degrees), so "lowest point over the clip" leaves half the frames 5-10 cm above it.
// The fit is a lower envelope: refit on the frames at or below the line, three times.
struct Floor {
    double a = 0, b = 0;   // y = a + b s
    double near = 0;       // share of frames whose lowest point is within 10 cm of the floor
};
Floor fit_floor(const Motion& m) {
    const int F = m.frames();
    Vec3 d = m.root_position.back() - m.root_position.front();
    d.y() = 0;
    d.normalize();
    std::vector<double> s(static_cast<size_t>(F)), y(static_cast<size_t>(F));
    for (int f = 0; f < F; ++f) {
        auto p = forward_kinematics(m, f);
        Vec3 lo = p[0];
        for (auto& q : p)
            if (q.y() < lo.y()) lo = q;
        s[size_t(f)] = lo.x() * d.x() + lo.z() * d.z();
        y[size_t(f)] = lo.y();
    }
    Floor fl;
    std::vector<bool> use(static_cast<size_t>(F), true);
    for (int pass = 0; pass < 3; ++pass) {
        double n = 0, ss = 0, sy = 0, sss = 0, ssy = 0;
        for (int f = 0; f < F; ++f)
            if (use[size_t(f)]) {
                n += 1; ss += s[size_t(f)]; sy += y[size_t(f)]; sss += s[size_t(f)] * s[size_t(f)]; ssy += s[size_t(f)] * y[size_t(f)];
            }
        fl.b = (n * ssy - ss * sy) / (n * sss - ss * ss);
        fl.a = (sy - fl.b * ss) / n;
        for (int f = 0; f < F; ++f) use[size_t(f)] = y[size_t(f)] <= fl.a + fl.b * s[size_t(f)];
    }
    int near = 0;
    for (int f = 0; f < F; ++f) near += std::fabs(y[size_t(f)] - (fl.a + fl.b * s[size_t(f)])) < 0.10;
    fl.near = double(near) / F;
    return fl;
}

// Physical sanity after dropping the T-pose.
TEST(BvhCmu, PhysicalSanity) {
    for (const char* id : kCmuFiles) {
        std::string rel = std::string("cmu/bvh/") + id + ".bvh";
        SCOPED_TRACE(rel);
        MOGRAPH_REQUIRE_MOCAP(rel);
        BvhOptions opt;
        opt.drop_tpose = true;
        Motion m = load_bvh(test::mocap(rel), opt);

        // Bones keep their length.
        std::vector<double> len0 = bone_lengths(m, 0);
        double worst = 0;
        for (int f = 1; f < m.frames(); ++f) {
            std::vector<double> len = bone_lengths(m, f);
            for (size_t b = 0; b < len.size(); ++b)
                if (len0[b] > 1e-9) worst = std::max(worst, std::fabs(len[b] - len0[b]) / len0[b]);
        }
        EXPECT_LT(worst, 1e-4);

        double h = standing_height(m);
        EXPECT_GE(h, 1.4);
        EXPECT_LE(h, 2.0);

        Floor fl = fit_floor(m);
        EXPECT_LT(std::fabs(fl.b), 0.05) << "the fitted floor is steeper than 5 %";
        EXPECT_GE(fl.near, 0.9) << "floor y = " << fl.a << " + " << fl.b << " s";

        double travelled = distance_travelled(m);
        Vec3 net = m.root_position.back() - m.root_position.front();
        double net_ground = std::hypot(net.x(), net.z());
        if (id[1] == '7' || id[1] == '8') {  // the walking trials
            EXPECT_GT(travelled, 1.0);
            EXPECT_GT(net_ground, 1.0);
        }
        std::printf("%s: height %.3f m, floor y = %.3f %+.4f s, %.1f%% frames within 10 cm, path %.2f m, net %.2f m\n",
                    id, h, fl.a, fl.b, 100 * fl.near, travelled, net_ground);
    }
}

// Frame 0 of the cgspeed conversions is the T-pose (arms out, as the rest pose has them); the
// arms are down by mid-clip. This is what drop_tpose is for.
TEST(BvhCmu, FrameZeroIsTheTpose) {
    MOGRAPH_REQUIRE_MOCAP("cmu/bvh/07_01.bvh");
    Motion m = load_bvh(test::mocap("cmu/bvh/07_01.bvh"));
    auto angle_deg = [](const Quat& q) { return 2 * std::atan2(q.vec().norm(), std::fabs(q.w())) * 180 / kPi; };
    double mean0 = 0;
    for (int j = 1; j < m.joints(); ++j) mean0 += angle_deg(m.rot(0, j)) / (m.joints() - 1);
    EXPECT_LT(mean0, 2.0);
    int sh = m.skeleton.find("lShldr");
    ASSERT_GE(sh, 0);
    EXPECT_LT(angle_deg(m.rot(0, sh)), 5.0);
    EXPECT_GT(angle_deg(m.rot(m.frames() / 2, sh)), 45.0);
}

// ---- malformed input ----------------------------------------------------------------------------

namespace {

// Parse `bytes` as `name`; it must throw ParseError naming the file and a line > 0, and nothing
// else. Returns the message ("" after a reported failure).
template <class Parse>
std::string expect_parse_error(Parse parse, const std::string& bytes, const std::string& name) {
    try {
        parse(bytes, name);
    } catch (const ParseError& e) {
        std::string what = e.what();
        EXPECT_EQ(e.file, name);
        EXPECT_GT(e.line, 0) << what;
        EXPECT_EQ(what.rfind(name + ":" + std::to_string(e.line) + ": ", 0), 0u) << what;
        EXPECT_FALSE(e.reason.empty());
        return what;
    } catch (const std::exception& e) {
        ADD_FAILURE() << name << ": threw something other than ParseError: " << e.what();
        return "";
    }
    ADD_FAILURE() << name << ": parsed without error";
    return "";
}

// Every file with extension `ext` in a corpus folder must be rejected with a ParseError (the
// folder may also hold the script that made them); `expected` maps file names to a phrase their
// message must contain. Other formats' corpora can follow this pattern.
template <class Parse>
int check_corpus(const std::string& folder, const std::string& ext, Parse parse,
                 const std::map<std::string, std::string>& expected) {
    int n = 0;
    std::vector<fs::path> files;
    for (auto& e : fs::directory_iterator(folder))
        if (e.is_regular_file() && e.path().extension() == ext) files.push_back(e.path());
    std::sort(files.begin(), files.end());
    for (auto& p : files) {
        std::string name = p.filename().string();
        SCOPED_TRACE(name);
        std::string what = expect_parse_error(parse, test::read_file(p.string()), name);
        auto it = expected.find(name);
        if (it != expected.end()) {
            EXPECT_NE(what.find(it->second), std::string::npos) << what;
        }
        std::printf("  %s\n", what.c_str());
        ++n;
    }
    return n;
}

auto parse_default = [](const std::string& bytes, const std::string& name) { return parse_bvh(bytes, name); };

}  // namespace

TEST(BvhMalformed, CorpusFolder) {
    const std::map<std::string, std::string> expected = {
        {"empty.bvh", ":1: empty file"},
        {"no_hierarchy.bvh", "expected HIERARCHY"},
        {"missing_motion.bvh", "MOTION section missing"},
        {"missing_motion_keyword.bvh", "expected MOTION"},
        {"missing_frames_line.bvh", "expected 'Frames: N'"},
        {"missing_frame_time.bvh", "expected 'Frame Time"},
        {"frames_too_few_lines.bvh", "file ends after 2 of the 3 frames"},
        {"frames_too_many_lines.bvh", "more motion lines than 'Frames: 1'"},
        {"frames_zero.bvh", "no frames"},
        {"frames_negative.bvh", "whole number"},
        {"frames_not_a_number.bvh", "whole number"},
        {"frames_huge.bvh", "limit"},
        {"frames_near_limit.bvh", "file ends after 2 of the 9999999 frames"},
        {"non_number_value.bvh", ":20: frame 2, value 4: expected a number, got 'abc'"},
        {"nan_value.bvh", "got 'nan'"},
        {"inf_value.bvh", "got '-inf'"},
        {"overflow_value.bvh", "got '1e999'"},
        {"nan_offset.bvh", ":8: OFFSET: expected a finite number, got 'NaN'"},
        {"offset_two_numbers.bvh", "needs 3 numbers"},
        {"comma_decimal.bvh", "got '90,5'"},
        {"missing_close_brace.bvh", "missing '}'"},
        {"missing_open_brace.bvh", "expected '{' after joint 'thigh'"},
        {"unknown_channel.bvh", "unknown channel name 'Wrotation'"},
        {"duplicate_channel.bvh", "listed twice"},
        {"mixed_three_channels.bvh", "three rotations or three positions"},
        {"channels_count_mismatch.bvh", "CHANNELS says 6 but lists 3"},
        {"channels_count_four.bvh", "must be 3 or 6"},
        {"channels_count_text.bvh", "whole number"},
        {"joint_without_channels.bvh", "no CHANNELS"},
        {"end_site_with_channels.bvh", "End Site has no CHANNELS"},
        {"joint_after_end_site.bvh", "JOINT after the End Site"},
        {"joint_inside_end_site.bvh", "JOINT inside an End Site"},
        {"second_root.bvh", "a second ROOT"},
        {"frame_time_zero.bvh", "must be positive"},
        {"frame_time_negative.bvh", "must be positive"},
        {"frame_time_text.bvh", "got 'fast'"},
        {"frame_time_inf.bvh", "got 'inf'"},
        {"too_few_values.bvh", "has 8 values; the hierarchy has 9"},
        {"too_many_values.bvh", "more than 9 values"},
        {"huge_angle.bvh", "rotation of 1e+300 degrees is out of range"},
        {"garbage_in_hierarchy.bvh", "unexpected 'JIONT'"},
        {"root_without_name.bvh", "ROOT needs a name"},
        {"end_without_site.bvh", "expected 'End Site'"},
        {"binary_garbage.bvh", "expected HIERARCHY"},
        {"nul_bytes.bvh", "got '-4?'"},
        {"frame_time_huge.bvh", ":18: Frame Time '1e20' s is a rate of 1e-20 frames per second, outside 1..10000 Hz"},
        {"frame_time_tiny.bvh", ":18: Frame Time '0.00001' s is a rate of 100000 frames per second, outside 1..10000 Hz"},
        {"absurd_position.bvh", ":20: frame 2: joint 'hip' is 1.27e+07 m from the origin (unit inch), more than the 1000 m"},
    };
    int n = check_corpus(test::test_data("malformed/bvh"), ".bvh", parse_default, expected);
    EXPECT_GE(n, 12);
    // Every expectation names a file that exists (a renamed file must not silently skip its check).
    for (auto& [name, phrase] : expected)
        EXPECT_TRUE(fs::exists(test::test_data("malformed/bvh/" + name))) << name;
}

// Cutting a valid file anywhere before its last value must give a ParseError (cuts inside or after
// the last value can leave a valid file with a shorter last number, so they are not tried).
void check_truncations(const std::string& text, const std::string& name, int points) {
    size_t last = text.find_last_not_of(" \t\r\n");
    ASSERT_NE(last, std::string::npos);
    size_t last_token = text.find_last_of(" \t\r\n", last) + 1;
    for (int i = 0; i < points; ++i) {
        size_t cut = size_t(double(i) / points * double(last_token));
        std::string tname = name + "@" + std::to_string(cut);
        expect_parse_error(parse_default, text.substr(0, cut), tname);
    }
    // And the cut right before the last value.
    expect_parse_error(parse_default, text.substr(0, last_token), name + "@last");
}

TEST(BvhMalformed, TruncatedHandMade) {
    check_truncations(test::read_file(test::test_data("bvh/orders.bvh")), "orders.bvh", 60);
}

TEST(BvhMalformed, TruncatedRealFile) {
    MOGRAPH_REQUIRE_MOCAP("cmu/bvh/09_06.bvh");
    check_truncations(test::read_file(test::mocap("cmu/bvh/09_06.bvh")), "09_06.bvh", 50);
}

// Limits: too many joints (a deep chain) and too many frames are refused before any large
// allocation, with the line of the offending joint.
TEST(BvhMalformed, JointLimit) {
    std::string s = "HIERARCHY\nROOT j0\n{\nOFFSET 0 0 0\nCHANNELS 3 Xrotation Yrotation Zrotation\n";
    for (int i = 1; i <= Limits{}.max_joints; ++i) s += "JOINT j" + std::to_string(i) + "\n{\nOFFSET 0 1 0\nCHANNELS 3 Xrotation Yrotation Zrotation\n";
    std::string what = expect_parse_error(parse_default, s, "deep.bvh");
    EXPECT_NE(what.find("more than 10000 joints"), std::string::npos) << what;
    EXPECT_NE(what.find("deep.bvh:" + std::to_string(2 + 4 * Limits{}.max_joints) + ":"), std::string::npos) << what;
}

TEST(BvhMalformed, BadOptionsAreInputErrors) {
    BvhOptions opt;
    opt.unit_scale = -1;
    EXPECT_THROW(parse_bvh(test::read_file(test::test_data("bvh/orders.bvh")), "o.bvh", opt), InputError);
    opt.unit_scale = 0;
    opt.drop_tpose = true;
    std::string one = "HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 3 Zrotation Xrotation Yrotation\n}\n"
                      "MOTION\nFrames: 1\nFrame Time: 0.1\n0 0 0\n";
    std::string what = expect_parse_error([&](const std::string& b, const std::string& n) { return parse_bvh(b, n, opt); },
                                          one, "one.bvh");
    EXPECT_NE(what.find("one.bvh:8:"), std::string::npos) << what;
    EXPECT_THROW(load_bvh(test::test_data("bvh/does_not_exist.bvh")), ParseError);
}

// A root with only position channels (no rotation) and a root with only rotations: both are
// "3 channels", and the motion follows what CHANNELS says.
TEST(BvhOrders, ThreeChannelRoots) {
    const std::string tail = "  JOINT b\n  {\n    OFFSET 0 1 0\n    CHANNELS 3 Xrotation Yrotation Zrotation\n"
                             "    End Site\n    {\n      OFFSET 0 1 0\n    }\n  }\n}\nMOTION\nFrames: 1\nFrame Time: 0.5\n";
    BvhOptions opt;
    opt.unit_scale = 1;
    opt.positions = BvhPositions::Add;  // (X 4, Y 5, Z 3) is nearer OFFSET (1, 0, 0) than 0: auto would replace
    const std::string pos_text = "HIERARCHY\nROOT a\n{\n  OFFSET 1 0 0\n  CHANNELS 3 Zposition Xposition Yposition\n" +
                                 tail + "3 4 5 0 0 90\n";
    Motion p = parse_bvh(pos_text, "pos.bvh", opt);
    auto fp = forward_kinematics(p, 0);
    expect_near(fp[0], {1 + 4, 5, 3}, 1e-12, "root = offset + (X 4, Y 5, Z 3)");
    expect_near(fp[2], {1 + 4 - 1, 6, 3}, 1e-12, "b turned 90 degrees about z: (0,1,0) -> (-1,0,0)");
    EXPECT_EQ(p.fps, 2.0);
    for (BvhPositions rule : {BvhPositions::Replace, BvhPositions::Auto}) {
        BvhOptions o = opt;
        o.positions = rule;
        expect_near(forward_kinematics(parse_bvh(pos_text, "pos.bvh", o), 0)[0], {4, 5, 3}, 1e-12,
                    std::string("root = (X 4, Y 5, Z 3), OFFSET ignored: ") + bvh_positions_name(rule));
    }
    Motion r = parse_bvh("HIERARCHY\nROOT a\n{\n  OFFSET 1 0 0\n  CHANNELS 3 Yrotation Xrotation Zrotation\n" + tail +
                             "90 0 0 0 0 0\n", "rot.bvh", opt);
    auto fr = forward_kinematics(r, 0);
    expect_near(fr[0], {1, 0, 0}, 1e-12, "root stays at its offset");
    expect_near(fr[1], {1, 1, 0}, 1e-12, "a turn about y leaves the vertical bone");
    expect_same_fk(r, parse_bvh(write_bvh(r), "rot2.bvh", opt), 1e-9);
    expect_same_fk(p, parse_bvh(write_bvh(p), "pos2.bvh", opt), 1e-9);
}

// ---- the number grammar and the line limit (text_scan.hpp) ----------------------------------------

namespace {
// A one-joint file whose only free value is the root's X position, on line 14.
std::string one_value_bvh(const std::string& x) {
    return "HIERARCHY\nROOT r\n{\n  OFFSET 0 0 0\n  CHANNELS 3 Xposition Yposition Zposition\n  End Site\n  {\n"
           "    OFFSET 0 1 0\n  }\n}\nMOTION\nFrames: 1\nFrame Time: 0.5\n" + x + " 0 0\n";
}
Motion parse_in_metres(const std::string& bytes, const std::string& name) {
    BvhOptions opt;
    opt.unit_scale = 1;
    return parse_bvh(bytes, name, opt);
}
}  // namespace

TEST(BvhText, NumberGrammar) {
    std::vector<std::string> ok = test::accepted_numbers();
    for (const std::string& t : test::signed_numbers()) ok.push_back(t);
    for (const std::string& t : ok) {
        SCOPED_TRACE(t);
        const double want = test::strtod_value(t);
        if (std::fabs(want) > 1e9) {  // read as a number, then refused by the position range
            EXPECT_NE(expect_parse_error(parse_in_metres, one_value_bvh(t), "n.bvh").find("out of range"), std::string::npos);
            continue;
        }
        if (std::fabs(want) + 1 > Limits{}.max_coordinate_m) {  // a number, but an absurd coordinate
            EXPECT_NE(expect_parse_error(parse_in_metres, one_value_bvh(t), "n.bvh").find("n.bvh:14: frame 1: joint 'r'"),
                      std::string::npos);
            continue;
        }
        const Motion m = parse_in_metres(one_value_bvh(t), "n.bvh");
        EXPECT_EQ(m.root_position[0].x(), want);  // the same double as strtod's (OFFSET 0 + x)
    }
    const std::pair<std::vector<std::string>, std::string> refused[] = {
        {test::not_numbers(), "expected a number"}, {test::non_finite_numbers(), "expected a finite number"}};
    for (const auto& [tokens, expected] : refused)
        for (const std::string& t : tokens)
            EXPECT_NE(expect_parse_error(parse_in_metres, one_value_bvh(t), "n.bvh")
                          .find("n.bvh:14: frame 1, value 1: " + expected + ", got '" + t + "'"),
                      std::string::npos);
    // OFFSET and Frame Time read the same grammar.
    EXPECT_NE(expect_parse_error(parse_in_metres, std::regex_replace(one_value_bvh("1"), std::regex("OFFSET 0 1 0"), "OFFSET 0 0x1 0"), "n.bvh")
                  .find("n.bvh:8: OFFSET: expected a number, got '0x1'"),
              std::string::npos);
    EXPECT_EQ(parse_in_metres(std::regex_replace(one_value_bvh("1"), std::regex("0\\.5"), "+.5e0"), "n.bvh").fps, 2.0);
}

// BVH lines obey limits().max_line_bytes like ASF and AMC lines (before text_scan.hpp they had no
// limit); the error names the line and the limit.
TEST(BvhText, LineLengthLimit) {
    const std::string text = one_value_bvh("1.25");
    size_t longest = 0;  // "  CHANNELS 3 Xposition Yposition Zposition", line 5
    for (size_t b = 0, e; b < text.size(); b = e + 1) longest = std::max(longest, (e = text.find('\n', b)) - b);
    ASSERT_EQ(longest, std::string("  CHANNELS 3 Xposition Yposition Zposition").size());
    LimitsOverride o;
    limits().max_line_bytes = longest;
    EXPECT_EQ(parse_in_metres(text, "n.bvh").root_position[0].x(), 1.25);
    limits().max_line_bytes = longest - 1;
    EXPECT_NE(expect_parse_error(parse_in_metres, text, "n.bvh")
                  .find("n.bvh:5: line is longer than the limit of " + std::to_string(longest - 1) +
                        " bytes (limits().max_line_bytes)"),
              std::string::npos);
}
