// Viewer frames (the MGVF wire format the page and the server share): the layout checked byte by
// byte against a hand-made two-joint motion, a round trip of the walker against forward
// kinematics, and bad bytes refused with ParseError.
#include <gtest/gtest.h>

#include <cstring>

#include "mograph/error.hpp"
#include "mograph/kinematics.hpp"
#include "mograph/synthetic.hpp"
#include "mograph/viewer_frames.hpp"

using namespace mograph;

TEST(ViewerFrames, LayoutByHand) {
    // Two joints, one frame: root at (1, 2, 3), child 0.5 m up.
    Motion m;
    m.name = "tiny";
    m.fps = 25;
    m.skeleton.joints = {Joint{"root", -1, Vec3::Zero(), {}, false}, Joint{"up", 0, Vec3(0, 0.5, 0), {}, false}};
    m.root_position = {Vec3(1, 2, 3)};
    m.rotation = {Quat::Identity(), Quat::Identity()};
    std::string b = encode_viewer_frames(m);
    ASSERT_EQ(b.size(), 4u + 4 + 4 + 4 + 4 + 4 + 2 * 4 + 2 * 3 * 4 + (1 + 4) + (1 + 2));
    EXPECT_EQ(b.substr(0, 4), "MGVF");
    auto u32 = [&](size_t at) { uint32_t v; std::memcpy(&v, b.data() + at, 4); return v; };
    auto f32 = [&](size_t at) { float v; std::memcpy(&v, b.data() + at, 4); return v; };
    EXPECT_EQ(u32(4), 1u);   // version
    EXPECT_EQ(u32(8), 2u);   // joints
    EXPECT_EQ(u32(12), 1u);  // frames
    EXPECT_EQ(f32(16), 25.f);
    EXPECT_EQ(u32(20), 0u);  // flags: not markers
    EXPECT_EQ(int32_t(u32(24)), -1);
    EXPECT_EQ(int32_t(u32(28)), 0);
    const float want[6] = {1, 2, 3, 1, 2.5f, 3};
    for (int i = 0; i < 6; ++i) EXPECT_EQ(f32(32 + 4 * i), want[i]) << i;
    EXPECT_EQ(b[56], 4);
    EXPECT_EQ(b.substr(57, 4), "root");
    ViewerFrames v = decode_viewer_frames(b);
    EXPECT_EQ(v.joints, 2);
    EXPECT_EQ(v.names[1], "up");
    EXPECT_FLOAT_EQ(v.xyz[4], 2.5f);
}

TEST(ViewerFrames, RoundTripWalkerAndRejectBadBytes) {
    Motion w = make_walker();
    std::string b = encode_viewer_frames(w);
    ViewerFrames v = decode_viewer_frames(b);
    ASSERT_EQ(v.frames, w.frames());
    ASSERT_EQ(v.joints, w.joints());
    std::vector<Vec3> p = forward_kinematics(w, 100);
    for (int j = 0; j < w.joints(); ++j)
        for (int k = 0; k < 3; ++k) EXPECT_EQ(v.xyz[(size_t(100) * w.joints() + j) * 3 + k], float(p[j][k]));
    EXPECT_THROW(decode_viewer_frames("MGVX"), ParseError);
    for (size_t cut : {size_t(3), size_t(10), size_t(30), b.size() / 2, b.size() - 1})
        EXPECT_THROW(decode_viewer_frames(b.substr(0, cut)), ParseError) << cut;
    std::string huge = b;
    uint32_t frames = 0x7fffffff;
    std::memcpy(huge.data() + 12, &frames, 4);  // a header asking for far more than the bytes hold
    EXPECT_THROW(decode_viewer_frames(huge), ParseError);
}
