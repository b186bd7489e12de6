// The built-in walker: shape of the data, physical sanity, the figure-8 path, determinism.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "mograph/detmath.hpp"
#include "mograph/error.hpp"
#include "mograph/kinematics.hpp"
#include "mograph/synthetic.hpp"

using namespace mograph;

namespace {

const Motion& walker() {
    static const Motion m = make_walker();
    return m;
}

std::vector<int> foot_joints(const Motion& m) {
    std::vector<int> out;
    for (int j = 0; j < m.joints(); ++j) {
        const std::string& n = m.skeleton.joints[j].name;
        if (n.find("Foot") != std::string::npos || n.find("Toe") != std::string::npos) out.push_back(j);
    }
    return out;
}

// Do segments p1-p2 and q1-q2 on the ground plane (x, z) properly intersect?
bool segments_cross(const Vec3& p1, const Vec3& p2, const Vec3& q1, const Vec3& q2) {
    auto cross = [](const Vec3& o, const Vec3& a, const Vec3& b) {
        return (a.x() - o.x()) * (b.z() - o.z()) - (a.z() - o.z()) * (b.x() - o.x());
    };
    const double d1 = cross(q1, q2, p1), d2 = cross(q1, q2, p2);
    const double d3 = cross(p1, p2, q1), d4 = cross(p1, p2, q2);
    return ((d1 > 0) != (d2 > 0)) && ((d3 > 0) != (d4 > 0));
}

}  // namespace

TEST(Walker, FrameCountJointsAndMetadata) {
    const Motion& m = walker();
    // 20 s at 30 fps, both ends included: 601 frames, duration exactly 20 s.
    EXPECT_EQ(m.frames(), 601);
    EXPECT_DOUBLE_EQ(m.fps, 30.0);
    EXPECT_DOUBLE_EQ(m.duration(), 20.0);
    EXPECT_EQ(m.format, "synthetic");
    EXPECT_EQ(m.name, "walker");
    EXPECT_EQ(m.unit, "m");
    int real = 0, ends = 0;
    for (const Joint& j : m.skeleton.joints) (j.end_site ? ends : real)++;
    EXPECT_EQ(real, 21);
    EXPECT_EQ(ends, 5);
    EXPECT_EQ(m.skeleton.joints[0].name, "Hips");
    EXPECT_EQ(m.skeleton.joints[0].parent, -1);
    for (int j = 1; j < m.joints(); ++j) EXPECT_LT(m.skeleton.joints[j].parent, j);
    for (const char* name : {"Spine", "Chest", "Neck", "Head", "LeftArm", "RightForeArm", "LeftHand",
                             "LeftUpLeg", "RightLeg", "LeftFoot", "RightToe"})
        EXPECT_GE(m.skeleton.find(name), 0) << name;
    EXPECT_EQ(size_t(m.frames()) * m.joints(), m.rotation.size());

    WalkerOptions o;
    o.seconds = 10;
    o.fps = 24;
    EXPECT_EQ(make_walker(o).frames(), 241);
}

TEST(Walker, BoneLengthsConstant) {
    const Motion& m = walker();
    const std::vector<double> ref = bone_lengths(m, 0);
    for (int f = 0; f < m.frames(); f += 7) {
        const std::vector<double> b = bone_lengths(m, f);
        for (size_t i = 0; i < b.size(); ++i) ASSERT_NEAR(b[i], ref[i], 1e-9 * (1 + ref[i])) << "frame " << f;
    }
    // and they are the skeleton's offsets
    for (int j = 1; j < m.joints(); ++j) EXPECT_NEAR(ref[j - 1], m.skeleton.joints[j].offset.norm(), 1e-9);
}

TEST(Walker, StandingHeightAndFeetOnTheFloor) {
    const Motion& m = walker();
    const double h = standing_height(m);
    EXPECT_GT(h, 1.6);
    EXPECT_LT(h, 1.9);
    const auto feet = foot_joints(m);
    ASSERT_EQ(feet.size(), 6u);
    int near_floor = 0;
    double lowest_ever = 1e9;
    for (int f = 0; f < m.frames(); ++f) {
        const auto pos = forward_kinematics(m, f);
        double lo = 1e9;
        for (int j : feet) lo = std::min(lo, pos[j].y());
        lowest_ever = std::min(lowest_ever, lo);
        if (std::fabs(lo) < 0.05) ++near_floor;
    }
    EXPECT_GE(near_floor, int(0.95 * m.frames()));
    EXPECT_GT(lowest_ever, -0.02);  // no foot sinks into the floor
}

TEST(Walker, StanceFootStaysPlanted) {
    // In every frame some foot point is on the floor and barely moving (a planted ball of the foot).
    const Motion& m = walker();
    const int lt = m.skeleton.find("LeftToe"), rt = m.skeleton.find("RightToe");
    int planted = 0;
    auto prev = forward_kinematics(m, 0);
    for (int f = 1; f < m.frames(); ++f) {
        const auto pos = forward_kinematics(m, f);
        double best = 1e9;
        for (int j : {lt, rt}) {
            if (pos[j].y() > 0.04) continue;
            const double v = std::hypot(pos[j].x() - prev[j].x(), pos[j].z() - prev[j].z()) * m.fps;
            best = std::min(best, v);
        }
        if (best < 0.05) ++planted;  // < 5 cm/s while the body moves at 130 cm/s
        prev = pos;
    }
    EXPECT_GE(planted, int(0.9 * (m.frames() - 1)));
}

TEST(Walker, MeanSpeed) {
    const Motion& m = walker();
    const double v = distance_travelled(m) / m.duration();
    EXPECT_NEAR(v, 1.3, 0.15);
    WalkerOptions o;
    o.speed = 1.0;
    const Motion slow = make_walker(o);
    EXPECT_NEAR(distance_travelled(slow) / slow.duration(), 1.0, 0.12);
}

TEST(Walker, LegsAndArmsSwingInCounterPhase) {
    // Left foot ahead of the right (along the heading) goes with the right hand ahead of the left.
    const Motion& m = walker();
    const int lf = m.skeleton.find("LeftFoot"), rf = m.skeleton.find("RightFoot");
    const int lh = m.skeleton.find("LeftHand"), rh = m.skeleton.find("RightHand");
    double corr = 0, nl = 0, nh = 0;
    for (int f = 0; f < m.frames(); ++f) {
        const auto pos = forward_kinematics(m, f);
        const double yaw = yaw_of(m.rot(f, 0));
        const Vec3 fwd(det::sin(yaw), 0, det::cos(yaw));
        const double legs = (pos[lf] - pos[rf]).dot(fwd), arms = (pos[lh] - pos[rh]).dot(fwd);
        corr += legs * arms;
        nl += legs * legs;
        nh += arms * arms;
    }
    const double r = corr / std::sqrt(nl * nh);
    EXPECT_LT(r, -0.7) << "arms should swing against the legs, correlation " << r;
    EXPECT_GT(std::sqrt(nl / m.frames()), 0.2);   // feet move apart by tens of centimetres
    EXPECT_GT(std::sqrt(nh / m.frames()), 0.05);  // hands swing visibly
}

TEST(Walker, PathIsAFigureEight) {
    const Motion& m = walker();
    const auto traj = root_trajectory(m);
    // Smooth out the sideways sway by averaging over one gait cycle, then look for a self-crossing.
    std::vector<Vec3> smooth;
    const int half = 15;
    for (int f = half; f + half < m.frames(); f += 5) {
        Vec3 c = Vec3::Zero();
        for (int k = -half; k <= half; ++k) c += traj[f + k];
        smooth.push_back(c / (2 * half + 1));
    }
    int crossings = 0;
    for (size_t i = 0; i + 1 < smooth.size(); ++i)
        for (size_t j = i + 2; j + 1 < smooth.size(); ++j)
            if (segments_cross(smooth[i], smooth[i + 1], smooth[j], smooth[j + 1])) ++crossings;
    EXPECT_GE(crossings, 1);

    // Unwrapped heading: each lobe of the lemniscate turns 270 degrees, one lobe each way.
    const auto head = root_heading(m);
    std::vector<double> unwrapped{head[0]};
    for (size_t f = 1; f < head.size(); ++f) {
        double d = head[f] - head[f - 1];
        while (d > det::kPi) d -= 2 * det::kPi;
        while (d < -det::kPi) d += 2 * det::kPi;
        unwrapped.push_back(unwrapped.back() + d);
    }
    const auto [lo, hi] = std::minmax_element(unwrapped.begin(), unwrapped.end());
    const double peak = *hi - unwrapped.front(), trough = *lo - unwrapped.front();
    EXPECT_GT(peak, 1.4 * det::kPi);     // turns left by about 3/2 pi ...
    EXPECT_LT(*lo - *hi, -1.4 * det::kPi);  // ... and then right by as much
    (void)trough;
    EXPECT_GT(std::max_element(traj.begin(), traj.end(), [](auto& a, auto& b) { return a.x() < b.x(); })->x(), 3.0);
    EXPECT_LT(std::min_element(traj.begin(), traj.end(), [](auto& a, auto& b) { return a.x() < b.x(); })->x(), -3.0);
}

TEST(Walker, HeadingFollowsPathTangent) {
    const Motion& m = walker();
    const auto traj = root_trajectory(m);
    const auto head = root_heading(m);
    int ok = 0, n = 0;
    for (int f = 15; f + 15 < m.frames(); ++f) {
        const Vec3 d = traj[f + 15] - traj[f - 15];  // one gait cycle: the sway cancels
        const double tangent = det::atan2(d.x(), d.z());
        double e = head[f] - tangent;
        while (e > det::kPi) e -= 2 * det::kPi;
        while (e < -det::kPi) e += 2 * det::kPi;
        ok += std::fabs(e) < 0.2;
        ++n;
    }
    EXPECT_GE(ok, int(0.95 * n));
}

TEST(Walker, Deterministic) {
    const Motion a = make_walker(), b = make_walker();
    ASSERT_EQ(a.rotation.size(), b.rotation.size());
    EXPECT_EQ(0, std::memcmp(a.rotation.data(), b.rotation.data(), a.rotation.size() * sizeof(Quat)));
    EXPECT_EQ(0, std::memcmp(a.root_position.data(), b.root_position.data(), a.root_position.size() * sizeof(Vec3)));

    WalkerOptions o;
    o.seed = 42;
    const Motion c = make_walker(o), d = make_walker(o);
    EXPECT_EQ(0, std::memcmp(c.rotation.data(), d.rotation.data(), c.rotation.size() * sizeof(Quat)));
    EXPECT_EQ(0, std::memcmp(c.root_position.data(), d.root_position.data(), c.root_position.size() * sizeof(Vec3)));
    EXPECT_NE(0, std::memcmp(a.root_position.data(), c.root_position.data(), a.root_position.size() * sizeof(Vec3)));
    // a seeded walker is still a sane walker
    EXPECT_NEAR(distance_travelled(c) / c.duration(), 1.3, 0.15);
    EXPECT_GT(standing_height(c), 1.6);
}

TEST(Walker, BadOptions) {
    auto bad = [](auto set) {
        WalkerOptions o;
        set(o);
        EXPECT_THROW(make_walker(o), InputError);
    };
    bad([](WalkerOptions& o) { o.seconds = 0; });
    bad([](WalkerOptions& o) { o.seconds = std::nan(""); });
    bad([](WalkerOptions& o) { o.fps = -1; });
    bad([](WalkerOptions& o) { o.speed = 0; });
    bad([](WalkerOptions& o) { o.figure8_width = 0.5; });
    bad([](WalkerOptions& o) { o.seconds = 1e9; });
}
