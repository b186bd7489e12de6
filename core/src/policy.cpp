#include "mograph/policy.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "mograph/detmath.hpp"
#include "mograph/error.hpp"
#include "mograph/hash.hpp"
#include "mograph/limits.hpp"

namespace mograph {

int Policy::greedy_edge(const MotionGraph& g, int node, int ctx) const {
    const auto& out = g.out[node];
    if (out.empty())
        throw InputError("node " + std::to_string(node) + " is a dead end: no edge leaves it");
    int best = out[0];
    double bq = at(ctx, best);
    for (int e : out) {
        double v = at(ctx, e);
        if (v > bq || (v == bq && e < best)) { bq = v; best = e; }
    }
    return best;
}

namespace {
double node_value(const MotionGraph& g, const Policy& p, int node, int b) {
    double v = -INFINITY;
    for (int e : g.out[node]) v = std::max(v, p.at(b, e));
    return v;
}
}  // namespace

double interpolated_value(const Environment& env, const Policy& p, int node, double rho) {
    const int B = env.bins();
    const double f = det::wrap_two_pi(rho) / (2.0 * det::kPi / B);  // in [0, B]
    int b0 = int(std::floor(f));
    const double t = f - b0;
    b0 %= B;
    const int b1 = (b0 + 1) % B;
    const MotionGraph& g = env.graph();
    return (1.0 - t) * node_value(g, p, node, b0) + t * node_value(g, p, node, b1);
}

int steer_edge(const Environment& env, const Policy& p, int node, double rho) {
    const MotionGraph& g = env.graph();
    const auto& out = g.out[node];
    if (out.empty()) throw InputError("node " + std::to_string(node) + " is a dead end: no edge leaves it");
    int best = -1;
    double bs = -INFINITY;
    for (int e : out) {
        const GraphEdge& ed = g.edges[e];
        const double d = p.gamma_per_second ? det::pow(p.gamma, ed.duration > 0 ? ed.duration : 0.0) : p.gamma;
        const double s = env.reward_local(e, rho) + d * interpolated_value(env, p, ed.to, rho + ed.dyaw);
        if (s > bs || (s == bs && e < best)) { bs = s; best = e; }
    }
    return best;
}

std::string q_table_hash(const Policy& p) {
    Hasher h;
    h.value(int32_t(p.nodes)).value(int32_t(p.edges)).value(int32_t(p.mode)).value(int32_t(p.contexts()));
    h.bytes(p.q.data(), p.q.size() * sizeof(double));
    return h.hex();
}

std::string graph_shape_hash(const MotionGraph& g) {
    Hasher h;
    h.value(int32_t(g.node_count())).value(int32_t(g.edge_count()));
    for (const auto& e : g.edges) h.value(int32_t(e.from)).value(int32_t(e.to));
    return h.hex();
}

void check_policy_matches(const Policy& p, const MotionGraph& g) {
    if (p.nodes != g.node_count() || p.edges != g.edge_count())
        throw InputError("the policy was trained on a graph with " + std::to_string(p.nodes) + " nodes and " +
                         std::to_string(p.edges) + " edges, but this graph has " + std::to_string(g.node_count()) +
                         " nodes and " + std::to_string(g.edge_count()) + " edges");
    if (!p.graph_shape.empty() && p.graph_shape != graph_shape_hash(g))
        throw InputError("the policy was trained on a different graph (same size, other edges: shape " + p.graph_shape +
                         ", this graph " + graph_shape_hash(g) + ")");
}

nlohmann::json policy_to_json(const Policy& p) {
    nlohmann::json j;
    j["format"] = "mograph-policy";
    j["version"] = 1;
    j["mode"] = mode_name(p.mode);
    j["bins"] = p.bins;
    j["directions"] = p.directions;
    j["nodes"] = p.nodes;
    j["edges"] = p.edges;
    j["schedule"] = p.schedule;
    j["seed"] = p.seed;
    if (p.start != "random") j["start"] = p.start;  // absent = random: older files, same bytes as before
    j["mu"] = p.mu;
    j["gamma"] = p.gamma;
    j["epsilon"] = p.epsilon;
    j["gamma_per_second"] = p.gamma_per_second;
    j["episodes"] = p.episodes;
    j["max_steps"] = p.max_steps;
    j["q_hash"] = q_table_hash(p);
    j["graph_shape"] = p.graph_shape;
    j["q"] = p.q;
    return j;
}

namespace {
[[noreturn]] void bad(const std::string& file, const std::string& field, const std::string& why) {
    throw ParseError(file, 0, "field '" + field + "': " + why);
}
const nlohmann::json& need(const nlohmann::json& j, const std::string& file, const char* field) {
    auto it = j.find(field);
    if (it == j.end()) bad(file, field, "missing");
    return *it;
}
long get_int(const nlohmann::json& j, const std::string& file, const char* field, long lo, long hi) {
    const auto& v = need(j, file, field);
    if (!v.is_number_integer()) bad(file, field, "expected an integer");
    long x = v.get<long>();
    if (x < lo || x > hi) bad(file, field, std::to_string(x) + " is outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return x;
}
double get_num(const nlohmann::json& j, const std::string& file, const char* field) {
    const auto& v = need(j, file, field);
    if (!v.is_number()) bad(file, field, "expected a number");
    double x = v.get<double>();
    if (!std::isfinite(x)) bad(file, field, "not finite");
    return x;
}
}  // namespace

Policy policy_from_json(const nlohmann::json& j, const std::string& file) {
    if (!j.is_object()) throw ParseError(file, 0, "expected a JSON object (a mograph policy)");
    const auto& fmt = need(j, file, "format");
    if (!fmt.is_string() || fmt.get<std::string>() != "mograph-policy") bad(file, "format", "expected \"mograph-policy\"");
    if (get_int(j, file, "version", 0, 1 << 20) != 1) bad(file, "version", "only version 1 is understood");
    Policy p;
    const auto& m = need(j, file, "mode");
    if (!m.is_string()) bad(file, "mode", "expected \"paper\" or \"relative\"");
    try { p.mode = parse_mode(m.get<std::string>()); } catch (const InputError&) { bad(file, "mode", "expected \"paper\" or \"relative\""); }
    p.bins = int(get_int(j, file, "bins", 2, 4096));
    const auto& d = need(j, file, "directions");
    if (!d.is_array() || d.size() > 4096) bad(file, "directions", "expected an array of at most 4096 angles");
    for (const auto& a : d) {
        if (!a.is_number() || !std::isfinite(a.get<double>())) bad(file, "directions", "expected numbers (radians)");
        p.directions.push_back(a.get<double>());
    }
    if (p.mode == StateMode::Paper && p.directions.empty()) bad(file, "directions", "paper mode needs at least one direction");
    p.nodes = int(get_int(j, file, "nodes", 1, INT32_MAX));
    if (p.nodes > limits().max_graph_nodes)
        bad(file, "nodes", std::to_string(p.nodes) + " is more than the limit of " +
                               std::to_string(limits().max_graph_nodes) + " (limits().max_graph_nodes)");
    p.edges = int(get_int(j, file, "edges", 1, INT32_MAX));
    if (p.edges > limits().max_graph_edges)
        bad(file, "edges", std::to_string(p.edges) + " is more than the limit of " +
                               std::to_string(limits().max_graph_edges) + " (limits().max_graph_edges)");
    if (auto it = j.find("schedule"); it != j.end()) {
        if (!it->is_string()) bad(file, "schedule", "expected a string");
        p.schedule = it->get<std::string>();
    }
    if (auto it = j.find("seed"); it != j.end()) {
        if (!it->is_number_unsigned() && !it->is_number_integer()) bad(file, "seed", "expected an integer");
        p.seed = it->get<uint64_t>();
    }
    if (auto it = j.find("start"); it != j.end()) {
        if (!it->is_string() || it->get<std::string>().size() > 32) bad(file, "start", "expected \"random\", \"fixed\" or \"fixed:NODE\"");
        try { p.start = start_text(parse_start(it->get<std::string>())); }
        catch (const InputError&) { bad(file, "start", "expected \"random\", \"fixed\" or \"fixed:NODE\""); }
    }
    if (j.contains("mu")) p.mu = get_num(j, file, "mu");
    if (j.contains("gamma")) p.gamma = get_num(j, file, "gamma");
    if (j.contains("epsilon")) p.epsilon = get_num(j, file, "epsilon");
    if (auto it = j.find("gamma_per_second"); it != j.end()) {
        if (!it->is_boolean()) bad(file, "gamma_per_second", "expected true or false");
        p.gamma_per_second = it->get<bool>();
    }
    if (j.contains("episodes")) p.episodes = int(get_int(j, file, "episodes", 0, 2147483647L));
    if (j.contains("max_steps")) p.max_steps = int(get_int(j, file, "max_steps", 0, 2147483647L));
    const auto& q = need(j, file, "q");
    size_t want = size_t(p.contexts()) * size_t(p.edges);
    if (!q.is_array()) bad(file, "q", "expected an array of numbers");
    if (q.size() != want)
        bad(file, "q", "expected " + std::to_string(want) + " values (" + std::to_string(p.contexts()) + " contexts x " +
                           std::to_string(p.edges) + " edges), got " + std::to_string(q.size()));
    p.q.reserve(want);
    for (size_t i = 0; i < q.size(); ++i) {
        if (!q[i].is_number() || !std::isfinite(q[i].get<double>()))
            bad(file, "q", "entry " + std::to_string(i) + " is not a finite number");
        p.q.push_back(q[i].get<double>());
    }
    if (auto it = j.find("graph_shape"); it != j.end()) {
        if (!it->is_string() || it->get<std::string>().size() > 64) bad(file, "graph_shape", "expected a short string");
        p.graph_shape = it->get<std::string>();
    }
    if (auto it = j.find("q_hash"); it != j.end()) {
        if (!it->is_string()) bad(file, "q_hash", "expected a string");
        if (it->get<std::string>() != q_table_hash(p))
            bad(file, "q_hash", "does not match the table (the file was changed or damaged)");
    }
    return p;
}

Policy policy_from_text(std::string_view text, const std::string& file) {
    nlohmann::json j;
    try {
        j = nlohmann::json::parse(text.begin(), text.end());
    } catch (const nlohmann::json::parse_error& e) {
        throw ParseError(file, 0, long(e.byte), std::string("not valid JSON: ") + e.what());
    } catch (const nlohmann::json::exception& e) {  // e.g. out_of_range 406: a number too large (found by fuzzing)
        throw ParseError(file, 0, std::string("not valid JSON: ") + e.what());
    }
    return policy_from_json(j, file);
}

}  // namespace mograph
