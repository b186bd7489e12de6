#include <gtest/gtest.h>

#include <cmath>

#include "mograph/error.hpp"
#include "mograph/kinematics.hpp"

using namespace mograph;

namespace {
// A three-joint chain: root at (0,1,0), child 1 m along +x, end site 0.5 m along +x.
Motion chain(int frames) {
    Motion m;
    m.skeleton.joints = {{"root", -1, Vec3::Zero(), {}, false},
                         {"arm", 0, Vec3(1, 0, 0), {}, false},
                         {"tip", 1, Vec3(0.5, 0, 0), {}, true}};
    m.fps = 10;
    for (int f = 0; f < frames; ++f) {
        m.root_position.push_back(Vec3(0.1 * f, 1, 0));
        m.rotation.push_back(Quat::Identity());
        m.rotation.push_back(axis_rotation(2, 0.1 * f));  // arm turns about z
        m.rotation.push_back(Quat::Identity());
    }
    return m;
}
}  // namespace

TEST(Kinematics, ChainPositionsByHand) {
    Motion m = chain(11);
    auto p = forward_kinematics(m, 10);  // root at x=1, arm rotated by 1 rad about z
    EXPECT_NEAR((p[0] - Vec3(1, 1, 0)).norm(), 0, 1e-12);
    EXPECT_NEAR((p[1] - Vec3(2, 1, 0)).norm(), 0, 1e-12);
    Vec3 tip = Vec3(2, 1, 0) + 0.5 * Vec3(std::cos(1.0), std::sin(1.0), 0);
    EXPECT_NEAR((p[2] - tip).norm(), 0, 1e-12);
}

TEST(Kinematics, EulerOrderIsIntrinsicInListedOrder) {
    int zx[3] = {2, 0, 1};
    double a[3] = {M_PI / 2, M_PI / 2, 0};
    // Intrinsic Z then X: the x axis goes to +y under Rz(90), then Rx(90) about the new x.
    Quat q = euler_rotation(zx, a);
    Vec3 v = q * Vec3(0, 1, 0);  // Rz * Rx * y = Rz * z = z
    EXPECT_NEAR((v - Vec3(0, 0, 1)).norm(), 0, 1e-12);
    EXPECT_NEAR(yaw_of(yaw_rotation(0.7)), 0.7, 1e-12);
    EXPECT_NEAR(yaw_of(yaw_rotation(-2.9)), -2.9, 1e-12);
}

TEST(Kinematics, ResampleHalvesFramesAndInterpolates) {
    Motion m = chain(11);  // 1 s at 10 fps
    Motion r = resample(m, 20);
    EXPECT_EQ(r.frames(), 21);
    EXPECT_DOUBLE_EQ(r.fps, 20);
    auto p = forward_kinematics(r, 1);  // t = 0.05 s: halfway between frames 0 and 1
    EXPECT_NEAR(p[0].x(), 0.05, 1e-12);
    EXPECT_NEAR(p[2].y(), 1 + 0.5 * std::sin(0.05), 1e-12);  // the arm turned by 0.05 rad
    Motion d = resample(m, 5);
    EXPECT_EQ(d.frames(), 6);
    EXPECT_THROW(resample(m, 0), InputError);
    EXPECT_THROW(resample(m, NAN), InputError);
}

TEST(Kinematics, BoneLengthsHeightDistance) {
    Motion m = chain(11);
    for (int f = 0; f < m.frames(); ++f) {
        auto b = bone_lengths(m, f);
        EXPECT_NEAR(b[0], 1.0, 1e-12);
        EXPECT_NEAR(b[1], 0.5, 1e-12);
    }
    EXPECT_NEAR(distance_travelled(m), 1.0, 1e-12);
    auto traj = root_trajectory(m);
    EXPECT_EQ(traj[5].y(), 0);
}

TEST(Kinematics, SlerpEndsAndMiddle) {
    Quat a = yaw_rotation(0.2), b = yaw_rotation(1.4);
    EXPECT_NEAR(yaw_of(slerp(a, b, 0)), 0.2, 1e-12);
    EXPECT_NEAR(yaw_of(slerp(a, b, 1)), 1.4, 1e-12);
    EXPECT_NEAR(yaw_of(slerp(a, b, 0.5)), 0.8, 1e-12);
    Quat nb; nb.coeffs() = -b.coeffs();  // same rotation, other hemisphere: still the short way
    EXPECT_NEAR(yaw_of(slerp(a, nb, 0.5)), 0.8, 1e-12);
}
