// The verdicts over seeds (start protocol, exp 2-1 against 2-2, heading) and the README's table.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>

#include "experiment_internal.hpp"
#include "mograph/error.hpp"
#include "mograph/stats.hpp"

namespace mograph {

using namespace detail;

namespace {

const ExperimentConfig* find_config(const ExperimentReport& rep, const std::string& exp, StateMode mode, double ratio,
                                    const StartSpec& start) {
    for (const auto& c : rep.configs)
        if (c.experiment == exp && c.mode == mode && c.ratio == ratio && start_text(c.start) == start_text(start)) return &c;
    return nullptr;
}

std::vector<double> per_seed(const ExperimentConfig& c, const std::string& key) {
    std::vector<double> x;
    for (const auto& r : c.runs) x.push_back(r["headline"].value(key, 0.0));
    return x;
}

nlohmann::json interval_json(const Interval& iv) {
    return {{"mean", iv.mean}, {"n", iv.n}, {"lo", iv.has_ci() ? nlohmann::json(iv.lo()) : nlohmann::json()},
            {"hi", iv.has_ci() ? nlohmann::json(iv.hi()) : nlohmann::json()}};
}

std::string fmt(const char* f, double a, double b = 0, double c = 0) {
    char buf[96];
    std::snprintf(buf, sizeof buf, f, a, b, c);
    return buf;
}

std::string interval_text(const Interval& iv, const char* f = "%.2f") {
    std::string s = fmt(f, iv.mean);
    if (iv.has_ci()) s += " [" + fmt(f, iv.lo()) + ", " + fmt(f, iv.hi()) + "]";
    return s;
}

// Which start protocol did the seed use? Its figures show the last training episode (episode
// 10000) heading for the target. Call an episode "heading for the target" when its mean reward
// per step (the mean cosine of Eq.4) is above 0.5; the share of seeds where it does estimates the
// chance of such a figure under each protocol (Laplace's (k + 1) / (n + 2), so no share is 0),
// and the protocol with the larger joint chance over the ratios is the more likely one (the seed
// shows such a figure at every ratio). The mean rewards are paired by seed: the same seeds train both.
nlohmann::json protocol_verdict(const ExperimentReport& rep, const ExperimentOptions& opt) {
    const StartSpec random, fixed{StartSpec::Kind::Fixed, -1};
    nlohmann::json per = nlohmann::json::array();
    double log_ratio = 0;
    std::string text;
    for (double ratio : opt.ratios) {
        const ExperimentConfig* r = find_config(rep, "exp1", StateMode::Paper, ratio, random);
        const ExperimentConfig* f = find_config(rep, "exp1", StateMode::Paper, ratio, fixed);
        if (!r || !f) continue;
        const auto rv = per_seed(*r, "last_episode_reward"), fv = per_seed(*f, "last_episode_reward");
        const Interval ri = mean_ci95(rv), fi = mean_ci95(fv), d = paired_difference_ci95(fv, rv);
        int rk = 0, fk = 0;
        for (double v : rv) rk += v > 0.5;
        for (double v : fv) fk += v > 0.5;
        const double n = double(rv.size()), lr = ((fk + 1) / (n + 2)) / ((rk + 1) / (n + 2));
        log_ratio += std::log(lr);
        per.push_back({{"ratio", ratio}, {"fixed", interval_json(fi)}, {"random", interval_json(ri)},
                       {"difference", interval_json(d)}, {"fixed_heading_for_target", fk},
                       {"random_heading_for_target", rk}, {"seeds", int(rv.size())}, {"likelihood_ratio", lr}});
        text += std::string(text.empty() ? "" : "; ") + pct(ratio) + " %: fixed " + interval_text(fi) + ", " +
                std::to_string(fk) + "/" + std::to_string(fv.size()) + " seeds above 0.5; random " + interval_text(ri) +
                ", " + std::to_string(rk) + "/" + std::to_string(rv.size()) + "; fixed − random " + interval_text(d, "%+.2f");
    }
    if (per.empty()) return nlohmann::json();
    const double joint = std::exp(log_ratio);
    const char* verdict = joint > 1 ? "fixed" : joint < 1 ? "random" : "undecided";
    const std::string why = joint > 1 ? "fixed starts: the seed's figures are " + fmt("%.3g", joint) + " times as likely under them"
                            : joint < 1 ? "random starts: the seed's figures are " + fmt("%.3g", 1 / joint) + " times as likely under them"
                                        : "undecided: both protocols make the seed's figures equally likely";
    return {{"per_ratio", per}, {"verdict", verdict}, {"likelihood_ratio", joint},
            {"text", "Paper mode, exp 1, mean reward per step of the last training episode (the seed's figure), over seeds: " +
                         text + ". Most likely protocol: " + why + " (the share of seeds whose last episode scores above 0.5, "
                         "multiplied over the ratios)."}};
}

// The seed's claim: 2-2 draws a cleaner 口 than 2-1. Both replay the square x, z, -x, -z at the
// horizon; closure = end distance / path (0 = closed); paired by seed.
nlohmann::json square_verdicts(const ExperimentReport& rep, const ExperimentOptions& opt) {
    nlohmann::json out = nlohmann::json::array();
    for (StateMode mode : opt.modes)
        for (double ratio : opt.ratios)
            for (const StartSpec& start : opt.starts) {
                const ExperimentConfig* a = find_config(rep, "exp2-1", mode, ratio, start);
                const ExperimentConfig* b = find_config(rep, "exp2-2", mode, ratio, start);
                if (!a || !b) continue;
                const Interval d = paired_difference_ci95(per_seed(*a, "square_closure"), per_seed(*b, "square_closure"));
                const Interval dt = paired_difference_ci95(per_seed(*a, "square_turn_error"), per_seed(*b, "square_turn_error"));
                bool identical = a->runs.size() == b->runs.size();
                for (size_t k = 0; identical && k < a->runs.size(); ++k) identical = a->runs[k]["q_hash"] == b->runs[k]["q_hash"];
                std::string verdict = identical ? "identical policies"
                                      : !d.has_ci() ? "one seed: no interval"
                                      : d.lo() > 0  ? "2-2 closes the square better"
                                      : d.hi() < 0  ? "2-1 closes the square better"
                                                    : "no significant difference";
                out.push_back({{"mode", mode_name(mode)}, {"ratio", ratio}, {"start", start_text(start)},
                               {"closure_difference", interval_json(d)}, {"turn_error_difference", interval_json(dt)},
                               {"identical", identical}, {"verdict", verdict}});
            }
    return out;
}

// Relative exp 1 (and paper exp 1 for comparison): |heading error| over seeds, the worst seed,
// the bin lookup's, and the exact optimum's.
nlohmann::json heading_verdicts(const ExperimentReport& rep, const ExperimentOptions& opt) {
    nlohmann::json out = nlohmann::json::array();
    for (StateMode mode : opt.modes)
        for (double ratio : opt.ratios)
            for (const StartSpec& start : opt.starts) {
                const ExperimentConfig* c = find_config(rep, "exp1", mode, ratio, start);
                if (!c) continue;
                const auto e = per_seed(*c, "heading_abs_error_deg");
                double worst = 0;
                for (double v : e) worst = std::max(worst, v);
                nlohmann::json h = {{"mode", mode_name(mode)}, {"ratio", ratio}, {"start", start_text(start)},
                                    {"abs_error_deg", interval_json(mean_ci95(e))}, {"worst_deg", worst},
                                    {"within_3deg", worst <= 3.0}};
                if (mode == StateMode::Relative) {
                    h["abs_error_bins_deg"] = interval_json(mean_ci95(per_seed(*c, "heading_abs_error_bins_deg")));
                    if (c->metrics.contains("optimum")) h["optimum_abs_error_deg"] = c->metrics["optimum"]["heading_abs_error_deg"];
                }
                out.push_back(h);
            }
    return out;
}

}  // namespace

namespace detail {

nlohmann::json verdicts_of(const ExperimentReport& rep, const ExperimentOptions& opt) {
    return {{"protocol", protocol_verdict(rep, opt)}, {"square", square_verdicts(rep, opt)},
            {"heading", heading_verdicts(rep, opt)}};
}

}  // namespace detail

namespace {

// "0.89 ± 0.02" from a stats entry {mean, lo, hi}; "–" when missing.
std::string cell(const nlohmann::json& stats, const std::string& key, const char* f = "%.2f") {
    if (!stats.is_object() || !stats.contains(key)) return "–";
    const auto& s = stats[key];
    std::string out = fmt(f, s["mean"].get<double>());
    if (s["lo"].is_number()) out += " ± " + fmt(f, s["hi"].get<double>() - s["mean"].get<double>());
    return out;
}

std::string diff_cell(const nlohmann::json& v) {
    if (!v.is_object()) return "–";
    if (v.value("identical", false)) return "0 (same Q)";
    const auto& d = v["closure_difference"];
    std::string s = fmt("%+.2f", d["mean"].get<double>());
    if (d["lo"].is_number()) s += " [" + fmt("%+.2f", d["lo"].get<double>()) + ", " + fmt("%+.2f", d["hi"].get<double>()) + "]";
    return s;
}

const nlohmann::json* find_in(const nlohmann::json& list, const std::string& key, const std::string& value, double ratio,
                              const std::string& mode, const std::string& start) {
    for (const auto& c : list)
        if (c.value(key, "") == value && c.value("ratio", -1.0) == ratio && c.value("mode", "") == mode &&
            c.value("start", "") == start)
            return &c;
    return nullptr;
}

const nlohmann::json& stats_for(const nlohmann::json& s, const std::string& exp, double ratio, const std::string& mode,
                                const std::string& start) {
    static const nlohmann::json none;
    const nlohmann::json* c = find_in(s["configs"], "experiment", exp, ratio, mode, start);
    return c ? (*c)["stats"] : none;
}

std::vector<std::string> starts_of(const nlohmann::json& s) {
    std::vector<std::string> v;
    for (const auto& c : s["configs"]) {
        const std::string st = c.value("start", "");
        bool seen = false;
        for (const auto& x : v) seen = seen || x == st;
        if (!seen) v.push_back(st);
    }
    return v;
}

std::string table_rows(const nlohmann::json& s) {
    std::string rows;
    const std::string label = s.value("label", std::string("data"));
    for (const auto& gr : s["graphs"]) {
        const double ratio = gr["ratio"];
        for (const char* mode : {"paper", "relative"})
            for (const auto& start : starts_of(s)) {
                const auto& e1 = stats_for(s, "exp1", ratio, mode, start);
                const auto& e22 = stats_for(s, "exp2-2", ratio, mode, start);
                if (e1.is_null() && e22.is_null()) continue;
                std::string dirs = e22.is_null() ? "–" : cell(e22, "horizon_reward_1");
                for (int k = 2; k <= 4 && !e22.is_null(); ++k) dirs += " / " + cell(e22, "horizon_reward_" + std::to_string(k));
                const nlohmann::json* sq = find_in(s["verdicts"]["square"], "mode", mode, ratio, mode, start);
                rows += "| " + label + " | " + pct(ratio) + " % | " + std::to_string(gr["nodes"].get<int>()) + " / " +
                        std::to_string(gr["edges"].get<int>()) + " | " + mode + " | " + start + " | " +
                        cell(e1, "horizon_reward") + " | " + cell(e1, "replay_reward") + " | " + dirs + " | " +
                        cell(e22, "horizon_closure") + " | " + (sq ? diff_cell(*sq) : "–") + " | " +
                        cell(e1, "heading_abs_error_deg", "%.1f") + " |\n";
            }
    }
    return rows;
}

std::string verdict_lines(const nlohmann::json& s) {
    const std::string label = s.value("label", std::string("data"));
    const auto& v = s["verdicts"];
    std::string out;
    if (v["protocol"].is_object()) out += "* **Start protocol, " + label + ".** " + v["protocol"].value("text", "") + "\n";
    // Grouped: verdict -> "mode start ratios", in order of first appearance.
    std::vector<std::pair<std::string, std::vector<std::pair<std::string, std::string>>>> groups;
    for (const auto& x : v["square"]) {
        const std::string verdict = x.value("verdict", ""), who = x.value("mode", "") + " mode with " + x.value("start", "") + " starts";
        auto g = std::find_if(groups.begin(), groups.end(), [&](const auto& p) { return p.first == verdict; });
        if (g == groups.end()) g = groups.insert(groups.end(), {verdict, {}});
        auto w = std::find_if(g->second.begin(), g->second.end(), [&](const auto& p) { return p.first == who; });
        if (w == g->second.end()) w = g->second.insert(g->second.end(), {who, ""});
        w->second += (w->second.empty() ? "" : "/") + pct(x.value("ratio", 0.0));
    }
    std::string sq;
    for (const auto& [verdict, whos] : groups) {
        std::string list;
        for (const auto& [who, ratios] : whos) list += (list.empty() ? "" : "; ") + who + " (" + ratios + " %)";
        sq += std::string(sq.empty() ? "" : ". ") + char(std::toupper(verdict[0])) + verdict.substr(1) + ": " + list;
    }
    if (!sq.empty())
        out += "* **2-1 against 2-2, " + label + " (the square's end/path at the horizon, 2-1 − 2-2, in the table).** " + sq + ".\n";
    std::string hd;
    for (const auto& x : v["heading"]) {
        if (x.value("mode", "") != "relative") continue;
        hd += std::string(hd.empty() ? "" : "; ") + pct(x.value("ratio", 0.0)) + " % " + x.value("start", "") + ": " +
              fmt("%.1f", x["abs_error_deg"]["mean"].get<double>()) + " (worst seed " + fmt("%.1f", x.value("worst_deg", 0.0)) +
              ", bin lookup " + fmt("%.1f", x["abs_error_bins_deg"]["mean"].get<double>()) + ", exact optimum " +
              fmt("%.1f", x.value("optimum_abs_error_deg", 0.0)) + ")";
    }
    if (!hd.empty()) out += "* **Heading, " + label + "** (relative exp 1, |error| in degrees, mean over seeds): " + hd + ".\n";
    return out;
}

}  // namespace

std::string paper_results_markdown(const std::vector<nlohmann::json>& summaries) {
    if (summaries.empty()) return "";
    const auto& s0 = summaries[0];
    const int steps = s0.value("steps", 50);
    const double replay = 4 * s0.value("replay_seconds", 12.0);
    std::string md = fmt("%.0f", double(s0.value("seeds", 1))) + " seeds (" + fmt("%.0f", double(s0.value("first_seed", 1))) +
                     " onward) per row, " + std::to_string(s0.value("episodes", 0L)) + " episodes × " + std::to_string(steps) +
                     " steps; a ± b = mean ± half-width of the 95 % interval (Student t); [lo, hi] the interval.\n\n";
    md += "| data | ratio | nodes / edges | mode | start | exp 1, " + std::to_string(steps) + " steps | exp 1, " +
          fmt("%g", replay) + " s | exp 2-2, " + std::to_string(steps) +
          " steps per side: +x / +z / −x / −z | 2-2 end/path | 2-1 − 2-2 end/path | exp 1 heading error (deg) |\n";
    md += "|---|---|---|---|---|---|---|---|---|---|---|\n";
    for (const auto& s : summaries) md += table_rows(s);
    md += "\n";
    for (const auto& s : summaries) md += verdict_lines(s);
    return md;
}

std::string replace_marked_block(const std::string& text, const std::string& name, const std::string& block) {
    const std::string begin = "<!-- " + name + ":begin -->", end = "<!-- " + name + ":end -->";
    const size_t b = text.find(begin);
    if (b == std::string::npos) throw InputError("marker '" + begin + "' not found");
    const size_t after = text.find('\n', b);
    const size_t e = text.find(end, b);
    if (e == std::string::npos || after == std::string::npos || after > e) throw InputError("marker '" + end + "' not found after '" + begin + "'");
    std::string body = block;
    if (!body.empty() && body.back() != '\n') body += '\n';
    return text.substr(0, after + 1) + body + text.substr(e);
}

}  // namespace mograph
