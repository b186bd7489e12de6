#include <gtest/gtest.h>

#include <cmath>

#include "mograph/detmath.hpp"
#include "mograph/environment.hpp"
#include "mograph/error.hpp"
#include "mograph/graph_build.hpp"
#include "mograph/kinematics.hpp"
#include "mograph/schedule.hpp"
#include "mograph/synthesis.hpp"
#include "mograph/synthetic.hpp"
#include "hand_graphs.hpp"

using namespace mograph;

namespace {
using test::edge;
MotionGraph ring() {  // 2 nodes, a straight edge and a left/right turning one each way
    MotionGraph g;
    g.nodes.resize(2);
    g.edges = {edge(0, 1, 0, 1, 0), edge(1, 0, 0, 1, det::kHalfPi), edge(1, 0, 0, 1, -det::kHalfPi)};
    g.rebuild_adjacency();
    return g;
}
}  // namespace

TEST(Environment, Eq4IsTheCosine_ZeroGivesZero) {
    EXPECT_DOUBLE_EQ(reward_eq4(1, 0, 1, 0), 1.0);
    EXPECT_DOUBLE_EQ(reward_eq4(2, 0, 0, 5), 0.0);
    EXPECT_DOUBLE_EQ(reward_eq4(-3, 0, 1, 0), -1.0);
    EXPECT_NEAR(reward_eq4(1, 1, 1, 0), std::sqrt(0.5), 1e-15);
    EXPECT_EQ(reward_eq4(0, 0, 1, 0), 0.0);
    EXPECT_FALSE(std::isnan(reward_eq4(0, 0, 0, 0)));
}

TEST(Environment, StepRotatesTheEdgeByTheHeading) {
    GraphEdge fwd = edge(0, 0, 0, 2, 0.25);
    Pose p{1, 1, det::kHalfPi};  // yaw +90 deg about +Y: forward (+z local) points to world +x
    Pose q = step_pose(p, fwd);
    EXPECT_NEAR(q.x, 3, 1e-15);
    EXPECT_NEAR(q.z, 1, 1e-15);
    EXPECT_NEAR(q.yaw, det::kHalfPi + 0.25, 1e-15);
    GraphEdge side = edge(0, 0, 1, 0, 0);  // local +x at yaw 90 deg -> world -z
    q = step_pose(p, side);
    EXPECT_NEAR(q.x, 1, 1e-15);
    EXPECT_NEAR(q.z, 0, 1e-15);
}

TEST(Environment, RewardUsesWorldHeading) {
    MotionGraph g = ring();
    Environment env(g);
    // Facing +z (yaw 0) and walking forward: +z target gives 1, +x gives 0, -z gives -1.
    EXPECT_NEAR(env.reward(0, 0.0, parse_direction("+z")), 1, 1e-15);
    EXPECT_NEAR(env.reward(0, 0.0, parse_direction("+x")), 0, 1e-15);
    EXPECT_NEAR(env.reward(0, 0.0, parse_direction("-z")), -1, 1e-15);
    // Facing +x (yaw 90 deg): forward is +x.
    EXPECT_NEAR(env.reward(0, det::kHalfPi, parse_direction("+x")), 1, 1e-15);
    EXPECT_NEAR(env.reward(0, det::kHalfPi, parse_direction("45deg")), std::sqrt(0.5), 1e-15);
}

TEST(Environment, RelativeBinsFollowTheYawChange) {
    MotionGraph g = ring();
    EnvOptions o;
    o.mode = StateMode::Relative;
    o.bins = 4;
    Environment env(g, o);
    EXPECT_EQ(env.bin_of(0.1), 0);
    EXPECT_EQ(env.bin_of(det::kHalfPi - 0.1), 1);
    EXPECT_EQ(env.bin_of(-0.1), 0);
    EXPECT_EQ(env.bin_of(2 * det::kPi - 0.9), 3);
    // Bin 1 = target straight ahead (rho = 90 deg): forward edge has reward 1, stays in bin 1.
    EXPECT_NEAR(env.bin_reward(1, 0), 1, 1e-15);
    EXPECT_EQ(env.next_bin(1, 0), 1);
    EXPECT_EQ(env.next_bin(1, 1), 2);   // turning by +90 deg moves the target by +90 deg
    EXPECT_EQ(env.next_bin(1, 2), 0);
    EXPECT_EQ(env.next_bin(0, 2), 3);
    EXPECT_NEAR(env.bin_reward(0, 0), 0, 1e-15);
    EXPECT_NEAR(env.bin_reward(3, 0), -1, 1e-15);
    // The bin model agrees with the world reward: yaw psi, target theta -> rho = theta + psi.
    double theta = parse_direction("+x"), psi = det::kHalfPi;
    EXPECT_EQ(env.bin_of(relative_angle(theta, psi)), 1);
    EXPECT_NEAR(env.reward(0, psi, theta), env.bin_reward(1, 0), 1e-15);
}

TEST(Environment, DeadEndIsAClearError) {
    MotionGraph g;
    g.nodes.resize(3);
    g.nodes[2].clip = 0;
    g.nodes[2].frame = 40;
    g.edges = {edge(0, 1, 0, 1, 0), edge(1, 0, 0, 1, 0), edge(1, 2, 0, 1, 0)};
    g.rebuild_adjacency();
    try {
        Environment env(g);
        FAIL() << "expected an InputError";
    } catch (const InputError& e) {
        std::string m = e.what();
        EXPECT_NE(m.find("node 2 (clip 0, frame 40) is a dead end"), std::string::npos) << m;
    }
    MotionGraph empty;
    EXPECT_THROW(Environment{empty}, InputError);
    MotionGraph r = ring();
    EnvOptions o;
    o.bins = 1;
    EXPECT_THROW(Environment(r, o), InputError);
    o.bins = 16;
    o.reward_joint = "lhand";
    EXPECT_THROW(Environment(r, o), InputError);  // no clips to take a joint from
}

// ---- a selectable reward joint, against the clips themselves -----------------------------------


TEST(Environment, RewardJointDisplacementMatchesTheEdgeClips) {
    MotionGraph g = build_motion_graph({make_walker()}, GraphParams{});
    ASSERT_GT(g.edge_count(), 0);
    EnvOptions o;
    o.reward_joint = "LeftHand";
    ASSERT_GE(g.clips[0].skeleton.find(o.reward_joint), 0);
    Environment hand(g, o), root(g);
    const int j = g.clips[0].skeleton.find(o.reward_joint);
    double worst = 0, differs = 0;
    int transitions = 0;
    for (int e = 0; e < g.edge_count(); ++e) {
        // Independent truth: the edge's own frames (edge_clip), joint by forward kinematics, the
        // displacement turned into the heading frame of the first frame.
        Motion c = edge_clip(g, e);
        auto p0 = forward_kinematics(c, 0), p1 = forward_kinematics(c, c.frames() - 1);
        double yaw = yaw_of(c.rot(0, 0)), wx = p1[j].x() - p0[j].x(), wz = p1[j].z() - p0[j].z();
        double lx = std::cos(yaw) * wx - std::sin(yaw) * wz, lz = std::sin(yaw) * wx + std::cos(yaw) * wz;
        worst = std::max(worst, std::hypot(lx - hand.disp_x(e), lz - hand.disp_z(e)));
        differs = std::max(differs, std::hypot(hand.disp_x(e) - root.disp_x(e), hand.disp_z(e) - root.disp_z(e)));
        transitions += g.edges[e].kind == EdgeKind::Transition;
    }
    std::printf("LeftHand displacement vs edge clips: max error %.2e m over %d edges (%d transitions); differs from the root by up to %.3f m\n",
                worst, g.edge_count(), transitions, differs);
    EXPECT_LT(worst, 1e-4);
    EXPECT_GT(differs, 0.01);  // the hand swings: its displacement is not the root's
    EXPECT_GT(transitions, 0);
}
