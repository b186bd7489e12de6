// One seed of one configuration: train, replay at and beyond the training horizon, measure.
// Configurations over N seeds and the whole report: experiment_runs.cpp; tables: experiment_report.cpp.
#include "mograph/experiment.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>

#include "experiment_internal.hpp"
#include "mograph/error.hpp"
#include "mograph/schedule.hpp"
#include "mograph/svg_plot.hpp"

namespace mograph {

namespace detail {

double seconds_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

double deg(double rad) { return rad * (180.0 / det::kPi); }

std::string pct(double ratio) {
    char b[16];
    std::snprintf(b, sizeof b, "%g", ratio * 100);
    return b;
}

std::string config_id(const std::string& experiment, double ratio, StateMode mode, const StartSpec& start) {
    std::string id = experiment + "_r" + pct(ratio) + "_" + mode_name(mode);
    if (start.fixed()) id += start.node < 0 ? "_fixed" : "_fixed" + std::to_string(start.node);
    return id;
}

}  // namespace detail

using namespace detail;

namespace {

double mean_of(const std::vector<double>& v, size_t from, size_t to) {
    double s = 0;
    size_t n = 0;
    for (size_t i = from; i < to && i < v.size(); ++i, ++n) s += v[i];
    return n ? s / double(n) : 0.0;
}

double closure_of(const RolloutResult& r) {
    const double len = path_length(r);
    const double end = r.poses.empty() ? 0 : std::hypot(r.poses.back().x - r.poses.front().x, r.poses.back().z - r.poses.front().z);
    return len > 0 ? end / len : 0.0;
}

nlohmann::json replay_metrics(const RolloutResult& r, const Schedule& replay, const char* label) {
    nlohmann::json j;
    j["label"] = label;
    j["schedule"] = replay.text();
    j["steps"] = r.steps();
    j["duration"] = r.duration;
    j["mean_reward"] = mean_reward(r);
    // Mean reward per direction (over every step that asked for it).
    nlohmann::json per = nlohmann::json::array();
    for (double a : replay.directions()) {
        double s = 0;
        int n = 0;
        for (int i = 0; i < r.steps(); ++i)
            if (std::fabs(angle_difference(r.target[i], a)) < 1e-9) { s += r.rewards[i]; ++n; }
        per.push_back({{"direction", direction_label(a)}, {"mean_reward", n ? s / n : 0.0}, {"steps", n}});
    }
    j["per_direction"] = per;
    auto stats = segment_stats(r, replay);
    nlohmann::json segs = nlohmann::json::array(), turns = nlohmann::json::array();
    for (size_t i = 0; i < stats.size(); ++i) {
        segs.push_back({{"target", direction_label(stats[i].target)},
                        {"walked_angle_deg", deg(stats[i].walked_angle)},
                        {"mean_reward", stats[i].mean_reward},
                        {"steps", stats[i].steps},
                        {"length", stats[i].length}});
        if (i > 0) turns.push_back(deg(angle_difference(stats[i - 1].walked_angle, stats[i].walked_angle)));
    }
    j["segments"] = segs;
    j["turns_deg"] = turns;
    double len = path_length(r);
    j["path_length"] = len;
    j["end_distance"] = closure_of(r) * len;
    j["end_distance_over_path"] = closure_of(r);
    return j;
}

nlohmann::json training_metrics(const QLearner& learner, const ConfigSetup& c, const QParams& qp, double seconds) {
    const auto& ret = learner.returns();
    size_t n = ret.size(), w = std::min<size_t>(100, n);
    auto mean_rewards = [](const EpisodeTrace& e) { return mean_of(e.rewards, 0, e.rewards.size()); };
    return {{"schedule", c.training.text()},
            {"episodes", learner.episodes_done()},
            {"steps_per_episode", qp.max_steps},
            {"mu", qp.mu},
            {"gamma", qp.gamma},
            {"gamma_per_second", qp.gamma_per_second},
            {"epsilon", qp.epsilon},
            {"seed", qp.seed},
            {"start", start_text(qp.start)},
            {"start_node", learner.first_episode().start_node},
            {"bins", c.mode == StateMode::Relative ? c.env->bins() : 0},
            {"seconds", seconds},
            {"steps_per_second", seconds > 0 ? double(learner.steps_done()) / seconds : 0.0},
            {"first_episode_mean_reward", mean_rewards(learner.first_episode())},
            {"last_episode_mean_reward", mean_rewards(learner.last_episode())},
            {"first_100_mean_return", mean_of(ret, 0, w)},
            {"last_100_mean_return", mean_of(ret, n - w, n)}};
}

// The square x, z, -x, -z at the horizon: closure, and how far each turn is from a left quarter turn.
nlohmann::json square_metrics(const RolloutResult& r, const Schedule& square) {
    nlohmann::json m = replay_metrics(r, square, "the square x, z, -x, -z at the training horizon");
    double err = 0;
    for (const auto& t : m["turns_deg"]) err += std::fabs(t.get<double>() - 90.0);
    m["turn_error_deg"] = m["turns_deg"].empty() ? 0.0 : err / double(m["turns_deg"].size());
    return m;
}

// Heading error of `p` toward the first direction of c.heading: over its second segment.
double heading_error_deg(const ConfigSetup& c, const Policy& p, const RolloutOptions& ro, double* from_start = nullptr) {
    RolloutResult r = rollout(*c.env, p, c.heading, ro);
    int from = 0;
    while (from < r.steps() && r.segment[from] == 0) ++from;
    if (from_start) *from_start = deg(heading_error(r, c.heading.segments[0].angle));
    return deg(heading_error(r, c.heading.segments[0].angle, from));
}

nlohmann::json heading_metrics(const ConfigSetup& c, const Policy& p, const RolloutOptions& ro) {
    double from_start = 0;
    const double e = heading_error_deg(c, p, ro, &from_start);
    nlohmann::json h = {{"schedule", c.heading.text()}, {"error_deg", e}, {"abs_error_deg", std::fabs(e)},
                        {"error_from_start_deg", from_start}};
    if (c.mode == StateMode::Relative) {
        RolloutOptions bins = ro;
        bins.steering = Steering::Bins;
        bins.course_lookahead = 0;
        h["abs_error_bins_deg"] = std::fabs(heading_error_deg(c, p, bins));
    }
    return h;
}

// What a training episode sees, without exploration: greedy episodes of max_steps steps from
// every node (its own pose), one per trained direction; the mean reward per direction.
nlohmann::json all_starts_metrics(const ConfigSetup& c, const Policy& policy, const RolloutOptions& eval) {
    nlohmann::json greedy = nlohmann::json::array();
    for (double a : c.training.directions()) {
        Schedule one = parse_replay_schedule(std::to_string(c.opt->q.max_steps) + ":" + direction_label(a));
        double sum = 0;
        for (int n = 0; n < c.g->node_count(); ++n) {
            RolloutOptions o = eval;
            o.start_node = n;
            o.start.reset();
            sum += mean_reward(rollout(*c.env, policy, one, o));
        }
        greedy.push_back({{"direction", direction_label(a)}, {"mean_reward", sum / c.g->node_count()}});
    }
    return greedy;
}

// Each trained direction alone, max_steps greedy steps from the start state: what a fixed-start
// training episode does without exploration (the horizon replay chains the directions instead).
nlohmann::json from_start_metrics(const ConfigSetup& c, const Policy& policy, const RolloutOptions& eval) {
    nlohmann::json out = nlohmann::json::array();
    for (double a : c.training.directions()) {
        Schedule one = parse_replay_schedule(std::to_string(c.opt->q.max_steps) + ":" + direction_label(a));
        out.push_back({{"direction", direction_label(a)}, {"mean_reward", mean_reward(rollout(*c.env, policy, one, eval))}});
    }
    return out;
}

// The flat numbers aggregated over seeds (keys sort, so the tables come out in a fixed order).
nlohmann::json headline_of(const nlohmann::json& m) {
    nlohmann::json h = nlohmann::json::object();
    const int steps = m["training"]["steps_per_episode"];
    h["episode_1_reward"] = m["training"]["first_episode_mean_reward"];
    h["last_episode_reward"] = m["training"]["last_episode_mean_reward"];
    h["last_100_reward"] = m["training"]["last_100_mean_return"].get<double>() / steps;
    for (const char* part : {"horizon", "replay"}) {
        const auto& r = m[part];
        const std::string p = part;
        h[p + "_reward"] = r["mean_reward"];
        h[p + "_closure"] = r["end_distance_over_path"];
        for (size_t i = 0; i < r["segments"].size(); ++i)
            h[p + "_reward_" + std::to_string(i + 1)] = r["segments"][i]["mean_reward"];
        for (size_t i = 0; i < r["turns_deg"].size(); ++i) h[p + "_turn_" + std::to_string(i + 1)] = r["turns_deg"][i];
    }
    if (m.contains("square")) {
        h["square_closure"] = m["square"]["end_distance_over_path"];
        h["square_turn_error"] = m["square"]["turn_error_deg"];
    }
    if (m.contains("heading")) {
        for (const auto& [k, v] : m["heading"].items())
            if (v.is_number()) h["heading_" + k] = v;
    }
    for (const auto& d : m["greedy_episodes_all_starts"]) h["all_starts_reward_" + d["direction"].get<std::string>()] = d["mean_reward"];
    for (const auto& d : m["greedy_episodes_from_start"]) h["from_start_reward_" + d["direction"].get<std::string>()] = d["mean_reward"];
    if (m.contains("value_iteration")) h["vi_gap"] = m["value_iteration"]["gap"];
    return h;
}

}  // namespace

namespace detail {

RolloutOptions eval_options(const ConfigSetup& c) {
    RolloutOptions ro;
    ro.start_node = c.eval.node;
    ro.start = c.eval.pose;
    ro.steering = c.opt->steering;
    ro.course_lookahead = c.opt->course_lookahead;
    return ro;
}

ViResult mode_values(const Environment& env, StateMode mode, const ExperimentOptions& opt) {
    if (mode != StateMode::Relative) return {};
    ViParams vp;
    vp.gamma = opt.q.gamma;
    vp.gamma_per_second = opt.q.gamma_per_second;
    return value_iteration_relative(env, vp);
}

ConfigSetup make_config(const MotionGraph& g, const Environment& env, const ViResult* vi, const std::string& experiment,
                        double ratio, const StartSpec& start, const ExperimentOptions& opt) {
    ConfigSetup c;
    c.g = &g;
    c.env = &env;
    c.vi = vi;
    c.opt = &opt;
    c.experiment = experiment;
    c.mode = env.options().mode;
    c.ratio = ratio;
    c.start = start;
    c.id = config_id(experiment, ratio, c.mode, start);
    c.training = scaled_to(training_preset(experiment), opt.episodes);
    c.horizon = parse_replay_schedule(horizon_schedule_for(experiment, opt.q.max_steps));
    c.replay = parse_replay_schedule(replay_schedule_for(experiment, opt.replay_seconds));
    c.square = parse_replay_schedule(horizon_schedule_for("exp2-2", opt.q.max_steps));
    char b[64];
    std::snprintf(b, sizeof b, "%gs:+x,%gs:+x", opt.heading_lead_in, opt.heading_seconds);
    c.heading = parse_replay_schedule(b);
    c.eval = env.fixed_start(start);
    return c;
}

SeedOutcome run_seed(const ConfigSetup& c, uint64_t seed, const Progress& progress) {
    auto t0 = std::chrono::steady_clock::now();
    QParams qp = resolved(c.opt->q, c.mode);
    qp.seed = seed;
    qp.start = c.start;
    QLearner learner(*c.env, c.training, qp);
    while (!learner.done()) {
        learner.train_some(std::max<long>(1, learner.total_episodes() / 10));
        if (progress) progress(c.id, double(learner.episodes_done()) / double(learner.total_episodes()));
    }
    const double train_seconds = seconds_since(t0);
    SeedOutcome out;
    const Policy policy = learner.policy();
    out.q_hash = q_table_hash(policy);
    const RolloutOptions ro = eval_options(c);
    out.horizon = rollout(*c.env, policy, c.horizon, ro);
    out.replay = rollout(*c.env, policy, c.replay, ro);
    nlohmann::json& m = out.metrics;
    m["seed"] = seed;
    m["q_hash"] = out.q_hash;
    m["training"] = training_metrics(learner, c, qp, train_seconds);
    m["horizon"] = replay_metrics(out.horizon, c.horizon, "at the training horizon: max_steps steps per direction");
    m["horizon"]["start_node"] = c.eval.node;
    m["replay"] = replay_metrics(out.replay, c.replay, "beyond the training horizon");
    m["replay"]["start_node"] = c.eval.node;
    if (c.experiment != "exp1") m["square"] = square_metrics(rollout(*c.env, policy, c.square, ro), c.square);
    if (c.experiment == "exp1") m["heading"] = heading_metrics(c, policy, ro);
    m["greedy_episodes_all_starts"] = all_starts_metrics(c, policy, ro);
    m["greedy_episodes_from_start"] = from_start_metrics(c, policy, ro);
    if (c.vi) {
        const int steps = c.opt->q.max_steps;
        const double q_model = model_mean_reward(*c.env, policy.q, steps), vi_model = model_mean_reward(*c.env, c.vi->q, steps);
        m["value_iteration"] = {{"model_mean_reward_optimum", vi_model}, {"model_mean_reward_q_learning", q_model},
                                {"gap", vi_model - q_model}};
    }
    m["headline"] = headline_of(m);
    m["run_seconds"] = seconds_since(t0);
    out.first = learner.first_episode();
    out.last = learner.last_episode();
    out.returns = learner.returns();
    return out;
}

// The root frame by frame (dense_path) for the first line, edge ends for the others, coloured
// by the replay segment of each step.
TrajectoryLine figure_line(const Environment& env, const std::vector<Pose>& poses, const std::vector<int>& edges,
                           const std::vector<int>& seg_of_step, bool dense) {
    TrajectoryLine t;
    if (!dense || poses.empty()) {
        t.poses = poses;
        t.segment = seg_of_step;
        return t;
    }
    std::vector<int> step;
    t.poses = dense_path(env, poses.front(), edges, &step);
    t.segment.assign(t.poses.size() > 0 ? t.poses.size() - 1 : 0, 0);
    for (size_t k = 0; k + 1 < t.poses.size(); ++k) {
        int st = step[k + 1];
        t.segment[k] = st < int(seg_of_step.size()) ? seg_of_step[st] : 0;
    }
    return t;
}

std::vector<std::string> labels_of(const Schedule& s) {
    std::vector<std::string> l;
    for (const auto& seg : s.segments) l.push_back(seg.label);
    return l;
}

}  // namespace detail

std::string replay_schedule_for(const std::string& experiment, double t) {
    char b[32];
    std::snprintf(b, sizeof b, "%gs:", t);
    std::string T = b;
    if (experiment == "exp1") {
        std::snprintf(b, sizeof b, "%gs:", 4 * t);
        return std::string(b) + "+x";
    }
    if (experiment == "exp2-1")
        return T + "+x," + T + "+z," + T + "-x," + T + "-z," + T + "-x," + T + "+z," + T + "+x," + T + "-z";
    if (experiment == "exp2-2") return T + "+x," + T + "+z," + T + "-x," + T + "-z";
    training_preset(experiment);  // throws the list of presets
    throw InputError("no replay schedule for " + experiment);
}

std::string horizon_schedule_for(const std::string& experiment, int steps) {
    if (steps < 1) throw InputError("the training horizon must be at least one step, got " + std::to_string(steps));
    std::string s;
    for (const auto& seg : training_preset(experiment).segments)
        s += (s.empty() ? "" : ",") + std::to_string(steps) + ":" + seg.label;
    return s;
}

ExperimentRun run_experiment(const MotionGraph& g, const std::string& experiment, StateMode mode, double ratio,
                             const ExperimentOptions& opt, const Progress& progress) {
    EnvOptions eo;
    eo.mode = mode;
    eo.bins = opt.bins;
    Environment env(g, eo);
    ViResult vi = mode_values(env, mode, opt);
    ConfigSetup c = make_config(g, env, mode == StateMode::Relative ? &vi : nullptr, experiment, ratio, opt.q.start, opt);
    SeedOutcome s = run_seed(c, opt.q.seed, progress);
    ExperimentRun run;
    run.id = c.id;
    run.experiment = experiment;
    run.mode = mode;
    run.ratio = ratio;
    run.start = opt.q.start;
    run.q_hash = s.q_hash;
    run.metrics = s.metrics;
    run.metrics["id"] = c.id;
    run.metrics["experiment"] = experiment;
    run.metrics["mode"] = mode_name(mode);
    run.metrics["ratio"] = ratio;
    run.metrics["graph"] = {{"nodes", g.node_count()}, {"edges", g.edge_count()}, {"clips", int(g.clips.size())}};
    if (c.vi) run.metrics["value_iteration"]["iterations"] = vi.iterations;
    Figures f = draw_figures(c, {s});
    run.svg_first = f.first;
    run.svg_last = f.last;
    run.svg_curve = f.curve;
    run.svg_replay = f.replay;
    run.svg_horizon = f.horizon;
    return run;
}

}  // namespace mograph
