// Rollout: play a policy under a replay schedule (seed §4.4): at each step pick the greedy (or
// epsilon-greedy) edge for the current target direction, move the character, score it with Eq.4.
// The edge path then becomes motion through synthesize() (synthesis.hpp).
#pragma once
#include <cstdint>
#include <optional>
#include <vector>

#include <nlohmann/json.hpp>

#include "mograph/environment.hpp"
#include "mograph/policy.hpp"
#include "mograph/schedule.hpp"
#include "mograph/synthesis.hpp"

namespace mograph {

// How a relative-mode policy is asked for the next edge (paper mode always looks up its table).
enum class Steering {
    Bins,        // greedy in the bin of the true heading (Policy::greedy_edge): drifts by up to half a bin
    ExactAngle,  // steer_edge() at the exact angle (policy.hpp): feels every degree
};

struct RolloutOptions {
    int start_node = 0;
    std::optional<Pose> start;    // default: the start node's own pose (Environment::start_pose)
    double epsilon = 0;           // 0 = greedy
    uint64_t seed = 1;            // for epsilon > 0
    long max_steps = 1000000;     // a seconds schedule over zero-length edges would never end
    // Relative mode only. Steering, and the course: with course_lookahead > 0 each replay segment
    // holds a course, the line in the asked direction through the pose where the character first
    // walks within 30 deg of it (after the turn onto the new direction), and the policy is asked
    // for the direction toward the point course_lookahead metres ahead on that line (pure
    // pursuit), so sideways drift is steered back instead of adding up. Eq.4 still scores every
    // step against the asked direction itself.
    Steering steering = Steering::ExactAngle;
    double course_lookahead = 3.0;  // metres, about two seconds of walking; 0 = direction only
};

struct RolloutResult {
    std::vector<int> edges;
    std::vector<Pose> poses;      // steps + 1: poses[0] is the start, poses[i+1] after edges[i]
    std::vector<double> rewards;  // Eq.4 with the character's true heading, per step
    std::vector<int> segment;     // replay segment of each step
    std::vector<double> target;   // target angle of each step (from +x toward +z)
    double duration = 0;          // seconds of motion
    int steps() const { return int(edges.size()); }
};

// Throws InputError: the policy does not fit the graph or the environment's mode/bins, a paper
// policy asked for a direction it was not trained on, a start node outside the graph, a dead-end
// node on the way (naming it), or a replay that does not end within max_steps.
// Where a replay of `p` starts when nobody says otherwise (the page, the server): at the fixed
// start state when p was trained from fixed starts (Policy::start, Environment::fixed_start),
// else at node 0's own pose in its clip. The session and the server both replay from here.
RolloutOptions replay_options(const Environment& env, const Policy& p);

RolloutResult rollout(const Environment& env, const Policy& policy, const Schedule& replay,
                      const RolloutOptions& opt = {});

// Per replay segment: mean reward, and the direction actually walked: the angle (from +x toward
// +z) of the displacement over the segment's second half, after the turn toward the new target.
struct SegmentStats {
    double target = 0;
    int steps = 0;
    double mean_reward = 0;
    double walked_angle = 0;
    double length = 0;            // path length of the segment (metres)
};
std::vector<SegmentStats> segment_stats(const RolloutResult& r, const Schedule& replay);

double path_length(const RolloutResult& r);
// Signed angle from `target` to the direction of the displacement poses[from] -> poses.back()
// (radians in (-pi, pi], from +x toward +z; 0 when the character did not move).
double heading_error(const RolloutResult& r, double target, int from = 0);
double mean_reward(const RolloutResult& r);
// Signed difference b - a wrapped to (-pi, pi].
double angle_difference(double a, double b);

// The synthesized world motion of a rollout (synthesize(), synthesis.hpp), placed so that its
// start pose is the rollout's poses[0]. Throws InputError when the graph has no clips. `trace`
// (optional) gets synthesize()'s trace, e.g. where each edge starts in the output.
Motion rollout_motion(const Environment& env, const RolloutResult& r, int start_node,
                      SynthesisTrace* trace = nullptr);

// The root frame by frame along an edge path that starts at `start` (for figures: edges drawn as
// the curves they walk, not as chords). step_of_point (optional) gets, per returned pose, the
// index of the edge it lies on. Without clips the poses at the edge ends are returned.
std::vector<Pose> dense_path(const Environment& env, const Pose& start, const std::vector<int>& edges,
                             std::vector<int>* step_of_point = nullptr);

// {edges, x, z, yaw, rewards, segment, target, duration, mean_reward}
nlohmann::json rollout_to_json(const RolloutResult& r);

}  // namespace mograph
