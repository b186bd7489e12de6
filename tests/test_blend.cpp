// Eq.3's alpha at hand-computed points, and Eq.2 blending on a two-joint motion whose blend can
// be worked out by hand.
#include <gtest/gtest.h>

#include "mograph/blend.hpp"
#include "mograph/detmath.hpp"
#include "mograph/error.hpp"
#include "mograph/kinematics.hpp"

using namespace mograph;

TEST(Alpha, HandComputedValues) {
    // k = 10: (p+1)/k = 0.3 -> 2*0.027 - 3*0.09 + 1 = 0.784; 0.5 -> 0.25 - 0.75 + 1 = 0.5;
    // 0.8 -> 1.024 - 1.92 + 1 = 0.104; 1.0 -> 0.
    EXPECT_EQ(alpha(-3, 10), 1.0);
    EXPECT_EQ(alpha(0, 10), 1.0);
    EXPECT_EQ(alpha(1, 10), 1.0);
    EXPECT_NEAR(alpha(2, 10), 0.784, 1e-12);
    EXPECT_NEAR(alpha(4, 10), 0.5, 1e-12);
    EXPECT_NEAR(alpha(7, 10), 0.104, 1e-12);
    EXPECT_EQ(alpha(9, 10), 0.0);   // p = k-1: the last blended frame is purely the second clip
    EXPECT_EQ(alpha(10, 10), 0.0);
    EXPECT_EQ(alpha(25, 10), 0.0);
    // k = 4: p = 2 -> s = 0.75 -> 0.84375 - 1.6875 + 1 = 0.15625 (exact in binary).
    EXPECT_EQ(alpha(2, 4), 0.15625);
    EXPECT_EQ(alpha(3, 4), 0.0);
}

TEST(Alpha, FallsMonotonicallyFromOneToZero) {
    for (int k : {3, 5, 10, 30})
        for (int p = 0; p < k; ++p) {
            EXPECT_LE(alpha(p + 1, k), alpha(p, k)) << "k=" << k << " p=" << p;
            EXPECT_GE(alpha(p, k), 0.0);
            EXPECT_LE(alpha(p, k), 1.0);
        }
}

namespace {
// Root + one child 1 m above it. Clip a: root walks +x, child bends about x by +0.1 rad/frame.
// Clip b: root walks +z, child bends by -0.1 rad/frame, root turned 0.3 rad about y.
Motion two_joint(bool is_a, int frames) {
    Motion m;
    m.name = is_a ? "a" : "b";
    m.fps = 30;
    m.skeleton.joints.push_back({"root", -1, Vec3::Zero(), {}, false});
    m.skeleton.joints.push_back({"child", 0, Vec3(0, 1, 0), {}, false});
    for (int f = 0; f < frames; ++f) {
        m.root_position.push_back(is_a ? Vec3(f, 0.9, 0) : Vec3(0, 0.9, f));
        m.rotation.push_back(is_a ? Quat::Identity() : yaw_rotation(0.3));
        m.rotation.push_back(axis_rotation(0, (is_a ? 0.1 : -0.1) * f));
    }
    return m;
}
double angle_between(const Quat& a, const Quat& b) { return a.angularDistance(b); }
}  // namespace

TEST(Blend, EndpointsAreExactAndTheMiddleIsHalfway) {
    Motion a = two_joint(true, 20), b = two_joint(false, 20);
    PlanarTransform t{det::kHalfPi, 1.0, 2.0};
    const int k = 10, ia = 3, ib = 5;
    Motion m = blend_transition(a, ia, b, ib, k, t);
    ASSERT_EQ(m.frames(), k);
    ASSERT_EQ(m.joints(), 2);
    // Frames 0 and 1: exactly a[3], a[4].
    EXPECT_EQ(m.root_position[0], a.root_position[3]);
    EXPECT_EQ(m.root_position[1], a.root_position[4]);
    EXPECT_EQ(m.rot(1, 1).coeffs(), a.rot(4, 1).coeffs());
    // Frame k-1: exactly T b[ib + k - 1] = T b[14]: root (0, 0.9, 14) rotated 90 deg about y ->
    // (14, 0.9, 0) + (1, 0, 2) = (15, 0.9, 2).
    EXPECT_EQ(m.root_position[k - 1], t.apply(b.root_position[14]));
    EXPECT_NEAR((m.root_position[k - 1] - Vec3(15, 0.9, 2)).norm(), 0, 1e-12);
    EXPECT_EQ(m.rot(k - 1, 0).coeffs(), t.apply(b.rot(14, 0)).coeffs());
    EXPECT_EQ(m.rot(k - 1, 1).coeffs(), b.rot(14, 1).coeffs());
    // Frame 4: alpha = 0.5. a[7] root (7, 0.9, 0); T b[9] = (9 + 1, 0.9, 2) -> mean (8.5, 0.9, 1).
    EXPECT_NEAR((m.root_position[4] - Vec3(8.5, 0.9, 1)).norm(), 0, 1e-12);
    // Child: halfway between +0.7 and -0.9 rad about x = -0.1 rad.
    EXPECT_NEAR(angle_between(m.rot(4, 1), axis_rotation(0, -0.1)), 0, 1e-9);
    // Root rotation: halfway between identity and yaw(pi/2 + 0.3).
    EXPECT_NEAR(angle_between(m.rot(4, 0), yaw_rotation(0.5 * (det::kHalfPi + 0.3))), 0, 1e-9);
    // Frame 2: alpha = 0.784 -> root = 0.784 (5, .9, 0) + 0.216 (8, .9, 2).
    EXPECT_NEAR((m.root_position[2] - (0.784 * Vec3(5, 0.9, 0) + 0.216 * Vec3(8, 0.9, 2))).norm(), 0, 1e-12);
}

TEST(Blend, TranslationsLerp) {
    Motion a = two_joint(true, 12), b = two_joint(false, 12);
    a.translation.assign(size_t(a.frames()) * 2, Vec3(0, 0.2, 0));  // b has none: zero
    Motion m = blend_transition(a, 0, b, 0, 10, PlanarTransform{});
    ASSERT_EQ(m.translation.size(), 20u);
    EXPECT_EQ(m.translation[0 * 2 + 1], Vec3(0, 0.2, 0));
    EXPECT_NEAR((m.translation[4 * 2 + 1] - Vec3(0, 0.1, 0)).norm(), 0, 1e-12);
    EXPECT_EQ(m.translation[9 * 2 + 1], Vec3(0, 0, 0));
}

TEST(Blend, BadWindowsAreInputErrors) {
    Motion a = two_joint(true, 12), b = two_joint(false, 12);
    EXPECT_THROW(blend_transition(a, 3, b, 0, 10, {}), InputError);   // a[3..12] leaves a
    EXPECT_THROW(blend_transition(a, 0, b, -1, 10, {}), InputError);
    EXPECT_THROW(blend_transition(a, 0, b, 0, 0, {}), InputError);
    Motion c = a;
    c.skeleton.joints.pop_back();
    c.rotation.resize(c.frames());
    EXPECT_THROW(blend_transition(a, 0, c, 0, 5, {}), InputError);
}
