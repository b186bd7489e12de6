#include "pipeline.hpp"

#include "mograph/json_text.hpp"
#include "mograph/environment.hpp"
#include "mograph/error.hpp"
#include "mograph/graph_io.hpp"
#include "mograph/motion_graph.hpp"
#include "mograph/params_json.hpp"
#include "mograph/training_spec.hpp"
#include "mograph/policy.hpp"
#include "mograph/q_learning.hpp"
#include "mograph/rollout.hpp"
#include "mograph/schedule.hpp"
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

std::vector<GraphDataset> graph_datasets(std::vector<DatasetInput> inputs) {
    std::vector<GraphDataset> out;
    for (auto& d : inputs) out.push_back({std::move(d.id), d.walker, std::move(d.files)});
    return out;
}

std::vector<StoredFile> build_graph_in_process(const std::vector<GraphDataset>& datasets, const json& params,
                                                const Progress& progress) {
    return mograph::build_graph_files(datasets, graph_request_from_json(params), kGridImageSize, progress);
}

}  // namespace mograph::server
