// mograph export-gltf: the synthesized motion (a policy replayed under a schedule, exactly as
// export-bvh replays it, or a random walk through the graph), or any motion file, as an animated,
// skinned GLB
// (core/gltf_write.hpp). --positions also writes the world joint positions per frame as JSON, the
// numbers any reader of the GLB must reproduce.
#include <cstdio>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "replay.hpp"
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
    std::shared_ptr<RolloutArgs> replay = std::make_shared<RolloutArgs>();  // graph, policy, schedule, options
    std::string motion, positions;
    int random_walk = 0, clip = 0;
    bool no_body = false;
};

// The policy replayed as export-bvh replays it (cmd_rollout.cpp), or a random walk.
Motion replayed_motion(const ExportArgs& e) {
    const RolloutArgs& a = *e.replay;
    if (e.random_walk > 0) {
        ProgressBar bar;
        MotionGraph g = load_graph_argument(a.graph, &bar);
        std::vector<int> path = random_walk(g, e.random_walk, a.seed, a.start_node);
        if (path.empty()) throw InputError("the random walk took no edge");
        return synthesize(g, path);
    }
    Played p = play(a);
    Policy pol = policy_from_text(read_file(a.policy), base_name(a.policy));
    EnvOptions eo;
    eo.mode = pol.mode;
    eo.bins = pol.bins;
    Environment env(p.graph, eo);
    return rollout_motion(env, p.result, p.start_node);
}

Motion source_motion(const ExportArgs& e) {
    const RolloutArgs& a = *e.replay;
    if (!e.motion.empty()) {
        if (!a.graph.empty()) throw InputError("export-gltf: give a graph or --motion, not both");
        std::vector<Motion> clips = load_motions({e.motion});
        if (e.clip < 0 || e.clip >= int(clips.size()))
            throw InputError("--clip " + std::to_string(e.clip) + ": " + e.motion + " has " + std::to_string(clips.size()) + " clip(s)");
        return std::move(clips[size_t(e.clip)]);
    }
    if (a.graph.empty()) throw InputError("export-gltf: give a graph (with a policy and --schedule, or --random-walk N), or --motion FILE");
    bool replay = !a.policy.empty() || !a.schedule.empty();
    if (replay == (e.random_walk > 0)) throw InputError("export-gltf: give either POLICY with --schedule, or --random-walk N");
    if (replay && (a.policy.empty() || a.schedule.empty())) throw InputError("export-gltf: a policy replay needs POLICY and --schedule");
    return replayed_motion(e);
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

void run(const ExportArgs& e) {
    const std::string& out = e.replay->out;
    if (out.size() < 4 || out.compare(out.size() - 4, 4, ".glb") != 0) throw InputError("-o: write a .glb file, got '" + out + "'");
    Motion m = source_motion(e);
    GlbOptions opt;
    opt.body = !e.no_body;
    write_file_atomic(out, write_glb(m, opt));
    if (!e.positions.empty()) write_file_atomic(e.positions, positions_json(m));
    std::printf("%d frames at %g fps, %d joints -> %s\n", m.frames(), m.fps, m.joints(), out.c_str());
}

void setup_export_gltf(CLI::App& app) {
    auto e = std::make_shared<ExportArgs>();
    auto* cmd = app.add_subcommand("export-gltf", "Write the synthesized motion (policy replay as export-bvh, or a random walk), or a motion file, as an animated skinned GLB");
    cmd->add_option("graph", e->replay->graph, "graph file, or 'walker'");
    cmd->add_option("policy", e->replay->policy, "policy JSON from mograph train (with --schedule)");
    cmd->add_option("--schedule", e->replay->schedule, "replay schedule by steps (10:+x,10:+z) or seconds (5s:+x,5s:+z)");
    add_replay_options(cmd, e->replay);  // the same replay as export-bvh; --seed and --start-node also steer --random-walk
    cmd->add_option("--random-walk", e->random_walk, "instead of a policy: walk this many random edges");
    cmd->add_option("--motion", e->motion, "instead of a graph: a motion file (BVH, C3D, glTF, FBX) to convert");
    cmd->add_option("--clip", e->clip, "with --motion: which clip of the file (0)");
    cmd->add_flag("--no-body", e->no_body, "the skeleton only, without the skinned capsule body");
    cmd->add_option("--positions", e->positions, "also write the world joint positions per frame as JSON");
    cmd->add_option("-o,--out", e->replay->out, "GLB file to write")->required();
    cmd->callback([e] { run(*e); });
}

}  // namespace
MOGRAPH_COMMAND("export-gltf", setup_export_gltf);
}  // namespace mograph::cli
