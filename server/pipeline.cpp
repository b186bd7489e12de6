#include "pipeline.hpp"

#include <set>

#include "mograph/environment.hpp"
#include "mograph/graph_build.hpp"
#include "mograph/graph_io.hpp"
#include "mograph/motion_io.hpp"
#include "mograph/synthetic.hpp"
#include "mograph/rollout.hpp"
#include "mograph/params_json.hpp"
#include "mograph/viewer_frames.hpp"
#include "mograph/error.hpp"
#include "mograph/motion_graph.hpp"
#include "mograph/policy.hpp"
#include "mograph/q_learning.hpp"
#include "mograph/schedule.hpp"

using nlohmann::json;

namespace mograph::server {

static double number_field(const json& obj, const char* key, double fallback, const char* where) {
    if (!obj.contains(key)) return fallback;
    const json& v = obj[key];
    if (!v.is_number()) throw InputError(std::string(where) + "." + key + " must be a number");
    return v.get<double>();
}

static long whole_field(const json& obj, const char* key, long fallback, const char* where, long lo, long hi) {
    if (!obj.contains(key)) return fallback;
    const json& v = obj[key];
    if (!v.is_number_integer() && !(v.is_number() && v.get<double>() == double(long(v.get<double>()))))
        throw InputError(std::string(where) + "." + key + " must be a whole number");
    long n = long(v.get<double>());
    if (n < lo || n > hi)
        throw InputError(std::string(where) + "." + key + " must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + std::to_string(n));
    return n;
}

static void only_keys(const json& obj, const std::set<std::string>& keys, const char* where) {
    if (!obj.is_object()) throw InputError(std::string(where) + " must be a JSON object");
    for (auto it = obj.begin(); it != obj.end(); ++it)
        if (!keys.count(it.key())) {
            std::string list;
            for (const auto& k : keys) list += (list.empty() ? "" : ", ") + k;
            throw InputError("unknown field " + std::string(where) + "." + it.key() + " (expected " + list + ")");
        }
}

json normalize_graph_params(const json& params) {
    // The same names as the browser session's build_graph params (window/blend in seconds).
    only_keys(params, {"fps", "window", "blend", "ratio", "threshold", "min_clip_gap_frames", "drop_tpose", "bvh_unit_scale", "amc_fps"}, "params");
    const GraphParams d;
    const LoadOptions l;
    json out;
    out["fps"] = number_field(params, "fps", d.fps, "params");
    out["window"] = number_field(params, "window", d.window_seconds, "params");
    out["blend"] = number_field(params, "blend", d.blend_seconds, "params");
    out["ratio"] = number_field(params, "ratio", d.ratio, "params");
    out["threshold"] = number_field(params, "threshold", d.threshold, "params");
    out["min_clip_gap_frames"] = whole_field(params, "min_clip_gap_frames", d.min_clip_gap_frames, "params", 0, 1000000);
    if (params.contains("drop_tpose") && !params["drop_tpose"].is_boolean()) throw InputError("params.drop_tpose must be true or false");
    out["drop_tpose"] = params.value("drop_tpose", l.drop_tpose);
    out["bvh_unit_scale"] = number_field(params, "bvh_unit_scale", l.bvh_unit_scale, "params");
    out["amc_fps"] = number_field(params, "amc_fps", l.amc_fps, "params");
    if (!(out["fps"].get<double>() > 0 && out["fps"].get<double>() <= 1000)) throw InputError("params.fps must be in (0, 1000]");
    if (!(out["window"].get<double>() > 0 && out["window"].get<double>() <= 10)) throw InputError("params.window must be in (0, 10] seconds");
    if (!(out["blend"].get<double>() >= 0 && out["blend"].get<double>() <= 10)) throw InputError("params.blend must be in [0, 10] seconds");
    if (!(out["ratio"].get<double>() > 0 && out["ratio"].get<double>() <= 1)) throw InputError("params.ratio must be in (0, 1]");
    if (!(out["threshold"].get<double>() >= 0)) throw InputError("params.threshold must be >= 0");
    if (!(out["bvh_unit_scale"].get<double>() >= 0)) throw InputError("params.bvh_unit_scale must be >= 0 (0 = detect)");
    if (!(out["amc_fps"].get<double>() > 0 && out["amc_fps"].get<double>() <= 10000)) throw InputError("params.amc_fps must be in (0, 10000]");
    return out;
}

json normalize_policy_spec(const json& body) {
    only_keys(body, {"schedule", "mode", "params", "seed"}, "body");
    json out;
    if (body.contains("schedule") && !body["schedule"].is_string()) throw InputError("schedule must be a string such as \"exp2-2\" or \"2500:+x,2500:+z\"");
    std::string text = body.value("schedule", std::string("exp1"));
    Schedule s;
    bool preset = false;
    for (const auto& n : preset_names()) preset = preset || n == text;
    s = preset ? training_preset(text) : parse_training_schedule(text);
    if (body.contains("mode") && !body["mode"].is_string()) throw InputError("mode must be \"paper\" or \"relative\"");
    StateMode mode = parse_mode(body.value("mode", std::string("paper")));
    out["mode"] = mode_name(mode);
    if (body.contains("seed") && !body["seed"].is_number_unsigned() && !(body["seed"].is_number_integer() && body["seed"].get<long long>() >= 0))
        throw InputError("seed must be a non-negative whole number");
    out["seed"] = body.value("seed", uint64_t(1));
    json p = body.value("params", json::object());
    only_keys(p, {"episodes", "max_steps", "mu", "learning_rate", "gamma", "epsilon", "gamma_per_second", "bins"}, "params");
    if (p.contains("learning_rate") && p.contains("mu")) throw InputError("give params.mu or params.learning_rate, not both");
    long episodes = whole_field(p, "episodes", 0, "params", 0, 10000000);
    if (episodes > 0) s = scaled_to(s, episodes);
    out["schedule"] = s.text();
    const QParams d;
    QParams q;
    q.max_steps = int(whole_field(p, "max_steps", d.max_steps, "params", 1, 1000000));
    q.mu = number_field(p, p.contains("learning_rate") ? "learning_rate" : "mu", d.mu, "params");
    q.gamma = number_field(p, "gamma", d.gamma, "params");
    q.epsilon = number_field(p, "epsilon", d.epsilon, "params");
    if (p.contains("gamma_per_second") && !p["gamma_per_second"].is_boolean()) throw InputError("params.gamma_per_second must be true or false");
    q.gamma_per_second = p.value("gamma_per_second", d.gamma_per_second);
    q = resolved(q, mode);  // the mode's defaults for mu and epsilon, so ids hash real values
    check_q_params(q);
    if (s.total() * q.max_steps > 2e9) throw InputError("episodes x max_steps is too large for one training job");
    json np = {{"max_steps", q.max_steps}, {"mu", q.mu}, {"gamma", q.gamma}, {"epsilon", q.epsilon}, {"gamma_per_second", q.gamma_per_second}};
    if (mode == StateMode::Relative) np["bins"] = whole_field(p, "bins", EnvOptions{}.bins, "params", 2, 4096);
    out["params"] = np;
    return out;
}

// ---- training and rollouts ---------------------------------------------------------------------

static json trace_json(const EpisodeTrace& t) {
    json x = json::array(), z = json::array(), yaw = json::array();
    for (const auto& p : t.poses) { x.push_back(p.x); z.push_back(p.z); yaw.push_back(p.yaw); }
    return {{"episode", t.episode}, {"start_node", t.start_node}, {"target", t.target_angle},
            {"edges", t.edges}, {"x", x}, {"z", z}, {"yaw", yaw}, {"rewards", t.rewards}};
}

static Environment make_env(const MotionGraph& g, StateMode mode, int bins) {
    EnvOptions eo;
    eo.mode = mode;
    if (mode == StateMode::Relative) eo.bins = bins;
    return Environment(g, eo);
}

std::string train_policy_file(const std::string& graph_bytes, const json& spec, const Progress& progress) {
    MotionGraph g = graph_from_binary(graph_bytes, "graph");
    const json& p = spec.at("params");
    StateMode mode = parse_mode(spec.at("mode").get<std::string>());
    Environment env = make_env(g, mode, p.value("bins", EnvOptions{}.bins));
    Schedule schedule = parse_training_schedule(spec.at("schedule").get<std::string>());
    QParams q;
    q.max_steps = p.at("max_steps").get<int>();
    q.mu = p.at("mu").get<double>();
    q.gamma = p.at("gamma").get<double>();
    q.epsilon = p.at("epsilon").get<double>();
    q.gamma_per_second = p.at("gamma_per_second").get<bool>();
    q.seed = spec.at("seed").get<uint64_t>();
    QLearner learner(env, schedule, q);
    learner.train(progress);
    Policy policy = learner.policy();
    // Greedy table: contexts x nodes -> edge (what the browser replays without the Q values).
    json greedy = json::array();
    for (int c = 0; c < policy.contexts(); ++c) {
        json row = json::array();
        for (int n = 0; n < g.node_count(); ++n) row.push_back(policy.greedy_edge(g, n, c));
        greedy.push_back(row);
    }
    json out = {{"mode", mode_name(mode)},
                {"schedule", schedule.text()},
                {"episodes", learner.episodes_done()},
                {"steps", learner.steps_done()},
                {"q_hash", q_table_hash(policy)},
                {"greedy", greedy},
                {"learning_curve", learner.returns()},
                {"first_episode", trace_json(learner.first_episode())},
                {"last_episode", trace_json(learner.last_episode())},
                {"policy", policy_to_json(policy)}};
    return out.dump();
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
    Environment env = make_env(g, policy.mode, policy.bins);
    RolloutOptions ro;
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
    return out.dump();
}

// ---- graph building ------------------------------------------------------------------------------

std::vector<StoredFile> build_graph_files(const std::vector<DatasetInput>& datasets, const json& params,
                                          const Progress& progress) {
    LoadOptions lo;
    lo.drop_tpose = params.at("drop_tpose").get<bool>();
    lo.bvh_unit_scale = params.at("bvh_unit_scale").get<double>();
    lo.amc_fps = params.at("amc_fps").get<double>();
    std::vector<Motion> clips;
    for (const auto& d : datasets) {
        if (d.walker) {
            clips.push_back(make_walker());
            continue;
        }
        for (auto& m : load_motions_from_bytes(d.files, lo)) clips.push_back(std::move(m));
    }
    if (clips.empty()) throw InputError("the datasets hold no motion");
    if (progress) progress("load", 1.0);
    GraphParams gp;
    gp.fps = params.at("fps").get<double>();
    gp.window_seconds = params.at("window").get<double>();
    gp.blend_seconds = params.at("blend").get<double>();
    gp.ratio = params.at("ratio").get<double>();
    gp.threshold = params.at("threshold").get<double>();
    gp.min_clip_gap_frames = params.at("min_clip_gap_frames").get<int>();
    GraphBuildReport report;
    GridPainter grid(kGridImageSize);  // painted from the build's own grid pass
    MotionGraph g = build_motion_graph(clips, gp, progress, &report, &grid);
    if (g.node_count() == 0 || g.edge_count() == 0)
        throw InputError("no motion graph: " + (report.message.empty() ? std::string("no transitions survived") : report.message));

    std::vector<StoredFile> files;
    for (size_t i = 0; i < g.clips.size(); ++i)  // what the 3D view plays (viewer_frames.hpp)
        files.push_back({"clip" + std::to_string(i) + ".mgvf", encode_viewer_frames(g.clips[i])});
    files.push_back({"graph", graph_to_binary(g)});
    files.push_back({"png", encode_png(grid.image())});
    const std::vector<float>& d = grid.image().distance;  // little-endian float32, row-major
    files.push_back({"grid.f32", std::string(reinterpret_cast<const char*>(d.data()), d.size() * sizeof(float))});
    json summary = graph_summary_json(g);
    int transitions = 0;
    for (const auto& e : g.edges) transitions += e.kind == EdgeKind::Transition;
    summary["node_count"] = g.node_count();
    summary["edge_count"] = g.edge_count();
    summary["transition_count"] = transitions;
    summary["clip_count"] = int(g.clips.size());
    summary["report"] = report_json(report);
    summary["grid"] = grid_json(grid.image());
    summary["request_params"] = params;
    json ids = json::array();
    for (const auto& d : datasets) ids.push_back(d.id);
    summary["datasets"] = ids;
    files.push_back({"json", summary.dump()});  // last: the commit marker
    return files;
}

}  // namespace mograph::server
