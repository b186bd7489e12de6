// Eq.1: PlanarTransform conventions and the closed-form alignment.
#include <gtest/gtest.h>

#include <vector>

#include "mograph/alignment.hpp"
#include "mograph/detmath.hpp"
#include "mograph/kinematics.hpp"
#include "mograph/rng.hpp"

using namespace mograph;

namespace {

std::vector<double> random_cloud(Rng& rng, int n) {
    std::vector<double> v(3 * size_t(n));
    for (auto& x : v) x = 4.0 * rng.uniform() - 2.0;
    return v;
}

// Move every point by a rotation about +Y (kinematics' yaw_rotation, independent of
// PlanarTransform::apply) and a ground translation.
std::vector<double> move(const std::vector<double>& q, double theta, double x0, double z0) {
    const Quat r = yaw_rotation(theta);
    std::vector<double> p(q.size());
    for (size_t i = 0; i < q.size(); i += 3) {
        const Vec3 v = r * Vec3(q[i], q[i + 1], q[i + 2]);
        p[i] = v.x() + x0;
        p[i + 1] = v.y();
        p[i + 2] = v.z() + z0;
    }
    return p;
}

}  // namespace

TEST(PlanarTransform, ApplyByHand) {
    // theta = 90 degrees: x = z' + x0, z = -x' + z0.
    const PlanarTransform t{det::kHalfPi, 1.0, 2.0};
    const Vec3 p = t.apply(Vec3(1, 5, 0));
    EXPECT_NEAR(p.x(), 1.0, 1e-15);
    EXPECT_NEAR(p.y(), 5.0, 1e-15);
    EXPECT_NEAR(p.z(), 1.0, 1e-15);
    const Vec3 p2 = t.apply(Vec3(0, 0, 3));
    EXPECT_NEAR(p2.x(), 4.0, 1e-15);
    EXPECT_NEAR(p2.z(), 2.0, 1e-15);
    // the same as yaw_rotation: +Z (facing) turns toward +X
    const Vec3 f = yaw_rotation(det::kHalfPi) * Vec3(0, 0, 1);
    EXPECT_NEAR(f.x(), 1.0, 1e-15);
    // a root orientation turns by theta
    const Quat q = yaw_rotation(0.3);
    EXPECT_NEAR(yaw_of(t.apply(q)), 0.3 + det::kHalfPi, 1e-12);
}

TEST(PlanarTransform, ComposeAndInverse) {
    const PlanarTransform a{0.7, 1.5, -2.0}, b{-2.9, 0.25, 3.0};
    const Vec3 q(0.3, 1.1, -0.8);
    const Vec3 ab = a.compose(b).apply(q), ref = a.apply(b.apply(q));
    EXPECT_NEAR((ab - ref).norm(), 0.0, 1e-12);
    const Vec3 back = a.inverse().apply(a.apply(q));
    EXPECT_NEAR((back - q).norm(), 0.0, 1e-12);
    const PlanarTransform id = b.compose(b.inverse());
    EXPECT_NEAR(id.theta, 0.0, 1e-12);
    EXPECT_NEAR(id.x0, 0.0, 1e-12);
    EXPECT_NEAR(id.z0, 0.0, 1e-12);
}

TEST(Align, RecoversKnownTransformInAllFourQuadrants) {
    Rng rng(7);
    const int n = 60;
    std::vector<double> w(n);
    for (auto& x : w) x = 0.5 + 1.5 * rng.uniform();
    for (double theta : {0.4, 2.3, -2.6, -0.9, 3.1, 0.0}) {
        const auto q = random_cloud(rng, n);
        const double x0 = 3.0 * rng.uniform() - 1.5, z0 = 3.0 * rng.uniform() - 1.5;
        const auto p = move(q, theta, x0, z0);
        const PlanarTransform t = align(p.data(), q.data(), w.data(), n);
        EXPECT_NEAR(t.theta, theta, 1e-9);
        EXPECT_NEAR(t.x0, x0, 1e-9);
        EXPECT_NEAR(t.z0, z0, 1e-9);
        EXPECT_NEAR(aligned_distance(p.data(), q.data(), w.data(), n, t), 0.0, 1e-18);

        // float overload: same answer to float precision
        std::vector<float> pf(p.begin(), p.end()), qf(q.begin(), q.end()), wf(w.begin(), w.end());
        const PlanarTransform tf = align(pf.data(), qf.data(), wf.data(), n);
        EXPECT_NEAR(tf.theta, theta, 1e-5);
        EXPECT_NEAR(tf.x0, x0, 1e-5);
        EXPECT_NEAR(tf.z0, z0, 1e-5);
        EXPECT_NEAR(aligned_distance(pf.data(), qf.data(), wf.data(), n, tf), 0.0, 1e-8);
    }
}

TEST(Align, NoisyCloudIsALocalOptimum) {
    // Eq.1 minimises the weighted residual: nudging any parameter makes it larger.
    Rng rng(11);
    const int n = 40;
    const auto q = random_cloud(rng, n);
    auto p = move(q, 1.2, 0.5, -0.3);
    for (auto& x : p) x += 0.1 * (rng.uniform() - 0.5);
    std::vector<double> w(n);
    for (auto& x : w) x = 0.2 + rng.uniform();
    const PlanarTransform t = align(p.data(), q.data(), w.data(), n);
    const double best = aligned_distance(p.data(), q.data(), w.data(), n, t);
    EXPECT_GT(best, 0.0);
    for (double eps : {1e-3, -1e-3}) {
        for (int k = 0; k < 3; ++k) {
            PlanarTransform u = t;
            (k == 0 ? u.theta : k == 1 ? u.x0 : u.z0) += eps;
            EXPECT_GT(aligned_distance(p.data(), q.data(), w.data(), n, u), best);
        }
    }
    EXPECT_NEAR(t.theta, 1.2, 0.05);
}

TEST(Align, ZeroWeightsIgnorePoints) {
    Rng rng(3);
    const int n = 20;
    const auto q = random_cloud(rng, n);
    auto p = move(q, -1.0, 0.2, 0.1);
    std::vector<double> w(n, 1.0);
    for (int i = 0; i < 5; ++i) {  // five wild outliers with weight 0
        p[3 * i] += 10.0;
        p[3 * i + 2] -= 7.0;
        w[i] = 0.0;
    }
    const PlanarTransform t = align(p.data(), q.data(), w.data(), n);
    EXPECT_NEAR(t.theta, -1.0, 1e-9);
    EXPECT_NEAR(t.x0, 0.2, 1e-9);
    EXPECT_NEAR(t.z0, 0.1, 1e-9);
    // null weights = all 1: the outliers now pull the solution away
    const PlanarTransform u = align(p.data(), q.data(), static_cast<const double*>(nullptr), n);
    EXPECT_GT(std::abs(u.x0 - 0.2) + std::abs(u.z0 - 0.1), 0.5);
}

TEST(Align, SumsGiveTheSameTransform) {
    // eq1_transform from hand-made sums: two points, q = {(1,0,0), (-1,0,0)}, p = q rotated by
    // 90 degrees = {(0,0,-1), (0,0,1)}. Sums: w = 2, all centroid sums 0, dot = 0,
    // cross = sum (x z' - x' z) = (0*0 - 1*(-1)) + (0*0 - (-1)*1) = 2 -> theta = atan2(2, 0) = pi/2.
    AlignmentSums s;
    s.w = 2;
    s.cross = 2;
    const PlanarTransform t = eq1_transform(s);
    EXPECT_NEAR(t.theta, det::kHalfPi, 1e-15);
    const double q[6] = {1, 0, 0, -1, 0, 0}, p[6] = {0, 0, -1, 0, 0, 1};
    const PlanarTransform a = align(p, q, static_cast<const double*>(nullptr), 2);
    EXPECT_NEAR(a.theta, det::kHalfPi, 1e-15);
    EXPECT_NEAR(a.x0, 0.0, 1e-15);
    EXPECT_NEAR(a.z0, 0.0, 1e-15);
}
