// markers_to_motion's contract, checked on any marker data: forward kinematics of the Motion
// gives every marker back, and the root rotation is a pure yaw.
#pragma once
#include <gtest/gtest.h>

#include <algorithm>

#include "mograph/kinematics.hpp"
#include "mograph/markers.hpp"

namespace mograph::test {

inline void expect_fk_equals_markers(const MarkerMotion& mm, double tol) {
    Motion mo = markers_to_motion(mm);
    ASSERT_EQ(mo.frames(), mm.frames());
    ASSERT_EQ(mo.joints(), mm.markers() + 1);
    double worst = 0;
    for (int f = 0; f < mm.frames(); ++f) {
        auto p = forward_kinematics(mo, f);
        for (int k = 0; k < mm.markers(); ++k) worst = std::max(worst, (p[k + 1] - mm.at(f, k)).norm());
        // The root rotation is a pure yaw.
        Vec3 up = mo.rot(f, 0) * Vec3::UnitY();
        ASSERT_NEAR((up - Vec3::UnitY()).norm(), 0, 1e-12);
    }
    EXPECT_LT(worst, tol);
}

// Parsing must give a ParseError naming the file and a byte offset, never anything else.

}  // namespace mograph::test
