// mograph train GRAPH: Q-learning over a motion graph (file, or `walker` for the built-in walker's
// graph with default parameters), written as a policy JSON.
#include <cstdio>
#include <iostream>

#include "commands.hpp"
#include "mograph/json_text.hpp"
#include "mograph/detmath.hpp"
#include "mograph/error.hpp"
#include "mograph/file_io.hpp"
#include "mograph/graph_build.hpp"
#include "mograph/graph_io.hpp"
#include "mograph/motion_io.hpp"
#include "mograph/q_learning.hpp"
#include "mograph/synthetic.hpp"

namespace mograph::cli {

// GRAPH argument shared by synthesize, train, rollout and export-bvh: a graph file (JSON or
// binary), "walker" = the built-in walker's graph with default parameters, or one motion file
// (BVH, C3D: markers as a skeleton rooted at the pelvis, glTF, FBX) whose graph is built with defaults.
MotionGraph load_graph_argument(const std::string& arg, ProgressBar* bar) {
    Progress p;
    if (bar) p = [bar](const std::string& s, double f) { (*bar)(s, f); };
    const std::string who = base_name(arg);
    if (arg == "walker") {
        MotionGraph g = build_motion_graph({make_walker()}, GraphParams{}, p);
        if (bar) bar->done();
        return g;
    }
    std::string bytes = read_file(arg);
    const FileFormat f = detect_format(arg, bytes);
    if (f == FileFormat::Unknown) return graph_from_bytes(bytes, who);  // .json, .bin: a graph file
    std::vector<Motion> clips = load_motions_from_bytes({{arg, std::move(bytes)}});
    GraphBuildReport r;
    MotionGraph g = in_stage(who, "graph build", [&] { return build_motion_graph(clips, GraphParams{}, p, &r); });
    if (bar) bar->done();
    if (!r.message.empty()) throw InputError(who + ": empty graph: " + r.message);
    return g;
}

namespace {

struct TrainArgs {
    std::string graph, schedule, preset, mode = "paper", out, reward_joint, start = "random";
    uint64_t seed = 1;
    long episodes = 0;
    CLI::Option* episodes_opt = nullptr;  // given at all? (--episodes 0 is an error, not "unset")
    QParams q;
    int bins = 16;
    bool quiet = false;
};

void run_train(const TrainArgs& a) {
    if (!a.schedule.empty() && !a.preset.empty()) throw InputError("give --schedule or --preset, not both");
    Schedule s = !a.schedule.empty() ? parse_training_schedule(a.schedule) : training_preset(a.preset.empty() ? "exp1" : a.preset);
    if (a.episodes_opt && a.episodes_opt->count() > 0) s = scaled_to(s, a.episodes);
    ProgressBar bar(!a.quiet);
    MotionGraph g = load_graph_argument(a.graph, &bar);
    EnvOptions eo;
    eo.mode = parse_mode(a.mode);
    eo.bins = a.bins;
    eo.reward_joint = a.reward_joint;
    Environment env(g, eo);
    QParams q = a.q;
    q.seed = a.seed;
    q.start = parse_start(a.start);
    QLearner learner(env, s, q);
    double t0 = now_seconds();
    while (!learner.done()) learner.train_some(std::max<long>(1, learner.total_episodes() / 100), [&](const std::string& st, double f) { bar(st, f); });
    bar.done();
    double dt = now_seconds() - t0;
    Policy p = learner.policy();
    write_file_atomic(a.out, dump_json(policy_to_json(p)) + "\n");
    const auto& r = learner.returns();
    double last = 0;
    size_t w = std::min<size_t>(100, r.size());
    for (size_t i = r.size() - w; i < r.size(); ++i) last += r[i];
    std::printf("trained %ld episodes x %d steps on %d nodes / %d edges (%s mode, schedule %s) in %.3f s: "
                "%.0f episodes/s, %.2f M steps/s\n",
                learner.episodes_done(), q.max_steps, g.node_count(), g.edge_count(), a.mode.c_str(), s.text().c_str(), dt,
                dt > 0 ? learner.episodes_done() / dt : 0.0, dt > 0 ? learner.steps_done() / dt / 1e6 : 0.0);
    if (q.start.fixed()) {
        StartState st = env.fixed_start(q.start);
        std::printf("every episode started at node %d (clip %d, frame %d) at the origin, heading %.1f deg\n", st.node,
                    g.nodes[st.node].clip, g.nodes[st.node].frame, st.pose.yaw * 180.0 / det::kPi);
    }
    std::printf("mean return of the last %zu episodes: %.3f; Q-table hash %s -> %s\n", w, w ? last / w : 0.0,
                q_table_hash(p).c_str(), a.out.c_str());
}

void setup_train(CLI::App& app) {
    auto a = std::make_shared<TrainArgs>();
    auto* cmd = app.add_subcommand("train", "Q-learning (seed 3.1) over a motion graph; writes a policy JSON");
    cmd->add_option("graph", a->graph, "graph file (JSON or binary), 'walker' for the built-in walker's graph, or a BVH or C3D file (its graph with default parameters)")->required();
    cmd->add_option("--schedule", a->schedule, "training schedule, e.g. 2500:+x,2500:+z or 1000:30deg (angles from +x toward +z)");
    cmd->add_option("--preset", a->preset, "exp1, exp2-1 or exp2-2 (the seed's experiments; default exp1)");
    cmd->add_option("--mode", a->mode, "paper: state (node, direction index); relative: state (node, bin of target - heading)");
    cmd->add_option("--seed", a->seed, "random seed (same seed, same Q-table)");
    cmd->add_option("--start", a->start,
                    "where episodes start: random (a random node, the default) or fixed[:NODE] (always NODE at the "
                    "origin; default NODE: the node nearest the first frame of the first clip)");
    a->episodes_opt = cmd->add_option("--episodes", a->episodes, "scale the schedule to this many episodes");
    cmd->add_option("--steps", a->q.max_steps, "steps per episode (50)");
    cmd->add_option("--mu", a->q.mu, "learning rate (default: 1 in relative mode, 0.1 in paper mode)");
    cmd->add_option("--gamma", a->q.gamma, "discount (0.9, per step unless --gamma-per-second)");
    cmd->add_flag("--gamma-per-second", a->q.gamma_per_second, "discount an edge by gamma^duration");
    cmd->add_option("--epsilon", a->q.epsilon, "exploration rate (default: 0.5 in relative mode, 0.1 in paper mode)");
    cmd->add_option("--bins", a->bins, "relative mode: bins of the target's angle (16)");
    cmd->add_option("--reward-joint", a->reward_joint, "joint whose displacement Eq.4 scores (default the root)");
    cmd->add_flag("-q,--quiet", a->quiet, "no progress bar");
    cmd->add_option("-o,--out", a->out, "policy JSON to write")->required();
    cmd->callback([a] { run_train(*a); });
}

}  // namespace

MOGRAPH_COMMAND("train", setup_train);

}  // namespace mograph::cli
