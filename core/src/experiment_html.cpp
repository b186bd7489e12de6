// index.html of an experiment report: every configuration's figures side by side with its numbers.
#include <cstdio>

#include "experiment_internal.hpp"
#include "mograph/svg_plot.hpp"

namespace mograph {

namespace {

std::string num(const nlohmann::json& v, const char* f = "%.3f") {
    if (!v.is_number()) return "–";
    char b[32];
    std::snprintf(b, sizeof b, f, v.get<double>());
    return b;
}

// "0.893 ± 0.012" from a stats entry.
std::string stat(const nlohmann::json& stats, const std::string& key, const char* f = "%.3f") {
    if (!stats.contains(key)) return "–";
    const auto& s = stats[key];
    std::string out = num(s["mean"], f);
    if (s["lo"].is_number()) out += " ± " + num(nlohmann::json(s["hi"].get<double>() - s["mean"].get<double>()), f);
    return out;
}

std::string header(const nlohmann::json& s) {
    std::string h;
    h += "<!doctype html>\n<html><head><meta charset=\"utf-8\"><title>mograph: the paper's experiments</title>\n";
    h += "<style>body{font-family:sans-serif;margin:1.5em;color:#222}table{border-collapse:collapse;margin-bottom:1em}"
         "td,th{border:1px solid #ccc;padding:3px 7px;font-size:13px;text-align:right}th{background:#f4f4f4}"
         ".run{margin:1.2em 0 2em}.figs{display:flex;flex-wrap:wrap;gap:6px}.figs img{border:1px solid #ddd}"
         "code{background:#f4f4f4;padding:1px 3px}</style></head><body>\n";
    h += "<h1>Reinforcement learning over motion graphs: the paper's experiments</h1>\n";
    h += "<p>" + xml_escape(s.value("label", std::string())) + ": " + std::to_string(s.value("episodes", 0L)) + " episodes × " +
         std::to_string(s.value("steps", 0)) + " steps, " + std::to_string(s.value("seeds", 0)) + " seeds per configuration " +
         "(mean ± half-width of the 95 % interval), γ = " + num(s.value("gamma", nlohmann::json()), "%g") +
         "; paper mode μ = " + num(s.value("mu_paper", nlohmann::json()), "%g") + ", ε = " +
         num(s.value("epsilon_paper", nlohmann::json()), "%g") + "; relative mode μ = " +
         num(s.value("mu_relative", nlohmann::json()), "%g") + ", ε = " + num(s.value("epsilon_relative", nlohmann::json()), "%g") +
         ", " + std::to_string(s.value("bins", 0)) + " bins, steering " + xml_escape(s.value("steering", std::string())) +
         ", course " + num(s.value("course_lookahead", nlohmann::json()), "%g") + " m ahead. Every replay starts at the "
         "fixed start state. Angles are measured from +x toward +z; plots draw z up, so the square of exp 2-2 runs "
         "counter-clockwise. The first seed is drawn bold, the others faint.</p>\n";
    return h;
}

std::string verdicts(const nlohmann::json& s) {
    std::string h = "<h2>Verdicts</h2>\n<ul>\n";
    const auto& v = s["verdicts"];
    if (v["protocol"].is_object()) h += "<li>" + xml_escape(v["protocol"].value("text", "")) + "</li>\n";
    for (const auto& x : v["square"])
        h += "<li>2-1 against 2-2, " + xml_escape(x.value("mode", "")) + " mode, ratio " + detail::pct(x.value("ratio", 0.0)) +
             " %, " + xml_escape(x.value("start", "")) + " starts: " + xml_escape(x.value("verdict", "")) +
             " (closure 2-1 − 2-2: " + num(x["closure_difference"]["mean"]) + ", interval " +
             num(x["closure_difference"]["lo"]) + " to " + num(x["closure_difference"]["hi"]) + ")</li>\n";
    return h + "</ul>\n";
}

std::string summary_table(const ExperimentReport& rep) {
    std::string h = "<h2>Summary</h2>\n<table><tr><th>configuration</th><th>nodes</th><th>edges</th>"
                    "<th>reward at the horizon</th><th>turns at the horizon (deg)</th><th>end / path at the horizon</th>"
                    "<th>reward beyond the horizon</th><th>last training episode</th><th>heading error (deg)</th>"
                    "<th>gap to value iteration</th></tr>\n";
    for (const auto& c : rep.configs) {
        const auto& m = c.metrics;
        const auto& st = m["stats"];
        std::string turns;
        for (int k = 1; st.contains("horizon_turn_" + std::to_string(k)); ++k)
            turns += (turns.empty() ? "" : ", ") + num(st["horizon_turn_" + std::to_string(k)]["mean"], "%.0f");
        h += "<tr><td style=\"text-align:left\"><a href=\"#" + c.id + "\">" + c.id + "</a></td><td>" +
             std::to_string(m["graph"].value("nodes", 0)) + "</td><td>" + std::to_string(m["graph"].value("edges", 0)) +
             "</td><td>" + stat(st, "horizon_reward") + "</td><td>" + (turns.empty() ? "–" : turns) + "</td><td>" +
             stat(st, "horizon_closure") + "</td><td>" + stat(st, "replay_reward") + "</td><td>" +
             stat(st, "last_episode_reward") + "</td><td>" + stat(st, "heading_abs_error_deg", "%.1f") + "</td><td>" +
             stat(st, "vi_gap") + "</td></tr>\n";
    }
    return h + "</table>\n";
}

std::string config_section(const ExperimentConfig& c) {
    const auto& m = c.metrics;
    const auto& r0 = c.runs.empty() ? nlohmann::json::object() : c.runs[0];
    std::string h = "<div class=\"run\" id=\"" + c.id + "\"><h2>" + c.id + "</h2>\n<p>";
    h += "training schedule <code>" + xml_escape(r0["training"].value("schedule", "")) + "</code>, " +
         xml_escape(m.value("start", "")) + " starts; replays from node " + std::to_string(m.value("start_node", 0)) +
         ": at the horizon <code>" + xml_escape(r0["horizon"].value("schedule", "")) + "</code>, beyond it <code>" +
         xml_escape(r0["replay"].value("schedule", "")) + "</code>. Over " + std::to_string(c.runs.size()) +
         " seeds: episode 1 " + stat(m["stats"], "episode_1_reward") + ", last episode " +
         stat(m["stats"], "last_episode_reward") + ", greedy at the horizon " + stat(m["stats"], "horizon_reward") +
         " per step. First seed's Q-table hash <code>" + xml_escape(r0.value("q_hash", "")) + "</code>; <a href=\"" + c.id +
         "/metrics.json\">metrics.json</a></p>\n";
    h += "<div class=\"figs\"><img src=\"" + c.id + "/episode_first.svg\" alt=\"episode 1\"><img src=\"" + c.id +
         "/episode_last.svg\" alt=\"last episode\"><img src=\"" + c.id + "/horizon.svg\" alt=\"at the horizon\"><img src=\"" +
         c.id + "/replay.svg\" alt=\"beyond the horizon\"><img src=\"" + c.id +
         "/learning_curve.svg\" alt=\"learning curve\"></div></div>\n";
    return h;
}

}  // namespace

std::string experiment_index_html(const ExperimentReport& rep) {
    const nlohmann::json s = rep.summary.is_object() ? rep.summary : nlohmann::json::object();
    std::string h = header(s);
    if (s.contains("verdicts")) h += verdicts(s);
    h += summary_table(rep);
    for (const auto& c : rep.configs) h += config_section(c);
    return h + "</body></html>\n";
}

}  // namespace mograph
