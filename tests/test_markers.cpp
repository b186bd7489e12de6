// Marker data as a Motion (markers.hpp): a synthetic marker cloud moved by known rigid motions
// must give back the known root position and yaw, and the cloud itself in the root frame; the
// pelvis rules (prefixes, missing markers, a degenerate pelvis); label matching.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "mograph/detmath.hpp"
#include "mograph/error.hpp"
#include "mograph/kinematics.hpp"
#include "mograph/markers.hpp"
#include "marker_check.hpp"

using namespace mograph;
using test::expect_fk_equals_markers;

namespace {

// A subject in its own frame (metres, Y up), facing +Z with its left hip at +X: the four pelvis
// markers are centred on the origin. Then a head, a toe and a hand.
const std::vector<std::pair<std::string, Vec3>> kBody = {
    {"Sub:LFWT", Vec3(0.12, 0, 0.08)}, {"Sub:RFWT", Vec3(-0.12, 0, 0.08)}, {"Sub:LBWT", Vec3(0.10, 0, -0.08)},
    {"Sub:RBWT", Vec3(-0.10, 0, -0.08)}, {"Sub:HEAD", Vec3(0, 0.65, 0.03)}, {"Sub:LTOE", Vec3(0.1, -0.85, 0.12)},
    {"Sub:RFIN", Vec3(-0.3, 0.05, 0.1)}};

// Rotation about +Y by theta (right-handed: +Z turns toward +X), written out here on its own.
Vec3 turn(double theta, const Vec3& b) {
    const double c = std::cos(theta), s = std::sin(theta);
    return Vec3(c * b.x() + s * b.z(), b.y(), -s * b.x() + c * b.z());
}

struct Placement {
    double yaw;
    Vec3 at;
};

MarkerMotion place(const std::vector<Placement>& frames) {
    MarkerMotion mm;
    mm.name = "rigid";
    for (const auto& [label, b] : kBody) mm.labels.push_back(label);
    for (const Placement& p : frames)
        for (const auto& [label, b] : kBody) mm.position.push_back(turn(p.yaw, b) + p.at);
    mm.filled.assign(mm.position.size(), 0);
    return mm;
}

double wrapped(double a) { return std::remainder(a, 2 * det::kPi); }  // to [-pi, pi]

}  // namespace

TEST(Markers, KnownRigidMotionGivesKnownRootAndYaw) {
    // Yaw 0 faces +Z, so the subject turned by theta faces (sin theta, cos theta): yaw theta.
    const std::vector<Placement> frames = {{0.0, Vec3(0, 0.95, 0)},          {0.7, Vec3(-1, 0.97, 2)},
                                           {2.5, Vec3(3.5, 1.0, -0.25)},     {-2.0, Vec3(0.2, 0.9, 0.1)},
                                           {3.1, Vec3(-4, 0.93, 7)},          {4.0, Vec3(1e3, 1.1, -2e3)}};
    MarkerMotion mm = place(frames);
    Motion mo = markers_to_motion(mm);
    ASSERT_EQ(mo.frames(), int(frames.size()));
    const int J = mo.joints();
    ASSERT_EQ(J, int(kBody.size()) + 1);
    EXPECT_EQ(mo.skeleton.joints[0].parent, -1);
    for (size_t f = 0; f < frames.size(); ++f) {
        SCOPED_TRACE(f);
        const double tol = 1e-12 * (1 + frames[f].at.norm());
        EXPECT_NEAR((mo.root_position[f] - frames[f].at).norm(), 0, tol);
        EXPECT_NEAR(wrapped(yaw_of(mo.rot(int(f), 0)) - frames[f].yaw), 0, tol);
        // Each marker, in the root frame, is where it sits on the body.
        for (size_t k = 0; k < kBody.size(); ++k)
            EXPECT_NEAR((mo.translation[f * J + k + 1] - kBody[k].second).norm(), 0, tol) << kBody[k].first;
    }
    expect_fk_equals_markers(mm, 1e-9);
}

TEST(Markers, FrontPelvisMarkersAloneStillGiveRootAndYaw) {
    // Without the back markers: the root is the mean of LFWT and RFWT, (0, 0, 0.08) on the body.
    MarkerMotion mm = place({{1.2, Vec3(2, 1, 3)}, {-0.4, Vec3(0, 1, 0)}});
    MarkerMotion front;
    front.labels = {mm.labels[0], mm.labels[1], mm.labels[4]};
    for (int f = 0; f < mm.frames(); ++f)
        for (int k : {0, 1, 4}) front.position.push_back(mm.at(f, k));
    Motion mo = markers_to_motion(front);
    EXPECT_NEAR((mo.root_position[0] - (turn(1.2, Vec3(0, 0, 0.08)) + Vec3(2, 1, 3))).norm(), 0, 1e-12);
    EXPECT_NEAR(wrapped(yaw_of(mo.rot(0, 0)) - 1.2), 0, 1e-12);
    EXPECT_NEAR(wrapped(yaw_of(mo.rot(1, 0)) + 0.4), 0, 1e-12);
}

TEST(Markers, DegeneratePelvisKeepsThePreviousYaw) {
    // Frame 1: all four pelvis markers on one point, so left - right vanishes; the yaw of frame 0
    // is kept, the root is still the pelvis centroid.
    MarkerMotion mm = place({{0.9, Vec3(1, 1, 1)}, {-2.5, Vec3(2, 1, 2)}, {0.3, Vec3(3, 1, 3)}});
    for (int k = 0; k < 4; ++k) mm.at(1, k) = Vec3(2, 1, 2);
    Motion mo = markers_to_motion(mm);
    EXPECT_NEAR(wrapped(yaw_of(mo.rot(0, 0)) - 0.9), 0, 1e-12);
    EXPECT_NEAR(wrapped(yaw_of(mo.rot(1, 0)) - 0.9), 0, 1e-12);
    EXPECT_NEAR((mo.root_position[1] - Vec3(2, 1, 2)).norm(), 0, 1e-15);
    EXPECT_NEAR(wrapped(yaw_of(mo.rot(2, 0)) - 0.3), 0, 1e-12);
    // A first frame without a usable pelvis starts at yaw 0.
    MarkerMotion first = mm;
    for (int k = 0; k < 4; ++k) first.at(0, k) = Vec3(5, 1, 5);
    EXPECT_NEAR(yaw_of(markers_to_motion(first).rot(0, 0)), 0, 1e-15);
}

TEST(Markers, PelvisGivesRootAndYaw) {
    // Pelvis markers (Y up, metres) of a subject at (1, 1, 2) whose left hip points to +Z:
    // forward = left x up = Z x Y = -X, so yaw = atan2(-1, 0) = -pi/2.
    MarkerMotion mm;
    mm.labels = {"Sub:LFWT", "Sub:RFWT", "Sub:LBWT", "Sub:RBWT", "HEAD"};
    mm.position = {Vec3(0.9, 1, 2.1), Vec3(0.9, 1, 1.9), Vec3(1.1, 1, 2.1), Vec3(1.1, 1, 1.9), Vec3(1, 1.7, 2)};
    mm.filled.assign(5, 0);
    Motion mo = markers_to_motion(mm);
    EXPECT_NEAR((mo.root_position[0] - Vec3(1, 1, 2)).norm(), 0, 1e-15);
    EXPECT_NEAR(yaw_of(mo.rot(0, 0)), -M_PI / 2, 1e-12);
    EXPECT_EQ(mo.skeleton.joints[1].name, "Sub:LFWT");
    EXPECT_EQ(mo.skeleton.joints[5].parent, 0);
    // Head 0.7 m above the root: in the root frame too (yaw leaves Y alone).
    EXPECT_NEAR((mo.translation[5] - Vec3(0, 0.7, 0)).norm(), 0, 1e-12);
    // The front markers are ahead of the root (root-frame +Z is forward).
    EXPECT_GT(mo.translation[1].z(), 0.05);
    EXPECT_LT(mo.translation[3].z(), -0.05);
    expect_fk_equals_markers(mm, 1e-12);
}

TEST(Markers, BaseNameAndFind) {
    EXPECT_EQ(marker_base_name("Male:LFWT"), "LFWT");
    EXPECT_EQ(marker_base_name("a:b:RANK"), "RANK");
    EXPECT_EQ(marker_base_name("C7"), "C7");
    MarkerMotion mm;
    mm.labels = {"x", "male:lank", "LANK"};
    EXPECT_EQ(find_marker(mm, "LANK"), 1);
    EXPECT_EQ(find_marker(mm, "RANK"), -1);
}

TEST(Markers, NoPelvisUsesCentroidOfAllMarkers) {
    MarkerMotion mm;
    mm.labels = {"A", "B"};
    mm.position = {Vec3(0, 0, 0), Vec3(2, 4, 6)};
    mm.filled.assign(2, 0);
    Motion mo = markers_to_motion(mm);
    EXPECT_NEAR((mo.root_position[0] - Vec3(1, 2, 3)).norm(), 0, 1e-15);
    EXPECT_NEAR(yaw_of(mo.rot(0, 0)), 0, 1e-15);
    EXPECT_THROW(markers_to_motion(MarkerMotion{}), InputError);
    mm.position[1].x() = std::nan("");
    EXPECT_THROW(markers_to_motion(mm), InputError);
}
