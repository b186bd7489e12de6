// The RL environment over a motion graph (seed §4.2): the character is a graph node plus a world
// pose on the ground; stepping an edge plays that edge's clip aligned to where the character
// stands; the reward is Eq.4.
//
// Headings are yaws about +Y as kinematics.hpp's yaw_of defines them (0 faces +z). An edge's
// (dx, dz) is the root's ground displacement in the heading frame of its first frame, so playing
// it from pose (x, z, yaw) moves the root by R_y(yaw) (dx, dz) and turns it by dyaw; this is what
// synthesis gets by aligning each clip (Eq.1) onto the frame it shares with the previous one.
//
// Target directions are angles from +x toward +z (schedule.hpp). With the character's yaw psi,
// the target seen in the character's heading frame has the angle rho = theta + psi (measured from
// local +x toward local +z), and after an edge rho grows by the edge's dyaw. Relative mode bins rho.
#pragma once
#include <string>
#include <vector>

#include "mograph/motion_graph.hpp"

namespace mograph {

enum class StateMode { Paper, Relative };
const char* mode_name(StateMode m);
StateMode parse_mode(const std::string& s);  // "paper" | "relative", else InputError

struct Pose {
    double x = 0, z = 0;   // root on the ground plane, metres
    double yaw = 0;        // heading about +Y, radians (0 faces +z)
};

// Eq.4: r = (v_a . v_o) / (|v_a| |v_o|) on the ground plane. A zero vector gives 0, not NaN.
double reward_eq4(double ax, double az, double ox, double oz);

// Pose after playing an edge from `p`: translate by R_y(yaw) (dx, dz), turn by dyaw.
Pose step_pose(const Pose& p, const GraphEdge& e);

// Angle of a target direction (from +x toward +z) in the heading frame of a character with yaw
// `yaw`, wrapped to [0, 2 pi).
double relative_angle(double target_angle, double yaw);

// Where an episode starts (QParams::start).
//   random: a uniformly random node, at that node's own pose in its clip (the default; every
//     existing Q-table was trained so).
//   fixed[:NODE]: always NODE, its root placed at the origin with the heading its clip has at that
//     frame (translation only: the clip is not turned). Without NODE: the first frame of the first
//     clip, which SCC pruning always removes (no edge enters a clip's frame 0), so the surviving
//     node nearest to it: the lowest (clip, frame) in the graph, i.e. clip 0's first choice frame
//     (node 0 of every graph build_motion_graph makes). This is the closest reading of the seed's
//     figures, which start every trajectory at the same place.
struct StartSpec {
    enum class Kind { Random, Fixed };
    Kind kind = Kind::Random;
    int node = -1;               // Fixed: the start node; -1 = the node nearest clip 0's first frame
    bool fixed() const { return kind == Kind::Fixed; }
};
// "random" | "fixed" | "fixed:NODE" (NODE a whole number >= 0); anything else throws InputError.
StartSpec parse_start(const std::string& text);
// Canonical text, parseable again: "random", "fixed", "fixed:12".
std::string start_text(const StartSpec& s);

// A character state to start from: a node and a world pose.
struct StartState {
    int node = 0;
    Pose pose;
};

struct EnvOptions {
    StateMode mode = StateMode::Paper;
    int bins = 16;                // relative mode: bins of the target's angle in the heading frame
    std::string reward_joint;     // "" = the root (the edge's dx, dz); else a joint of the clips
};

class Environment {
public:
    // Keeps a pointer to `g`: the graph must outlive the environment.
    // Throws InputError: a graph without nodes or edges, a node with no out-edges (naming it),
    // bins outside [2, 4096], or a reward joint the clips do not have.
    explicit Environment(const MotionGraph& g, const EnvOptions& opt = {});

    const MotionGraph& graph() const { return *g_; }
    const EnvOptions& options() const { return opt_; }
    int nodes() const { return g_->node_count(); }
    int edges() const { return g_->edge_count(); }

    // Where an episode or a rollout starting at `node` stands: the node's frame in its source
    // clip (root on the ground, root heading), or the origin facing +z when the graph has no clips.
    Pose start_pose(int node) const;
    // The node nearest the first frame of the first clip: the lowest (clip, frame) among the
    // nodes (node 0 when the graph has no clips).
    int first_clip_node() const;
    // The fixed start of `s` (s.node, or first_clip_node() when s.node < 0): the node's pose with
    // the root moved to the origin. Throws InputError for a node outside the graph. A random spec
    // gives the same as fixed (the replays of every protocol start there).
    StartState fixed_start(const StartSpec& s) const;

    // Reward joint's ground displacement over the edge in the edge's first-frame heading frame.
    double disp_x(int e) const { return ux_[e] * len_[e]; }
    double disp_z(int e) const { return uz_[e] * len_[e]; }

    // Eq.4 for playing edge e from a character with this yaw toward the world target angle.
    double reward(int e, double yaw, double target_angle) const;
    // Eq.4 with the target at angle rho in the character's heading frame.
    double reward_local(int e, double rho) const;

    Pose step(const Pose& p, int e) const { return step_pose(p, g_->edges[e]); }

    // For the learner's inner loop: the unit displacement and cos/sin of the edge's dyaw, so the
    // target's (cos rho, sin rho) can be carried along by a rotation instead of trig per step.
    double unit_x(int e) const { return ux_[e]; }
    double unit_z(int e) const { return uz_[e]; }
    double cos_dyaw(int e) const { return cd_[e]; }
    double sin_dyaw(int e) const { return sd_[e]; }

    // Relative mode: bin b covers rho in [(b - 1/2) w, (b + 1/2) w), w = 2 pi / bins.
    int bins() const { return opt_.bins; }
    int bin_of(double rho) const;
    double bin_centre(int b) const;
    // The tables below exist in relative mode only (paper mode has no bins).
    int next_bin(int b, int e) const { return next_bin_[size_t(b) * edges() + e]; }
    // Reward of edge e in bin b, computed at the bin's centre angle.
    double bin_reward(int b, int e) const { return bin_reward_[size_t(b) * edges() + e]; }

private:
    void fill_bin_tables();  // relative mode: next_bin_ and bin_reward_

    const MotionGraph* g_;
    EnvOptions opt_;
    std::vector<double> ux_, uz_, len_;        // unit displacement of the reward joint, and its length
    std::vector<double> cd_, sd_;              // cos / sin of each edge's dyaw
    std::vector<Pose> start_;
    std::vector<int> next_bin_;
    std::vector<double> bin_reward_;
};

}  // namespace mograph
