#include "mograph/experiment.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>

#include "mograph/error.hpp"
#include "mograph/graph_build.hpp"
#include "mograph/rollout.hpp"
#include "mograph/schedule.hpp"
#include "mograph/svg_plot.hpp"
#include "mograph/value_iteration.hpp"

namespace mograph {

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

double deg(double rad) { return rad * (180.0 / det::kPi); }

double mean_of(const std::vector<double>& v, size_t from, size_t to) {
    double s = 0;
    size_t n = 0;
    for (size_t i = from; i < to && i < v.size(); ++i, ++n) s += v[i];
    return n ? s / double(n) : 0.0;
}

std::string pct(double ratio) {
    char b[16];
    std::snprintf(b, sizeof b, "%g", ratio * 100);
    return b;
}

std::vector<std::string> labels_of(const Schedule& s) {
    std::vector<std::string> l;
    for (const auto& seg : s.segments) l.push_back(seg.label);
    return l;
}

nlohmann::json replay_metrics(const RolloutResult& r, const Schedule& replay) {
    nlohmann::json j;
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
    double end = r.poses.empty() ? 0 : std::hypot(r.poses.back().x - r.poses.front().x, r.poses.back().z - r.poses.front().z);
    j["path_length"] = len;
    j["end_distance"] = end;
    j["end_distance_over_path"] = len > 0 ? end / len : 0.0;
    return j;
}

}  // namespace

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

ExperimentRun run_experiment(const MotionGraph& g, const std::string& experiment, StateMode mode, double ratio,
                             const ExperimentOptions& opt, const Progress& progress) {
    auto t0 = std::chrono::steady_clock::now();
    ExperimentRun run;
    run.experiment = experiment;
    run.mode = mode;
    run.ratio = ratio;
    run.id = experiment + "_r" + pct(ratio) + "_" + mode_name(mode);

    EnvOptions eo;
    eo.mode = mode;
    eo.bins = opt.bins;
    Environment env(g, eo);
    Schedule training = scaled_to(training_preset(experiment), opt.episodes);
    const QParams qp = resolved(opt.q, mode);
    QLearner learner(env, training, qp);
    auto tt = std::chrono::steady_clock::now();
    while (!learner.done()) {
        learner.train_some(std::max<long>(1, learner.total_episodes() / 20));
        if (progress) progress(run.id, double(learner.episodes_done()) / double(learner.total_episodes()));
    }
    double train_seconds = seconds_since(tt);
    Policy policy = learner.policy();
    run.q_hash = q_table_hash(policy);

    Schedule replay = parse_replay_schedule(replay_schedule_for(experiment, opt.replay_seconds));
    RolloutOptions ro;
    ro.start_node = opt.start_node < g.node_count() ? opt.start_node : 0;
    RolloutResult r = rollout(env, policy, replay, ro);

    nlohmann::json m;
    m["id"] = run.id;
    m["experiment"] = experiment;
    m["mode"] = mode_name(mode);
    m["ratio"] = ratio;
    int frames = 0;
    for (const auto& c : g.clips) frames += c.frames();
    m["graph"] = {{"nodes", g.node_count()}, {"edges", g.edge_count()}, {"clips", int(g.clips.size())}, {"frames", frames}};
    const auto& ret = learner.returns();
    size_t n = ret.size(), w = std::min<size_t>(100, n);
    auto mean_rewards = [](const EpisodeTrace& e) { return mean_of(e.rewards, 0, e.rewards.size()); };
    m["training"] = {{"schedule", training.text()},
                     {"episodes", learner.episodes_done()},
                     {"steps_per_episode", opt.q.max_steps},
                     {"mu", qp.mu},
                     {"gamma", opt.q.gamma},
                     {"gamma_per_second", opt.q.gamma_per_second},
                     {"epsilon", qp.epsilon},
                     {"seed", opt.q.seed},
                     {"bins", mode == StateMode::Relative ? opt.bins : 0},
                     {"seconds", train_seconds},
                     {"steps_per_second", train_seconds > 0 ? double(learner.steps_done()) / train_seconds : 0.0},
                     {"q_hash", run.q_hash},
                     {"first_episode_mean_reward", mean_rewards(learner.first_episode())},
                     {"last_episode_mean_reward", mean_rewards(learner.last_episode())},
                     {"first_100_mean_return", mean_of(ret, 0, w)},
                     {"last_100_mean_return", mean_of(ret, n - w, n)}};
    m["replay"] = replay_metrics(r, replay);
    m["replay"]["start_node"] = ro.start_node;

    // What a training episode sees, without exploration: greedy episodes of max_steps steps from
    // every node (its own pose), one per trained direction; the mean reward per direction.
    nlohmann::json greedy = nlohmann::json::array();
    for (double a : training.directions()) {
        Schedule one = parse_replay_schedule(std::to_string(opt.q.max_steps) + ":" + direction_label(a));
        double sum = 0;
        for (int n = 0; n < g.node_count(); ++n) {
            RolloutOptions o;
            o.start_node = n;
            sum += mean_reward(rollout(env, policy, one, o));
        }
        greedy.push_back({{"direction", direction_label(a)}, {"mean_reward", sum / g.node_count()}});
    }
    m["greedy_episodes_all_starts"] = greedy;

    if (mode == StateMode::Relative) {
        ViParams vp;
        vp.gamma = opt.q.gamma;
        vp.gamma_per_second = opt.q.gamma_per_second;
        ViResult vi = value_iteration_relative(env, vp);
        double q_model = model_mean_reward(env, policy.q, opt.q.max_steps);
        double vi_model = model_mean_reward(env, vi.q, opt.q.max_steps);
        RolloutResult rv = rollout(env, vi_policy(env, vi), replay, ro);
        m["value_iteration"] = {{"iterations", vi.iterations},
                                {"converged", vi.converged},
                                {"model_mean_reward_optimum", vi_model},
                                {"model_mean_reward_q_learning", q_model},
                                {"gap", vi_model - q_model},
                                {"replay_mean_reward_optimum", mean_reward(rv)}};
    }

    const std::string what = experiment + ", ratio " + pct(ratio) + " %, " + mode_name(mode) + " mode";
    // Figures follow the root frame by frame (dense_path), coloured by the replay segment.
    auto figure = [&](const std::vector<Pose>& poses, const std::vector<int>& edges, const std::vector<int>& seg_of_step,
                      const std::vector<std::string>& labels, const std::string& title) {
        std::vector<int> step;
        std::vector<Pose> dense = dense_path(env, poses.front(), edges, &step);
        std::vector<int> seg(dense.size() > 0 ? dense.size() - 1 : 0, 0);
        for (size_t k = 0; k + 1 < dense.size(); ++k) {
            int st = step[k + 1];
            seg[k] = st < int(seg_of_step.size()) ? seg_of_step[st] : 0;
        }
        return trajectory_svg(dense, seg, labels, title);
    };
    const auto& f = learner.first_episode();
    const auto& l = learner.last_episode();
    run.svg_first = figure(f.poses, f.edges, std::vector<int>(f.edges.size(), 0), {direction_label(f.target_angle)},
                           "episode 1: " + what);
    run.svg_last = figure(l.poses, l.edges, std::vector<int>(l.edges.size(), 0), {direction_label(l.target_angle)},
                          "episode " + std::to_string(l.episode + 1) + ": " + what);
    run.svg_curve = learning_curve_svg(ret, 100, "learning curve: " + what);
    run.svg_replay = figure(r.poses, r.edges, r.segment, labels_of(replay), "greedy replay: " + what);
    m["run_seconds"] = seconds_since(t0);
    run.metrics = m;
    return run;
}

ExperimentReport run_paper_experiments(const std::vector<Motion>& clips, const ExperimentOptions& opt,
                                       const Progress& progress) {
    if (clips.empty()) throw InputError("no motion to build a graph from");
    if (opt.episodes <= 0) throw InputError("episodes must be positive, got " + std::to_string(opt.episodes));
    check_q_params(resolved(opt.q, StateMode::Paper));  // fail before building any graph
    if (opt.ratios.empty() || opt.experiments.empty() || opt.modes.empty())
        throw InputError("nothing to run: no ratios, experiments or modes");
    ExperimentReport rep;
    nlohmann::json graphs = nlohmann::json::array();
    const double total = double(opt.ratios.size() * (1 + opt.experiments.size() * opt.modes.size()));
    double done = 0;
    for (double ratio : opt.ratios) {
        GraphParams gp = opt.graph;
        gp.ratio = ratio;
        auto t0 = std::chrono::steady_clock::now();
        MotionGraph g = build_motion_graph(clips, gp, [&](const std::string&, double f) {
            if (progress) progress("graph", (done + f) / total);
        });
        graphs.push_back({{"ratio", ratio}, {"nodes", g.node_count()}, {"edges", g.edge_count()}, {"seconds", seconds_since(t0)}});
        done += 1;
        for (const auto& exp : opt.experiments)
            for (StateMode mode : opt.modes) {
                rep.runs.push_back(run_experiment(g, exp, mode, ratio, opt, [&](const std::string& s, double f) {
                    if (progress) progress(s, (done + f) / total);
                }));
                done += 1;
            }
    }
    nlohmann::json runs = nlohmann::json::array();
    for (const auto& r : rep.runs) {
        nlohmann::json k = {{"id", r.id}, {"experiment", r.experiment}, {"mode", mode_name(r.mode)}, {"ratio", r.ratio},
                            {"replay_mean_reward", r.metrics["replay"]["mean_reward"]},
                            {"turns_deg", r.metrics["replay"]["turns_deg"]},
                            {"end_distance_over_path", r.metrics["replay"]["end_distance_over_path"]},
                            {"q_hash", r.q_hash}};
        if (r.metrics.contains("value_iteration")) k["vi_gap"] = r.metrics["value_iteration"]["gap"];
        runs.push_back(k);
    }
    rep.summary = {{"clips", int(clips.size())}, {"episodes", opt.episodes}, {"steps", opt.q.max_steps},
                   {"mu_paper", resolved(opt.q, StateMode::Paper).mu}, {"mu_relative", resolved(opt.q, StateMode::Relative).mu},
                   {"epsilon_paper", resolved(opt.q, StateMode::Paper).epsilon},
                   {"epsilon_relative", resolved(opt.q, StateMode::Relative).epsilon},
                   {"gamma", opt.q.gamma}, {"seed", opt.q.seed},
                   {"bins", opt.bins}, {"replay_seconds", opt.replay_seconds}, {"graphs", graphs}, {"runs", runs}};
    if (progress) progress("done", 1.0);
    return rep;
}

std::vector<std::pair<std::string, std::string>> ExperimentReport::files() const {
    std::vector<std::pair<std::string, std::string>> f;
    for (const auto& r : runs) {
        f.emplace_back(r.id + "/episode_first.svg", r.svg_first);
        f.emplace_back(r.id + "/episode_last.svg", r.svg_last);
        f.emplace_back(r.id + "/learning_curve.svg", r.svg_curve);
        f.emplace_back(r.id + "/replay.svg", r.svg_replay);
        f.emplace_back(r.id + "/metrics.json", r.metrics.dump(2) + "\n");
    }
    f.emplace_back("summary.json", summary.dump(2) + "\n");
    f.emplace_back("index.html", experiment_index_html(*this));
    return f;
}

std::string experiment_index_html(const ExperimentReport& rep) {
    auto fmt = [](const nlohmann::json& v, const char* f = "%.3f") {
        if (!v.is_number()) return std::string("–");
        char b[32];
        std::snprintf(b, sizeof b, f, v.get<double>());
        return std::string(b);
    };
    std::string h;
    h += "<!doctype html>\n<html><head><meta charset=\"utf-8\"><title>mograph: the paper's experiments</title>\n";
    h += "<style>body{font-family:sans-serif;margin:1.5em;color:#222}table{border-collapse:collapse;margin-bottom:1em}"
         "td,th{border:1px solid #ccc;padding:3px 7px;font-size:13px;text-align:right}th{background:#f4f4f4}"
         ".run{margin:1.2em 0 2em}.figs{display:flex;flex-wrap:wrap;gap:6px}.figs img{border:1px solid #ddd}"
         "code{background:#f4f4f4;padding:1px 3px}</style></head><body>\n";
    h += "<h1>Reinforcement learning over motion graphs: the paper's experiments</h1>\n";
    const nlohmann::json s = rep.summary.is_object() ? rep.summary : nlohmann::json::object();
    h += "<p>" + xml_escape(std::to_string(s.value("episodes", 0L))) + " episodes × " +
         std::to_string(s.value("steps", 0)) + " steps, γ = " + fmt(s.value("gamma", nlohmann::json()), "%g") + "; paper mode μ = " +
         fmt(s.value("mu_paper", nlohmann::json()), "%g") + ", ε = " + fmt(s.value("epsilon_paper", nlohmann::json()), "%g") +
         "; relative mode μ = " + fmt(s.value("mu_relative", nlohmann::json()), "%g") + ", ε = " +
         fmt(s.value("epsilon_relative", nlohmann::json()), "%g") + "; seed " + std::to_string(s.value("seed", 0ULL)) +
         ". Paper mode: state = (node, target direction index), as the seed. Relative mode: state = (node, bin of the "
         "target's angle in the character's heading frame), " + std::to_string(s.value("bins", 0)) +
         " bins. Angles are measured from +x toward +z; plots draw z up, so the square of exp 2-2 runs "
         "counter-clockwise.</p>\n";
    h += "<h2>Summary</h2>\n<table><tr><th>run</th><th>nodes</th><th>edges</th><th>replay mean reward</th>"
         "<th>turns at changes (deg)</th><th>end distance / path</th><th>gap to value iteration</th><th>train s</th></tr>\n";
    for (const auto& r : rep.runs) {
        const auto& m = r.metrics;
        std::string turns;
        for (const auto& t : m["replay"]["turns_deg"]) turns += (turns.empty() ? "" : ", ") + fmt(t, "%.0f");
        h += "<tr><td style=\"text-align:left\"><a href=\"#" + r.id + "\">" + r.id + "</a></td><td>" +
             std::to_string(m["graph"].value("nodes", 0)) + "</td><td>" + std::to_string(m["graph"].value("edges", 0)) +
             "</td><td>" + fmt(m["replay"]["mean_reward"]) + "</td><td>" + (turns.empty() ? "–" : turns) + "</td><td>" +
             fmt(m["replay"]["end_distance_over_path"]) + "</td><td>" +
             (m.contains("value_iteration") ? fmt(m["value_iteration"]["gap"]) : std::string("–")) + "</td><td>" +
             fmt(m["training"]["seconds"], "%.3f") + "</td></tr>\n";
    }
    h += "</table>\n";
    for (const auto& r : rep.runs) {
        const auto& m = r.metrics;
        h += "<div class=\"run\" id=\"" + r.id + "\"><h2>" + r.id + "</h2>\n<p>";
        h += "training schedule <code>" + xml_escape(m["training"].value("schedule", "")) + "</code>; replay <code>" +
             xml_escape(m["replay"].value("schedule", "")) + "</code> from node " +
             std::to_string(m["replay"].value("start_node", 0)) + "; mean reward of episode 1 " +
             fmt(m["training"]["first_episode_mean_reward"]) + ", of the last episode " +
             fmt(m["training"]["last_episode_mean_reward"]) + "; replay mean reward " + fmt(m["replay"]["mean_reward"]) +
             " (";
        std::string per;
        for (const auto& d : m["replay"]["per_direction"])
            per += (per.empty() ? "" : ", ") + d.value("direction", "") + " " + fmt(d["mean_reward"]);
        std::string eps;
        for (const auto& d : m["greedy_episodes_all_starts"])
            eps += (eps.empty() ? "" : ", ") + d.value("direction", "") + " " + fmt(d["mean_reward"]);
        h += per + "); greedy " + std::to_string(m["training"].value("steps_per_episode", 0)) +
             "-step episodes from every node: " + eps + "; Q-table hash <code>" + r.q_hash + "</code>; <a href=\"" + r.id + "/metrics.json\">metrics.json</a></p>\n";
        h += "<div class=\"figs\"><img src=\"" + r.id + "/episode_first.svg\" alt=\"episode 1\"><img src=\"" + r.id +
             "/episode_last.svg\" alt=\"last episode\"><img src=\"" + r.id + "/replay.svg\" alt=\"greedy replay\"><img src=\"" +
             r.id + "/learning_curve.svg\" alt=\"learning curve\"></div></div>\n";
    }
    h += "</body></html>\n";
    return h;
}

}  // namespace mograph
