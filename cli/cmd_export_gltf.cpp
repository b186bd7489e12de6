// mograph export-gltf: the synthesized motion (a policy replayed under a schedule, like export-bvh,
// or a random walk through the graph), or any motion file, as an animated, skinned GLB
// (core/gltf_write.hpp). --positions also writes the world joint positions per frame as JSON, the
// numbers any reader of the GLB must reproduce.
#include <cstdio>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "mograph/error.hpp"
#include "mograph/file_io.hpp"
#include "mograph/gltf_write.hpp"
#include "mograph/kinematics.hpp"
#include "mograph/motion_io.hpp"
#include "mograph/rollout.hpp"
#include "mograph/synthesis.hpp"

namespace mograph::cli {

MotionGraph load_graph_argument(const std::string& arg, ProgressBar* bar);  // cmd_train.cpp

namespace {

struct ExportArgs {
    std::string graph, policy, schedule, motion, out, positions;
    int random_walk = 0, start_node = 0, clip = 0;
    uint64_t seed = 1;
    double epsilon = 0;
    bool no_body = false;
};

Motion replayed_motion(const ExportArgs& a) {
    ProgressBar bar;
    MotionGraph g = load_graph_argument(a.graph, &bar);
    if (a.random_walk > 0) {
        std::vector<int> path = random_walk(g, a.random_walk, a.seed, a.start_node);
        if (path.empty()) throw InputError("the random walk took no edge");
        return synthesize(g, path);
    }
    Policy pol = policy_from_text(read_file(a.policy), base_name(a.policy));
    EnvOptions eo;
    eo.mode = pol.mode;
    eo.bins = pol.bins;
    Environment env(g, eo);
    RolloutOptions ro;
    ro.start_node = a.start_node;
    ro.epsilon = a.epsilon;
    ro.seed = a.seed;
    RolloutResult r = rollout(env, pol, parse_replay_schedule(a.schedule), ro);
    return rollout_motion(env, r, a.start_node);
}

Motion source_motion(const ExportArgs& a) {
    if (!a.motion.empty()) {
        if (!a.graph.empty()) throw InputError("export-gltf: give a graph or --motion, not both");
        std::vector<Motion> clips = load_motions({a.motion});
        if (a.clip < 0 || a.clip >= int(clips.size()))
            throw InputError("--clip " + std::to_string(a.clip) + ": " + a.motion + " has " + std::to_string(clips.size()) + " clip(s)");
        return std::move(clips[size_t(a.clip)]);
    }
    if (a.graph.empty()) throw InputError("export-gltf: give a graph (with a policy and --schedule, or --random-walk N), or --motion FILE");
    bool replay = !a.policy.empty() || !a.schedule.empty();
    if (replay == (a.random_walk > 0)) throw InputError("export-gltf: give either POLICY with --schedule, or --random-walk N");
    if (replay && (a.policy.empty() || a.schedule.empty())) throw InputError("export-gltf: a policy replay needs POLICY and --schedule");
    return replayed_motion(a);
}

// Same layout as scripts/blender/blender_joints.py writes: one clip, positions frames x (joints x 3).
std::string positions_json(const Motion& m) {
    nlohmann::json clip{{"name", m.name}, {"fps", m.fps}, {"frames", m.frames()}};
    for (const auto& j : m.skeleton.joints) clip["joints"].push_back(j.name);
    nlohmann::json frames = nlohmann::json::array();
    for (int f = 0; f < m.frames(); ++f) {
        nlohmann::json row = nlohmann::json::array();
        for (const Vec3& p : forward_kinematics(m, f)) row.insert(row.end(), {p.x(), p.y(), p.z()});
        frames.push_back(std::move(row));
    }
    clip["positions"] = std::move(frames);
    return nlohmann::json{{"file", m.name}, {"clips", {clip}}}.dump() + "\n";
}

void run(const ExportArgs& a) {
    if (a.out.size() < 4 || a.out.compare(a.out.size() - 4, 4, ".glb") != 0)
        throw InputError("-o: write a .glb file, got '" + a.out + "'");
    Motion m = source_motion(a);
    GlbOptions opt;
    opt.body = !a.no_body;
    write_file_atomic(a.out, write_glb(m, opt));
    if (!a.positions.empty()) write_file_atomic(a.positions, positions_json(m));
    std::printf("%d frames at %g fps, %d joints -> %s\n", m.frames(), m.fps, m.joints(), a.out.c_str());
}

void setup_export_gltf(CLI::App& app) {
    auto a = std::make_shared<ExportArgs>();
    auto* cmd = app.add_subcommand("export-gltf", "Write the synthesized motion (policy replay or random walk), or a motion file, as an animated skinned GLB");
    cmd->add_option("graph", a->graph, "graph file, or 'walker'");
    cmd->add_option("policy", a->policy, "policy JSON from mograph train (with --schedule)");
    cmd->add_option("--schedule", a->schedule, "replay schedule by steps (10:+x,10:+z) or seconds (5s:+x,5s:+z)");
    cmd->add_option("--random-walk", a->random_walk, "instead of a policy: walk this many random edges");
    cmd->add_option("--seed", a->seed, "seed for --random-walk and --epsilon");
    cmd->add_option("--start-node", a->start_node, "node to start from (0)");
    cmd->add_option("--epsilon", a->epsilon, "explore with this probability during the replay (0 = greedy)");
    cmd->add_option("--motion", a->motion, "instead of a graph: a motion file (BVH, C3D, glTF, FBX) to convert");
    cmd->add_option("--clip", a->clip, "with --motion: which clip of the file (0)");
    cmd->add_flag("--no-body", a->no_body, "the skeleton only, without the skinned capsule body");
    cmd->add_option("--positions", a->positions, "also write the world joint positions per frame as JSON");
    cmd->add_option("-o,--out", a->out, "GLB file to write")->required();
    cmd->callback([a] { run(*a); });
}

}  // namespace
MOGRAPH_COMMAND("export-gltf", setup_export_gltf);
}  // namespace mograph::cli
