// Configurations over N seeds, the figures that overlay them, and the whole report.
#include <chrono>
#include <cmath>

#include "experiment_internal.hpp"
#include "mograph/error.hpp"
#include "mograph/graph_build.hpp"
#include "mograph/stats.hpp"

namespace mograph {

using namespace detail;

namespace {

// The exact optimum of the bin model (relative mode) replayed like the learned policies.
nlohmann::json optimum_metrics(const ConfigSetup& c) {
    const Policy p = vi_policy(*c.env, *c.vi);
    const RolloutOptions ro = eval_options(c);
    RolloutResult h = rollout(*c.env, p, c.horizon, ro);
    nlohmann::json o = {{"iterations", c.vi->iterations}, {"converged", c.vi->converged},
                        {"horizon_reward", mean_reward(h)}, {"q_hash", q_table_hash(p)}};
    if (c.experiment == "exp1") {
        RolloutResult r = rollout(*c.env, p, c.heading, ro);
        int from = 0;
        while (from < r.steps() && r.segment[from] == 0) ++from;
        o["heading_abs_error_deg"] = std::fabs(deg(heading_error(r, c.heading.segments[0].angle, from)));
    }
    return o;
}

ExperimentConfig run_configuration(const ConfigSetup& c, const Progress& progress) {
    const ExperimentOptions& opt = *c.opt;
    ExperimentConfig cfg;
    cfg.id = c.id;
    cfg.experiment = c.experiment;
    cfg.mode = c.mode;
    cfg.ratio = c.ratio;
    cfg.start = c.start;
    std::vector<SeedOutcome> seeds;
    for (int k = 0; k < opt.seeds; ++k) {
        seeds.push_back(run_seed(c, opt.q.seed + uint64_t(k), [&](const std::string& s, double f) {
            if (progress) progress(s, (k + f) / opt.seeds);
        }));
        cfg.runs.push_back(seeds.back().metrics);
    }
    Figures f = draw_figures(c, seeds);
    cfg.svg_first = f.first;
    cfg.svg_last = f.last;
    cfg.svg_curve = f.curve;
    cfg.svg_replay = f.replay;
    cfg.svg_horizon = f.horizon;
    nlohmann::json& m = cfg.metrics;
    m["id"] = c.id;
    m["experiment"] = c.experiment;
    m["mode"] = mode_name(c.mode);
    m["ratio"] = c.ratio;
    m["start"] = start_text(c.start);
    m["start_node"] = c.eval.node;
    m["graph"] = {{"nodes", c.g->node_count()}, {"edges", c.g->edge_count()}, {"clips", int(c.g->clips.size())}};
    m["seeds"] = opt.seeds;
    m["stats"] = stats_of(cfg.runs);
    if (c.vi) m["optimum"] = optimum_metrics(c);
    m["runs"] = cfg.runs;
    return cfg;
}

nlohmann::json summary_of(const ExperimentReport& rep, const ExperimentOptions& opt, const std::vector<nlohmann::json>& graphs,
                          size_t clips) {
    nlohmann::json configs = nlohmann::json::array();
    for (const auto& c : rep.configs) {
        nlohmann::json k = {{"id", c.id}, {"experiment", c.experiment}, {"mode", mode_name(c.mode)}, {"ratio", c.ratio},
                            {"start", start_text(c.start)}, {"start_node", c.metrics["start_node"]},
                            {"stats", c.metrics["stats"]}};
        if (c.metrics.contains("optimum")) k["optimum"] = c.metrics["optimum"];
        std::vector<std::string> hashes;
        for (const auto& r : c.runs) hashes.push_back(r["q_hash"]);
        k["q_hashes"] = hashes;
        configs.push_back(k);
    }
    const QParams paper = resolved(opt.q, StateMode::Paper), rel = resolved(opt.q, StateMode::Relative);
    return {{"label", opt.label.empty() ? std::string("data") : opt.label}, {"clips", int(clips)}, {"episodes", opt.episodes}, {"steps", opt.q.max_steps},
            {"seeds", opt.seeds}, {"first_seed", opt.q.seed}, {"mu_paper", paper.mu}, {"mu_relative", rel.mu},
            {"epsilon_paper", paper.epsilon}, {"epsilon_relative", rel.epsilon}, {"gamma", opt.q.gamma},
            {"bins", opt.bins}, {"replay_seconds", opt.replay_seconds}, {"heading_seconds", opt.heading_seconds},
            {"heading_lead_in", opt.heading_lead_in},
            {"steering", opt.steering == Steering::ExactAngle ? "exact" : "bins"},
            {"course_lookahead", opt.course_lookahead}, {"graphs", graphs}, {"configs", configs}};
}

void check_options(const std::vector<Motion>& clips, const ExperimentOptions& opt) {
    if (clips.empty()) throw InputError("no motion to build a graph from");
    if (opt.episodes <= 0) throw InputError("episodes must be positive, got " + std::to_string(opt.episodes));
    if (opt.seeds < 1 || opt.seeds > 1000) throw InputError("seeds must be in [1, 1000], got " + std::to_string(opt.seeds));
    check_q_params(resolved(opt.q, StateMode::Paper));  // fail before building any graph
    if (opt.ratios.empty() || opt.experiments.empty() || opt.modes.empty() || opt.starts.empty())
        throw InputError("nothing to run: no ratios, experiments, modes or starts");
    for (const auto& e : opt.experiments) training_preset(e);  // throws the list of presets
    if (!(opt.heading_seconds > 0) || !(opt.heading_lead_in >= 0) || !(opt.replay_seconds > 0))
        throw InputError("replay and heading seconds must be positive (lead-in >= 0)");
}

}  // namespace

namespace detail {

Figures draw_figures(const ConfigSetup& c, const std::vector<SeedOutcome>& seeds) {
    const std::string what = c.experiment + ", " + pct(c.ratio) + " %, " + mode_name(c.mode) + ", " + start_text(c.start) +
                             " start" + (seeds.size() > 1 ? ", " + std::to_string(seeds.size()) + " seeds" : std::string());
    std::vector<TrajectoryLine> first, last, horizon, replay;
    std::vector<std::vector<double>> returns;
    for (size_t k = 0; k < seeds.size(); ++k) {
        const SeedOutcome& s = seeds[k];
        const bool bold = k == 0;
        first.push_back(figure_line(*c.env, s.first.poses, s.first.edges, std::vector<int>(s.first.edges.size(), 0), bold));
        last.push_back(figure_line(*c.env, s.last.poses, s.last.edges, std::vector<int>(s.last.edges.size(), 0), bold));
        horizon.push_back(figure_line(*c.env, s.horizon.poses, s.horizon.edges, s.horizon.segment, bold));
        replay.push_back(figure_line(*c.env, s.replay.poses, s.replay.edges, s.replay.segment, bold));
        returns.push_back(s.returns);
    }
    Figures f;
    if (seeds.empty()) return f;
    const SeedOutcome& s0 = seeds[0];
    f.first = trajectories_svg(first, {direction_label(s0.first.target_angle)}, "episode 1: " + what);
    f.last = trajectories_svg(last, {direction_label(s0.last.target_angle)},
                              "episode " + std::to_string(s0.last.episode + 1) + ": " + what);
    f.horizon = trajectories_svg(horizon, labels_of(c.horizon),
                                 std::to_string(c.opt->q.max_steps) + " steps per direction: " + what);
    f.replay = trajectories_svg(replay, labels_of(c.replay), "beyond the horizon: " + what);
    f.curve = seeds.size() == 1 ? learning_curve_svg(returns[0], 100, "learning curve: " + what)
                                : learning_curves_svg(returns, 100, "learning curves: " + what);
    return f;
}

nlohmann::json stats_of(const std::vector<nlohmann::json>& runs) {
    nlohmann::json out = nlohmann::json::object();
    if (runs.empty()) return out;
    for (const auto& [key, v] : runs[0]["headline"].items()) {
        std::vector<double> x;
        for (const auto& r : runs)
            if (r["headline"].contains(key)) x.push_back(r["headline"][key].get<double>());
        if (x.size() != runs.size()) continue;  // not measured in every seed
        Interval iv = mean_ci95(x);
        out[key] = {{"mean", iv.mean}, {"sd", iv.sd}, {"n", iv.n},
                    {"lo", iv.has_ci() ? nlohmann::json(iv.lo()) : nlohmann::json()},
                    {"hi", iv.has_ci() ? nlohmann::json(iv.hi()) : nlohmann::json()}};
    }
    return out;
}

}  // namespace detail

ExperimentReport run_paper_experiments(const std::vector<Motion>& clips, const ExperimentOptions& opt,
                                       const Progress& progress) {
    check_options(clips, opt);
    auto t0 = std::chrono::steady_clock::now();
    ExperimentReport rep;
    std::vector<nlohmann::json> graphs, graph_seconds;
    const double total = double(opt.ratios.size() * (1 + opt.experiments.size() * opt.modes.size() * opt.starts.size()));
    double done = 0;
    for (double ratio : opt.ratios) {
        GraphParams gp = opt.graph;
        gp.ratio = ratio;
        auto tg = std::chrono::steady_clock::now();
        MotionGraph g = build_motion_graph(clips, gp, [&](const std::string&, double f) {
            if (progress) progress("graph", (done + f) / total);
        });
        graphs.push_back({{"ratio", ratio}, {"nodes", g.node_count()}, {"edges", g.edge_count()}});
        graph_seconds.push_back({{"ratio", ratio}, {"seconds", seconds_since(tg)}});
        done += 1;
        for (StateMode mode : opt.modes) {
            EnvOptions eo;
            eo.mode = mode;
            eo.bins = opt.bins;
            Environment env(g, eo);
            const ViResult vi = mode_values(env, mode, opt);
            for (const auto& exp : opt.experiments)
                for (const StartSpec& start : opt.starts) {
                    ConfigSetup c = make_config(g, env, mode == StateMode::Relative ? &vi : nullptr, exp, ratio, start, opt);
                    rep.configs.push_back(run_configuration(c, [&](const std::string& s, double f) {
                        if (progress) progress(s, (done + f) / total);
                    }));
                    done += 1;
                }
        }
    }
    rep.summary = summary_of(rep, opt, graphs, clips.size());
    rep.summary["verdicts"] = verdicts_of(rep, opt);
    const size_t runs = rep.configs.size() * size_t(opt.seeds);
    rep.summary["timing"] = {{"graphs", graph_seconds}, {"runs", runs}, {"seconds", seconds_since(t0)}};
    if (progress) progress("done", 1.0);
    return rep;
}

std::vector<std::pair<std::string, std::string>> ExperimentReport::files() const {
    std::vector<std::pair<std::string, std::string>> f;
    for (const auto& c : configs) {
        f.emplace_back(c.id + "/episode_first.svg", c.svg_first);
        f.emplace_back(c.id + "/episode_last.svg", c.svg_last);
        f.emplace_back(c.id + "/learning_curve.svg", c.svg_curve);
        f.emplace_back(c.id + "/horizon.svg", c.svg_horizon);
        f.emplace_back(c.id + "/replay.svg", c.svg_replay);
        f.emplace_back(c.id + "/metrics.json", c.metrics.dump(2) + "\n");
    }
    f.emplace_back("summary.json", summary.dump(2) + "\n");
    f.emplace_back("table.md", paper_results_markdown({summary}));
    f.emplace_back("index.html", experiment_index_html(*this));
    return f;
}

}  // namespace mograph
