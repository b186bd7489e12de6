// The policy replay that rollout, export-bvh and export-gltf share (defined in cmd_rollout.cpp):
// its arguments and options, and the replayed result.
#pragma once
#include <memory>
#include <string>

#include "commands.hpp"
#include "mograph/rollout.hpp"

namespace mograph::cli {

struct RolloutArgs {
    std::string graph, policy, schedule, out, start, steering = "exact";
    double course = 3.0;
    int start_node = 0;
    double epsilon = 0;
    uint64_t seed = 1;
    std::string reward_joint;
};

struct Played {
    MotionGraph graph;
    RolloutResult result;
    Schedule replay;
    int start_node = 0;
};

// Loads the graph and policy, replays it under a->schedule with the options.
Played play(const RolloutArgs& a);
// GRAPH POLICY --schedule (all required) and the replay options.
void add_common(CLI::App* cmd, std::shared_ptr<RolloutArgs> a);
// The replay options alone: --start-node --start --steering --course --epsilon --seed --reward-joint.
void add_replay_options(CLI::App* cmd, std::shared_ptr<RolloutArgs> a);

}  // namespace mograph::cli
