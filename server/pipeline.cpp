#include "pipeline.hpp"

#include "mograph/json_text.hpp"
#include "mograph/environment.hpp"
#include "mograph/error.hpp"
#include "mograph/graph_build.hpp"
#include "mograph/graph_io.hpp"
#include "mograph/grid_image.hpp"
#include "mograph/motion_graph.hpp"
#include "mograph/motion_io.hpp"
#include "mograph/params_json.hpp"
#include "mograph/training_spec.hpp"
#include "mograph/policy.hpp"
#include "mograph/q_learning.hpp"
#include "mograph/rollout.hpp"
#include "mograph/schedule.hpp"
#include "mograph/synthetic.hpp"
#include "mograph/viewer_frames.hpp"

using nlohmann::json;

namespace mograph::server {

Normalized normalize_graph_params(const json& params) {
    Normalized n;
    n.value = graph_request_json(graph_request_from_json(params, &n.deprecated));
    return n;
}

Normalized normalize_policy_spec(const json& body) {
    Normalized n;
    n.value = training_spec_json(training_spec_from_json(body, &n.deprecated));
    return n;
}

// ---- training and rollouts ---------------------------------------------------------------------

static json trace_json(const EpisodeTrace& t) {
    json x = json::array(), z = json::array(), yaw = json::array();
    for (const auto& p : t.poses) { x.push_back(p.x); z.push_back(p.z); yaw.push_back(p.yaw); }
    return {{"episode", t.episode}, {"start_node", t.start_node}, {"target", t.target_angle},
            {"edges", t.edges}, {"x", x}, {"z", z}, {"yaw", yaw}, {"rewards", t.rewards}};
}

// Greedy table: contexts x nodes -> edge (what the browser replays without the Q values).
static json greedy_table(const Policy& policy, const MotionGraph& g) {
    json greedy = json::array();
    for (int c = 0; c < policy.contexts(); ++c) {
        json row = json::array();
        for (int n = 0; n < g.node_count(); ++n) row.push_back(policy.greedy_edge(g, n, c));
        greedy.push_back(row);
    }
    return greedy;
}

std::string train_policy_file(const std::string& graph_bytes, const json& spec, const Progress& progress) {
    MotionGraph g = graph_from_binary(graph_bytes, "graph");
    const TrainingSpec t = training_spec_from_json(spec);  // normalized already
    Environment env(g, t.env);
    QLearner learner(env, t.schedule, t.q);
    learner.train(progress);
    Policy policy = learner.policy();
    json out = {{"mode", mode_name(t.env.mode)},
                {"schedule", t.schedule.text()},
                {"episodes", learner.episodes_done()},
                {"steps", learner.steps_done()},
                {"q_hash", q_table_hash(policy)},
                {"greedy", greedy_table(policy, g)},
                {"learning_curve", learner.returns()},
                {"first_episode", trace_json(learner.first_episode())},
                {"last_episode", trace_json(learner.last_episode())},
                {"policy", policy_to_json(policy)}};
    return dump_json(out);
}

std::shared_ptr<const MotionGraph> load_graph_file(const std::string& graph_bytes) {
    return std::make_shared<const MotionGraph>(graph_from_binary(graph_bytes, "graph"));
}

std::string rollout_policy(const MotionGraph& g, const std::string& policy_bytes,
                           const std::string& schedule, uint64_t seed, bool frames) {
    json stored = json::parse(policy_bytes);
    Policy policy = policy_from_json(stored.at("policy"), "policy");
    Schedule replay = parse_replay_schedule(schedule);
    if (replay.segments.empty()) throw InputError("the replay schedule is empty");
    if (replay.segments[0].unit == SegmentUnit::Steps && replay.total() > 100000)
        throw InputError("a rollout is limited to 100000 steps");
    if (replay.segments[0].unit == SegmentUnit::Seconds && replay.total() > 3600)
        throw InputError("a rollout is limited to 3600 seconds");
    Environment env(g, training_spec_from_json(stored.at("request")).env);  // the one it was trained in
    RolloutOptions ro = replay_options(env, policy);
    ro.seed = seed;
    ro.max_steps = 100000;
    RolloutResult r = rollout(env, policy, replay, ro);
    if (frames) return encode_viewer_frames(rollout_motion(env, r, ro.start_node));
    json out = rollout_to_json(r);
    json segs = json::array();
    for (const auto& s : segment_stats(r, replay))
        segs.push_back({{"target", s.target}, {"steps", s.steps}, {"mean_reward", s.mean_reward},
                        {"walked_angle", s.walked_angle}, {"length", s.length}});
    out["segments"] = segs;
    out["schedule"] = replay.text();
    out["path_length"] = path_length(r);
    return dump_json(out);
}

// ---- graph building ------------------------------------------------------------------------------

// The datasets' motions, loaded with the request's options (the walker is built in).
static std::vector<Motion> load_datasets(const std::vector<DatasetInput>& datasets, const LoadOptions& lo) {
    std::vector<Motion> clips;
    for (const auto& d : datasets) {
        if (d.walker) {
            clips.push_back(make_walker());
            continue;
        }
        for (auto& m : load_motions_from_bytes(d.files, lo)) clips.push_back(std::move(m));
    }
    if (clips.empty()) throw InputError("the datasets hold no motion");
    return clips;
}

std::vector<StoredFile> build_graph_files(const std::vector<DatasetInput>& datasets, const json& params,
                                          const Progress& progress) {
    const GraphRequest request = graph_request_from_json(params);  // normalized already
    const std::vector<Motion> clips = load_datasets(datasets, request.load);
    if (progress) progress("load", 1.0);
    GraphBuildReport report;
    GridPainter grid(kGridImageSize);  // painted from the build's own grid pass
    MotionGraph g = build_motion_graph(clips, request.graph, progress, &report, &grid);
    if (g.node_count() == 0 || g.edge_count() == 0)
        throw InputError("no motion graph: " + (report.message.empty() ? std::string("no transitions survived") : report.message));

    std::vector<StoredFile> files;
    for (size_t i = 0; i < g.clips.size(); ++i)  // what the 3D view plays (viewer_frames.hpp)
        files.push_back({"clip" + std::to_string(i) + ".mgvf", encode_viewer_frames(g.clips[i])});
    files.push_back({"graph", graph_to_binary(g)});
    files.push_back({"png", encode_png(grid.image())});
    const std::vector<float>& d = grid.image().distance;  // little-endian float32, row-major
    files.push_back({"grid.f32", std::string(reinterpret_cast<const char*>(d.data()), d.size() * sizeof(float))});
    json summary = graph_summary_json(g, &report, &grid.image());
    summary["request"] = graph_request_json(request);
    json ids = json::array();
    for (const auto& d : datasets) ids.push_back(d.id);
    summary["datasets"] = ids;
    files.push_back({"json", dump_json(summary)});  // last: the commit marker
    return files;
}

}  // namespace mograph::server
