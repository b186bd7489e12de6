// mograph rollout / export-bvh: replay a policy under a schedule of directions.
#include <cstdio>

#include "commands.hpp"
#include "replay.hpp"
#include "mograph/bvh.hpp"
#include "mograph/error.hpp"
#include "mograph/file_io.hpp"
#include "mograph/rollout.hpp"
#include "mograph/svg_plot.hpp"

namespace mograph::cli {

MotionGraph load_graph_argument(const std::string& arg, ProgressBar* bar);  // cmd_train.cpp

namespace {

bool ends_with(const std::string& s, const std::string& suf) {
    return s.size() >= suf.size() && s.compare(s.size() - suf.size(), suf.size(), suf) == 0;
}

Steering parse_steering(const std::string& s) {
    if (s == "exact") return Steering::ExactAngle;
    if (s == "bins") return Steering::Bins;
    throw InputError("unknown steering '" + s + "': use exact or bins");
}

}  // namespace

Played play(const RolloutArgs& a) {
    Played p;
    ProgressBar bar;
    p.graph = load_graph_argument(a.graph, &bar);
    Policy pol = policy_from_text(read_file(a.policy), base_name(a.policy));
    EnvOptions eo;
    eo.mode = pol.mode;
    eo.bins = pol.bins;
    eo.reward_joint = a.reward_joint;
    Environment env(p.graph, eo);
    p.replay = parse_replay_schedule(a.schedule);
    RolloutOptions ro;
    ro.start_node = a.start_node;
    if (!a.start.empty()) {
        StartSpec spec = parse_start(a.start);
        if (!spec.fixed()) throw InputError("--start: a replay starts at one state: give fixed or fixed:NODE");
        StartState st = env.fixed_start(spec);
        ro.start_node = st.node;
        ro.start = st.pose;
    }
    ro.epsilon = a.epsilon;
    ro.seed = a.seed;
    ro.steering = parse_steering(a.steering);
    ro.course_lookahead = a.course;
    p.start_node = ro.start_node;
    p.result = rollout(env, pol, p.replay, ro);
    std::printf("%d steps, %.2f s of motion, mean reward %.3f, path %.2f m\n", p.result.steps(), p.result.duration,
                mean_reward(p.result), path_length(p.result));
    return p;
}

void add_common(CLI::App* cmd, std::shared_ptr<RolloutArgs> a) {
    cmd->add_option("graph", a->graph, "graph file, or 'walker'")->required();
    cmd->add_option("policy", a->policy, "policy JSON from mograph train")->required();
    cmd->add_option("--schedule", a->schedule, "replay schedule by steps (10:+x,10:+z) or seconds (5s:+x,5s:+z)")->required();
    add_replay_options(cmd, a);
}

void add_replay_options(CLI::App* cmd, std::shared_ptr<RolloutArgs> a) {
    cmd->add_option("--start-node", a->start_node, "node to start from, at its own pose in its clip (0)");
    cmd->add_option("--start", a->start, "fixed[:NODE]: start where fixed-start training episodes start (at the origin)");
    cmd->add_option("--steering", a->steering, "relative mode: exact (the exact angle, default) or bins (the bin's table row)");
    cmd->add_option("--course", a->course, "relative mode: hold each segment's course, aiming this many metres ahead (3; 0 = off)");
    cmd->add_option("--epsilon", a->epsilon, "explore with this probability (0 = greedy)");
    cmd->add_option("--seed", a->seed, "seed for --epsilon");
    cmd->add_option("--reward-joint", a->reward_joint, "joint whose displacement Eq.4 scores (default the root)");
}

namespace {

void setup_rollout(CLI::App& app) {
    auto a = std::make_shared<RolloutArgs>();
    auto* cmd = app.add_subcommand("rollout", "Replay a policy under a schedule; write the trajectory as JSON or SVG");
    add_common(cmd, a);
    cmd->add_option("-o,--out", a->out, "trajectory file: .json or .svg")->required();
    cmd->callback([a] {
        Played p = play(*a);
        if (ends_with(a->out, ".svg")) {
            std::vector<std::string> labels;
            for (const auto& s : p.replay.segments) labels.push_back(s.label);
            write_file_atomic(a->out, trajectory_svg(p.result.poses, p.result.segment, labels, "rollout " + p.replay.text()));
        } else if (ends_with(a->out, ".json")) {
            nlohmann::json j = rollout_to_json(p.result);
            j["schedule"] = p.replay.text();
            write_file_atomic(a->out, j.dump() + "\n");
        } else {
            throw InputError("-o: write a .json or an .svg file, got '" + a->out + "'");
        }
    });
}

void setup_export_bvh(CLI::App& app) {
    auto a = std::make_shared<RolloutArgs>();
    auto* cmd = app.add_subcommand("export-bvh", "Replay a policy under a schedule and write the synthesized motion as BVH");
    add_common(cmd, a);
    cmd->add_option("-o,--out", a->out, "BVH file to write")->required();
    cmd->callback([a] {
        Played p = play(*a);
        EnvOptions eo;
        Policy pol = policy_from_text(read_file(a->policy), base_name(a->policy));
        eo.mode = pol.mode;
        eo.bins = pol.bins;
        Environment env(p.graph, eo);
        Motion m = rollout_motion(env, p.result, p.start_node);
        write_file_atomic(a->out, write_bvh(m));
        std::printf("%d frames at %g fps -> %s\n", m.frames(), m.fps, a->out.c_str());
    });
}

}  // namespace

MOGRAPH_COMMAND("rollout", setup_rollout);
MOGRAPH_COMMAND("export-bvh", setup_export_bvh);

}  // namespace mograph::cli
