// Relative mode holds its heading: the exact-angle choice (steer_edge) against the bin lookup,
// and course holding, on hand-made graphs whose best possible heading is known.
#include <gtest/gtest.h>

#include <cmath>

#include "mograph/detmath.hpp"
#include "mograph/error.hpp"
#include "mograph/rollout.hpp"
#include "mograph/value_iteration.hpp"
#include "hand_graphs.hpp"

using namespace mograph;

namespace {
using test::edge;
constexpr double kDeg = det::kPi / 180.0;

// One node, two self loops that walk 1 m forward and turn by +5 or -5 degrees. From a bin's
// centre both have the same reward and stay in the bin, so the bin model cannot tell them apart:
// the bin lookup takes edge 0 every time and walks in circles, whatever bin it is in.
MotionGraph wiggle() {
    MotionGraph g;
    g.nodes.resize(1);
    g.edges = {edge(0, 0, 0, 1, 5 * kDeg), edge(0, 0, 0, 1, -5 * kDeg)};
    g.rebuild_adjacency();
    return g;
}

// One node, two self loops that never turn but walk 4 deg to one side or 8 deg to the other of
// the heading: facing the target, Eq.4 always prefers the 4-deg edge, so the walk leaves at 4 deg
// unless the course is held (then it must mix in the 8-deg edge, one in three steps).
MotionGraph sideways() {
    MotionGraph g;
    g.nodes.resize(1);
    const double a = 4 * kDeg, b = -8 * kDeg;
    g.edges = {edge(0, 0, std::sin(a), std::cos(a), 0), edge(0, 0, std::sin(b), std::cos(b), 0)};
    g.rebuild_adjacency();
    return g;
}

Policy optimum(const Environment& env) { return vi_policy(env, value_iteration_relative(env)); }

RolloutResult walk(const Environment& env, const Policy& p, Steering s, double course, int steps) {
    RolloutOptions o;
    o.steering = s;
    o.course_lookahead = course;
    o.start = Pose{0, 0, det::kHalfPi};  // facing +x, the target: no turn to make first
    return rollout(env, p, parse_replay_schedule(std::to_string(steps) + ":+x"), o);
}

double error_deg(const Environment& env, const Policy& p, Steering s, double course, int steps) {
    return heading_error(walk(env, p, s, course, steps), 0.0) / kDeg;
}

double worst_reward(const RolloutResult& r) {
    double w = 1;
    for (double x : r.rewards) w = std::min(w, x);
    return w;
}

EnvOptions relative() {
    EnvOptions o;
    o.mode = StateMode::Relative;
    return o;
}
}  // namespace

TEST(Heading, ErrorIsTheAngleOfTheDisplacement) {
    RolloutResult r;
    r.poses = {{0, 0, 0}, {5, 5, 0}, {10, 0, 0}};
    EXPECT_NEAR(heading_error(r, 0.0), 0.0, 1e-15);
    EXPECT_NEAR(heading_error(r, det::kHalfPi) / kDeg, -90.0, 1e-12);
    EXPECT_NEAR(heading_error(r, 0.0, 1) / kDeg, -45.0, 1e-12);  // (5, 5) -> (10, 0)
    r.poses = {{1, 1, 0}, {1, 1, 0}};
    EXPECT_EQ(heading_error(r, 0.3), 0.0);  // no displacement
}

TEST(Heading, InterpolatedValueIsLinearBetweenBinCentres) {
    MotionGraph g = wiggle();
    Environment env(g, relative());
    Policy p = optimum(env);
    const double w = 2 * det::kPi / 16;
    auto v = [&](int b) { return std::max(p.at(b, 0), p.at(b, 1)); };
    EXPECT_DOUBLE_EQ(interpolated_value(env, p, 0, 3 * w), v(3));
    EXPECT_NEAR(interpolated_value(env, p, 0, 3.25 * w), 0.75 * v(3) + 0.25 * v(4), 1e-12);
    EXPECT_NEAR(interpolated_value(env, p, 0, -0.5 * w), 0.5 * v(15) + 0.5 * v(0), 1e-12);  // wraps
}

TEST(Heading, BinLookupCannotTellDegrees_ExactAngleHoldsTheHeading) {
    MotionGraph g = wiggle();
    Environment env(g, relative());
    Policy p = optimum(env);
    ASSERT_EQ(p.gamma, 0.9);  // vi_policy keeps the discount steer_edge needs
    RolloutResult bins = walk(env, p, Steering::Bins, 0, 400), exact = walk(env, p, Steering::ExactAngle, 0, 400);
    std::printf("+-5 deg wiggle, 400 steps: bin lookup %.2f deg, mean reward %.3f; exact angle %.2f deg, mean reward %.3f\n",
                heading_error(bins, 0) / kDeg, mean_reward(bins), heading_error(exact, 0) / kDeg, mean_reward(exact));
    for (int e : bins.edges) ASSERT_EQ(e, 0);  // circles: 72 steps a turn
    EXPECT_LT(worst_reward(bins), -0.99);
    // The exact angle alternates between the target and 5 deg off it (0, -5, 0, -5 ...: 2.5 deg
    // on average), so the walking direction never leaves 5 deg; holding the course as well
    // mixes both sides in and brings the average to the target.
    EXPECT_GE(worst_reward(exact), std::cos(5 * kDeg) - 1e-12);
    EXPECT_LE(std::fabs(heading_error(exact, 0) / kDeg), 2.5 + 1e-9);
    const double held = error_deg(env, p, Steering::ExactAngle, 3.0, 400);
    std::printf("+-5 deg wiggle, 400 steps, course held: %.2f deg\n", held);
    EXPECT_LT(std::fabs(held), 0.5);
}

TEST(Heading, CourseHoldingCancelsASidewaysBias) {
    MotionGraph g = sideways();
    Environment env(g, relative());
    Policy p = optimum(env);
    const double free = error_deg(env, p, Steering::ExactAngle, 0, 300);
    const double held = error_deg(env, p, Steering::ExactAngle, 3.0, 300);
    std::printf("4/-8 deg sideways edges, 300 m: direction only %.2f deg, course held %.2f deg\n", free, held);
    EXPECT_NEAR(std::fabs(free), 4.0, 1e-9);  // Eq.4 alone always takes the 4-deg edge
    // Held: the sideways offset stays within about a step (1 m), so over 300 m the angle is tiny.
    EXPECT_LT(std::fabs(held), 0.5);
}

TEST(Heading, BadCourseLookaheadIsAClearError) {
    MotionGraph g = wiggle();
    Environment env(g, relative());
    Policy p = optimum(env);
    RolloutOptions o;
    o.course_lookahead = -1;
    EXPECT_THROW(rollout(env, p, parse_replay_schedule("3:+x"), o), InputError);
    o.course_lookahead = NAN;
    EXPECT_THROW(rollout(env, p, parse_replay_schedule("3:+x"), o), InputError);
}
