// Tabular Q-learning over the motion graph, exactly the seed's §3.1:
//   Q(s,a) <- (1 - mu) Q(s,a) + mu [ r(s,a,s') + gamma max_a' Q(s',a') ]
// with epsilon-greedy exploration, Q = 0 at the start, episodes x max steps from random start
// nodes. The step limit is a truncation, not a terminal state, so the last step still
// bootstraps from max Q(s'). With gamma_per_second the discount of an edge is gamma^duration
// (its clip's length in seconds), so long and short clips are discounted fairly.
//
// Defaults (the seed gives no values), per state model unless set:
//   relative mode: mu = 1, epsilon = 0.5. Its MDP is deterministic (bin-centre rewards, next bin
//     from dyaw), so the full step mu = 1 is the exact Bellman backup (asynchronous value
//     iteration) and needs no averaging; Q-learning is off-policy, so heavy exploration only
//     widens coverage. Measured: gap to value iteration <= 0.02 on the walker and the CMU walks.
//   paper mode: mu = 0.1, epsilon = 0.1, the textbook values: the reward of a state-action pair
//     varies with the heading, which the state does not hold, so Q must average (small mu).
//   both: gamma = 0.9 per step: horizon 1/(1 - gamma) = 10 steps, about 5-10 s of walking, long
//     enough to plan a turn and short enough for 50-step episodes.
// Ties in the argmax while training go to a uniformly random edge among the tied ones (drawn
// from the Rng: with Q = 0 everywhere at the start, "lowest index" would walk the same edge every
// time); the extracted policy breaks ties toward the lowest edge index.
//
// Paper mode: state (node, direction index); the reward (Eq.4) uses the character's true world
// heading, which is not in the state (as in the seed). Relative mode: state (node, bin of the
// target's angle in the heading frame); reward and next bin come from the bin's centre, so the
// learned MDP is deterministic.
// Start of an episode (QParams::start, environment.hpp's StartSpec):
//   random (default): a random node at its own pose in its clip; in relative mode also a uniformly
//     random bin (one policy serves every direction), the start heading set to match the bin.
//   fixed: always the fixed start state (Environment::fixed_start); in relative mode its bin is
//     the one the schedule's direction falls in from that heading, so the Q-table then depends on
//     the schedule as in paper mode. No random draw is spent on the start.
#pragma once
#include <cstdint>
#include <vector>

#include "mograph/environment.hpp"
#include "mograph/policy.hpp"
#include "mograph/progress.hpp"
#include "mograph/rng.hpp"
#include "mograph/schedule.hpp"

namespace mograph {

struct QParams {
    int max_steps = 50;
    double mu = -1;              // learning rate; < 0 = the mode's default (above)
    double gamma = 0.9;          // discount per step (or per second, below)
    double epsilon = -1;         // exploration rate; < 0 = the mode's default (above)
    bool gamma_per_second = false;
    uint64_t seed = 1;
    StartSpec start;             // random (default) or fixed[:NODE]
};

// One episode as it was played: poses[0] is the start, poses[i+1] the pose after edges[i].
struct EpisodeTrace {
    long episode = -1;           // 0-based
    int start_node = -1;
    double target_angle = 0;     // world direction (from +x toward +z)
    int start_bin = -1;          // relative mode: the bin of the first step
    std::vector<int> edges;
    std::vector<Pose> poses;
    std::vector<double> rewards;
};

// The parameters with the mode's defaults filled in for mu and epsilon.
QParams resolved(const QParams& p, StateMode mode);

// Throws InputError for parameters out of range (mu, gamma, epsilon, max_steps) or an empty
// schedule; the Environment already refused dead ends.
void check_q_params(const QParams& p);

class QLearner {
public:
    // `training` counts episodes (parse_training_schedule / training_preset). Keeps a pointer to
    // `env`, which must outlive the learner.
    QLearner(const Environment& env, const Schedule& training, const QParams& p = {});

    // Runs up to n more episodes; returns how many ran. Calls progress("train", fraction) now
    // and then (and at the end of the call).
    long train_some(long n, const Progress& progress = {});
    void train(const Progress& progress = {}) { train_some(total_episodes(), progress); }
    bool done() const { return episode_ >= total_; }
    long episodes_done() const { return episode_; }
    long total_episodes() const { return total_; }
    long steps_done() const { return steps_; }

    const std::vector<double>& q() const { return q_; }
    int contexts() const { return contexts_; }
    // Undiscounted sum of rewards per finished episode: the learning curve.
    const std::vector<double>& returns() const { return returns_; }
    const EpisodeTrace& first_episode() const { return first_; }
    const EpisodeTrace& last_episode() const { return last_; }

    Policy policy() const;

private:
    // One episode of Q-learning; Record: also into *trace (the first and the last episode). Two
    // functions, so that the one that runs every episode holds no trace code: V8 optimizes it
    // while the browser's first training runs, and the smaller it is, the sooner that is done.
    template <bool Record>
    void run_episode(EpisodeTrace* trace);
    int choose(int node, int ctx);
    // The episode's start node, pose and context (draws from the Rng for random starts only).
    void start_episode(double theta, int seg, int& node, Pose& pose, int& ctx);

    const Environment* env_;
    Schedule schedule_;
    QParams p_;
    Rng rng_;
    int contexts_ = 0;
    std::vector<double> q_;
    std::vector<double> discount_;   // per edge: gamma or gamma^duration
    std::vector<int> seg_ctx_;       // per schedule segment: its direction index
    StartState fixed_;               // fixed starts: where every episode begins
    long episode_ = 0, total_ = 0, steps_ = 0;
    std::vector<double> returns_;
    EpisodeTrace first_, last_;
};

}  // namespace mograph
