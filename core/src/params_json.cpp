// The JSON dialect of params_json.hpp: one reader and one writer per parameter set.
#include "mograph/params_json.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>

#include "mograph/error.hpp"
#include "mograph/experiment.hpp"
#include "mograph/graph_build.hpp"
#include "mograph/grid_image.hpp"
#include "mograph/limits.hpp"
#include "mograph/training_spec.hpp"

namespace mograph {

using nlohmann::json;

namespace {

// Reads the fields of one JSON object, naming each as "where.key" in errors. Old spellings are
// accepted through renamed(); no_others() refuses whatever was not read.
class Fields {
public:
    Fields(const json& obj, std::string where, Deprecations* deprecated)
        : obj_(obj), where_(std::move(where)), deprecated_(deprecated) {
        if (!obj.is_object()) throw InputError((where_.empty() ? std::string("the request") : where_) + " must be a JSON object");
    }
    Fields& renamed(const std::string& old_key, const std::string& key) {
        old_[key] = old_key;
        return *this;
    }
    double number(const std::string& key, double fallback) {
        const json* v = find(key);
        if (!v) return fallback;
        if (!v->is_number()) throw InputError(path(key) + " must be a number");
        return v->get<double>();
    }
    long whole(const std::string& key, long fallback) {
        const json* v = find(key);
        if (!v) return fallback;
        const double d = v->is_number() ? v->get<double>() : NAN;
        if (!v->is_number_integer() && !(std::isfinite(d) && d == std::floor(d)))
            throw InputError(path(key) + " must be a whole number");
        if (!(std::abs(d) <= 1e15)) throw InputError(path(key) + " is out of range");
        return v->is_number_integer() ? v->get<long>() : long(d);
    }
    uint64_t unsigned_whole(const std::string& key, uint64_t fallback) {
        const json* v = find(key);
        if (!v) return fallback;
        if (!v->is_number_unsigned() && !(v->is_number_integer() && v->get<long long>() >= 0))
            throw InputError(path(key) + " must be a non-negative whole number");
        return v->get<uint64_t>();
    }
    bool flag(const std::string& key, bool fallback) {
        const json* v = find(key);
        if (!v) return fallback;
        if (!v->is_boolean()) throw InputError(path(key) + " must be true or false");
        return v->get<bool>();
    }
    std::string text(const std::string& key, const std::string& fallback) {
        const json* v = find(key);
        if (!v) return fallback;
        if (!v->is_string()) throw InputError(path(key) + " must be a string");
        return v->get<std::string>();
    }
    // A JSON array (null when absent); `each` reads every item, naming it "key[i]" in errors.
    template <class F> bool list(const std::string& key, F&& each) {
        const json* v = find(key);
        if (!v) return false;
        if (!v->is_array()) throw InputError(path(key) + " must be a list");
        for (size_t i = 0; i < v->size(); ++i) each((*v)[i], path(key) + "[" + std::to_string(i) + "]");
        return true;
    }
    const json* object(const std::string& key) {
        const json* v = find(key);
        if (v && !v->is_object()) throw InputError(path(key) + " must be a JSON object");
        return v;
    }
    void no_others() const {
        for (auto it = obj_.begin(); it != obj_.end(); ++it)
            if (!read_.count(it.key())) {
                std::string list;
                for (const auto& k : names_) list += (list.empty() ? "" : ", ") + k;
                throw InputError("unknown field " + path(it.key()) + " (expected " + list + ")");
            }
    }

private:
    // The value under `key` (or its old spelling, noted as deprecated); null counts as absent.
    const json* find(const std::string& key) {
        names_.insert(key);
        read_.insert(key);
        const json* v = present(key);
        auto old = old_.find(key);
        if (old == old_.end()) return v;
        read_.insert(old->second);
        const json* o = present(old->second);
        if (o && v) throw InputError("give " + path(key) + " or its old name " + path(old->second) + ", not both");
        if (o && deprecated_) deprecated_->push_back("'" + old->second + "' is now '" + key + "'");
        return o ? o : v;
    }
    const json* present(const std::string& key) const {
        auto it = obj_.find(key);
        return it == obj_.end() || it->is_null() ? nullptr : &*it;
    }
    std::string path(const std::string& key) const { return where_.empty() ? key : where_ + "." + key; }

    const json& obj_;
    std::string where_;
    Deprecations* deprecated_;
    std::map<std::string, std::string> old_;  // key -> its old spelling
    std::set<std::string> read_, names_;      // every key looked at / the current names
};

void read_graph_params(Fields& f, GraphParams& p) {
    f.renamed("window", "window_seconds").renamed("blend", "blend_seconds");
    p.fps = f.number("fps", p.fps);
    p.window_seconds = f.number("window_seconds", p.window_seconds);
    p.blend_seconds = f.number("blend_seconds", p.blend_seconds);
    p.ratio = f.number("ratio", p.ratio);
    p.threshold = f.number("threshold", p.threshold);
    const long gap = f.whole("min_clip_gap_frames", p.min_clip_gap_frames);
    p.min_clip_gap_frames = gap < 0 ? -1 : gap > 1000000 ? 1000001 : int(gap);  // check_params names the range
}

void read_load_options(Fields& f, LoadOptions& o) {
    o.drop_tpose = f.flag("drop_tpose", o.drop_tpose);
    o.bvh_unit_scale = f.number("bvh_unit_scale", o.bvh_unit_scale);
    o.amc_fps = f.number("amc_fps", o.amc_fps);
    const std::string positions = f.text("bvh_positions", bvh_positions_name(o.bvh_positions));
    try {
        o.bvh_positions = parse_bvh_positions(positions);
    } catch (const InputError&) {
        throw InputError("params.bvh_positions must be \"add\", \"replace\" or \"auto\", got \"" + positions + "\"");
    }
    o.root_joint = f.text("root_joint", o.root_joint);
}

std::string shown(double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%g", v);
    return b;
}

void check_range(bool ok, const std::string& sentence) {
    if (!ok) throw InputError(sentence);
}

// The server's old training request nested the learner's fields under "params": lift them to
// the top level (a field given in both places is refused).
json flattened_spec(const json& spec, Deprecations* deprecated) {
    if (!spec.is_object() || !spec.contains("params")) return spec;
    const json& inner = spec["params"];
    if (!inner.is_object()) throw InputError("params must be a JSON object (better: give its fields at the top level)");
    json flat = spec;
    flat.erase("params");
    for (auto it = inner.begin(); it != inner.end(); ++it) {
        if (flat.contains(it.key())) throw InputError("give " + it.key() + " at the top level or in params, not both");
        flat[it.key()] = *it;
    }
    if (deprecated) deprecated->push_back("'params' is gone: give its fields (max_steps, mu, ...) at the top level of the training spec");
    return flat;
}

}  // namespace

// ---- range checks ------------------------------------------------------------------------------

void check_params(const GraphParams& p) {
    check_range(p.fps > 0 && p.fps <= 1000, "params.fps must be in (0, 1000]");
    check_range(p.window_seconds > 0 && p.window_seconds <= 10, "params.window_seconds must be in (0, 10] seconds");
    check_range(p.blend_seconds >= 0 && p.blend_seconds <= 10,
                "params.blend_seconds must be in [0, 10] seconds (0 = the window)");
    check_range(p.ratio > 0 && p.ratio <= 1, "params.ratio must be in (0, 1]");
    check_range(std::isfinite(p.threshold) && p.threshold >= 0, "params.threshold must be >= 0 (0 = none)");
    check_range(p.min_clip_gap_frames >= 0 && p.min_clip_gap_frames <= 1000000,
                "params.min_clip_gap_frames must be in [0, 1000000] (0 = the window)");
}

void check_params(const LoadOptions& o) {
    check_range(std::isfinite(o.bvh_unit_scale) && o.bvh_unit_scale >= 0, "params.bvh_unit_scale must be >= 0 (0 = detect)");
    check_range(o.amc_fps >= limits().min_fps && o.amc_fps <= limits().max_fps,
                "params.amc_fps must be in [" + shown(limits().min_fps) + ", " + shown(limits().max_fps) + "] Hz");
    check_range(o.root_joint.size() <= 1024, "params.root_joint must be a joint name (at most 1024 bytes)");
}

void check_params(const TrainingSpec& t) {
    check_range(!t.schedule.segments.empty(), "the training schedule has no segments");
    for (const auto& s : t.schedule.segments)
        check_range(s.unit == SegmentUnit::Episodes, "a training schedule counts episodes, not steps or seconds");
    check_range(t.schedule.total() <= double(limits().max_episodes),
                "the training schedule has more than " + std::to_string(limits().max_episodes) +
                    " episodes (limits().max_episodes)");
    if (t.env.mode == StateMode::Relative)
        check_range(t.env.bins >= 2 && t.env.bins <= 4096, "bins must be in [2, 4096]");
    check_q_params(t.q);
    check_range(t.schedule.total() * t.q.max_steps <= 2e9, "episodes x max_steps is too large for one training job");
}

void check_params(const ExperimentOptions& o) {
    check_range(!o.ratios.empty() && !o.experiments.empty() && !o.modes.empty() && !o.starts.empty(),
                "ratios, experiments, modes and starts each need at least one entry");
    for (double r : o.ratios) check_range(r > 0 && r <= 1, "ratios must be in (0, 1]");
    for (const auto& e : o.experiments) training_preset(e);  // throws the list of presets
    check_range(o.seeds >= 1 && o.seeds <= 1000, "seeds must be in [1, 1000]");
    check_range(o.episodes >= 1 && o.episodes <= limits().max_episodes,
                "episodes must be in [1, " + std::to_string(limits().max_episodes) + "]");
    check_range(o.bins >= 2 && o.bins <= 4096, "bins must be in [2, 4096]");
    check_q_params(resolved(o.q, StateMode::Paper));
    check_q_params(resolved(o.q, StateMode::Relative));
    GraphParams g = o.graph;
    g.ratio = o.ratios.front();
    check_params(g);
    check_range(o.replay_seconds > 0 && o.replay_seconds <= 3600, "replay_seconds must be in (0, 3600]");
    check_range(o.heading_seconds > 0 && o.heading_seconds <= 3600, "heading_seconds must be in (0, 3600]");
    check_range(o.heading_lead_in >= 0 && o.heading_lead_in <= 3600, "heading_lead_in must be in [0, 3600]");
    check_range(o.course_lookahead >= 0 && o.course_lookahead <= 1000, "course_lookahead must be in [0, 1000] metres");
    const double runs = double(o.ratios.size() * o.experiments.size() * o.modes.size() * o.starts.size()) * o.seeds;
    check_range(runs * double(o.episodes) * o.q.max_steps <= 2e10,
                "the experiments would take more than 2e10 training steps: fewer seeds, episodes or configurations");
}

// ---- readers -----------------------------------------------------------------------------------

GraphParams graph_params_from_json(const json& params, Deprecations* deprecated) {
    Fields f(params, "params", deprecated);
    GraphParams p;
    read_graph_params(f, p);
    f.no_others();
    check_params(p);
    return p;
}

LoadOptions load_options_from_json(const json& options) {
    Fields f(options, "options", nullptr);
    LoadOptions o;
    read_load_options(f, o);
    f.no_others();
    check_params(o);
    return o;
}

GraphRequest graph_request_from_json(const json& params, Deprecations* deprecated) {
    Fields f(params, "params", deprecated);
    GraphRequest r;
    read_graph_params(f, r.graph);
    read_load_options(f, r.load);
    f.no_others();
    check_params(r.graph);
    check_params(r.load);
    return r;
}

TrainingSpec training_spec_from_json(const json& spec, Deprecations* deprecated) {
    const json flat = flattened_spec(spec, deprecated);
    Fields f(flat, "", deprecated);
    f.renamed("learning_rate", "mu");
    TrainingSpec t;
    const std::string schedule = f.text("schedule", "exp1");
    const long episodes = f.whole("episodes", 0);
    t.env.mode = parse_mode(f.text("mode", "paper"));
    t.env.bins = int(std::max(-1L, std::min(f.whole("bins", t.env.bins), 1L << 20)));
    t.env.reward_joint = f.text("reward_joint", t.env.reward_joint);
    t.q.seed = f.unsigned_whole("seed", t.q.seed);
    t.q.max_steps = int(std::max(-1L, std::min(f.whole("max_steps", t.q.max_steps), 1L << 30)));
    t.q.mu = f.number("mu", t.q.mu);
    t.q.gamma = f.number("gamma", t.q.gamma);
    t.q.epsilon = f.number("epsilon", t.q.epsilon);
    t.q.gamma_per_second = f.flag("gamma_per_second", t.q.gamma_per_second);
    t.q.start = parse_start(f.text("start", "random"));
    f.no_others();
    check_range(episodes >= 0 && episodes <= limits().max_episodes,
                "episodes must be in [0, " + std::to_string(limits().max_episodes) + "] (0 = the schedule's own)");
    t.schedule = parse_training_schedule(schedule);
    if (episodes > 0) t.schedule = scaled_to(t.schedule, episodes);
    t.q = resolved(t.q, t.env.mode);  // the mode's mu and epsilon, so equal requests write equal JSON
    check_params(t);
    return t;
}

ExperimentOptions experiment_options_from_json(const json& options) {
    Fields f(options, "", nullptr);
    ExperimentOptions o;
    auto number_of = [](const json& v, const std::string& where) {
        if (!v.is_number()) throw InputError(where + " must be a number");
        return v.get<double>();
    };
    auto text_of = [](const json& v, const std::string& where) {
        if (!v.is_string()) throw InputError(where + " must be a string");
        return v.get<std::string>();
    };
    std::vector<double> ratios;
    if (f.list("ratios", [&](const json& v, const std::string& w) { ratios.push_back(number_of(v, w)); })) o.ratios = ratios;
    std::vector<std::string> exps;
    if (f.list("experiments", [&](const json& v, const std::string& w) { exps.push_back(text_of(v, w)); })) o.experiments = exps;
    std::vector<StateMode> modes;
    if (f.list("modes", [&](const json& v, const std::string& w) { modes.push_back(parse_mode(text_of(v, w))); })) o.modes = modes;
    std::vector<StartSpec> starts;
    if (f.list("starts", [&](const json& v, const std::string& w) { starts.push_back(parse_start(text_of(v, w))); })) o.starts = starts;
    o.seeds = int(std::max(-1L, std::min(f.whole("seeds", o.seeds), 1L << 20)));
    o.q.seed = f.unsigned_whole("seed", o.q.seed);
    o.episodes = std::max(-1L, std::min(f.whole("episodes", o.episodes), 1L << 30));
    o.q.max_steps = int(std::max(-1L, std::min(f.whole("max_steps", o.q.max_steps), 1L << 30)));
    o.q.mu = f.number("mu", o.q.mu);
    o.q.gamma = f.number("gamma", o.q.gamma);
    o.q.epsilon = f.number("epsilon", o.q.epsilon);
    o.q.gamma_per_second = f.flag("gamma_per_second", o.q.gamma_per_second);
    o.bins = int(std::max(-1L, std::min(f.whole("bins", o.bins), 1L << 20)));
    o.replay_seconds = f.number("replay_seconds", o.replay_seconds);
    o.heading_seconds = f.number("heading_seconds", o.heading_seconds);
    o.heading_lead_in = f.number("heading_lead_in", o.heading_lead_in);
    const std::string steering = f.text("steering", "exact");
    if (steering != "exact" && steering != "bins") throw InputError("steering must be \"exact\" or \"bins\", got '" + steering + "'");
    o.steering = steering == "exact" ? Steering::ExactAngle : Steering::Bins;
    o.course_lookahead = f.number("course_lookahead", o.course_lookahead);
    o.label = f.text("label", o.label);
    if (const json* g = f.object("params")) {
        if (g->contains("ratio")) throw InputError("params.ratio: the experiments set the ratio from ratios");
        o.graph = graph_params_from_json(*g);
    }
    f.no_others();
    check_params(o);
    return o;
}

// ---- writers -----------------------------------------------------------------------------------

json graph_params_json(const GraphParams& p) {
    return {{"fps", p.fps}, {"window_seconds", p.window_seconds}, {"blend_seconds", p.blend_seconds},
            {"ratio", p.ratio}, {"threshold", p.threshold}, {"min_clip_gap_frames", p.min_clip_gap_frames}};
}

json load_options_json(const LoadOptions& o) {
    json j = {{"drop_tpose", o.drop_tpose}, {"bvh_unit_scale", o.bvh_unit_scale}, {"amc_fps", o.amc_fps}};
    // Written only when not the default, so requests without them keep their ids.
    if (o.bvh_positions != BvhPositions::Auto) j["bvh_positions"] = bvh_positions_name(o.bvh_positions);
    if (!o.root_joint.empty()) j["root_joint"] = o.root_joint;
    return j;
}

json graph_request_json(const GraphRequest& r) {
    json j = graph_params_json(r.graph);
    j.update(load_options_json(r.load));
    return j;
}

json training_spec_json(const TrainingSpec& t) {
    json j = {{"schedule", t.schedule.text()}, {"mode", mode_name(t.env.mode)}, {"seed", t.q.seed},
              {"max_steps", t.q.max_steps}, {"mu", t.q.mu}, {"gamma", t.q.gamma}, {"epsilon", t.q.epsilon},
              {"gamma_per_second", t.q.gamma_per_second}};
    if (t.env.mode == StateMode::Relative) j["bins"] = t.env.bins;  // paper mode has no bins
    if (!t.env.reward_joint.empty()) j["reward_joint"] = t.env.reward_joint;
    if (t.q.start.fixed()) j["start"] = start_text(t.q.start);  // random starts: as before, same ids
    return j;
}

json experiment_options_json(const ExperimentOptions& o) {
    json modes = json::array(), starts = json::array();
    for (StateMode m : o.modes) modes.push_back(mode_name(m));
    for (const StartSpec& st : o.starts) starts.push_back(start_text(st));
    json graph = graph_params_json(o.graph);
    graph.erase("ratio");
    json j = {{"ratios", o.ratios}, {"experiments", o.experiments}, {"modes", modes}, {"starts", starts},
              {"seeds", o.seeds}, {"seed", o.q.seed}, {"episodes", o.episodes}, {"max_steps", o.q.max_steps},
              {"gamma", o.q.gamma}, {"gamma_per_second", o.q.gamma_per_second}, {"bins", o.bins},
              {"replay_seconds", o.replay_seconds}, {"heading_seconds", o.heading_seconds},
              {"heading_lead_in", o.heading_lead_in}, {"steering", o.steering == Steering::ExactAngle ? "exact" : "bins"},
              {"course_lookahead", o.course_lookahead}, {"label", o.label}, {"params", graph}};
    if (o.q.mu >= 0) j["mu"] = o.q.mu;  // else each mode's own default
    if (o.q.epsilon >= 0) j["epsilon"] = o.q.epsilon;
    return j;
}

json report_json(const GraphBuildReport& r) {
    json stages = json::object();
    for (const auto& [name, s] : r.stage_seconds) stages[name] = s;
    return {{"clips", r.clips}, {"frames", r.frames}, {"window_frames", r.window_frames},
            {"blend_frames", r.blend_frames}, {"pairs", r.pairs}, {"local_minima", r.local_minima},
            {"selected", r.selected}, {"transitions_skipped", r.transitions_skipped},
            {"nodes_before", r.nodes_before}, {"edges_before", r.edges_before},
            {"transition_edges_before", r.transition_edges_before}, {"nodes_after", r.nodes_after},
            {"edges_after", r.edges_after}, {"transition_edges_after", r.transition_edges_after},
            {"frames_kept", r.frames_kept}, {"frames_kept_share", r.frames_kept_share},
            {"stage_seconds", stages}, {"seconds", r.seconds}, {"message", r.message}};
}

json grid_json(const GridImage& g) {
    return {{"width", g.width}, {"height", g.height}, {"block", g.block}, {"window_frames", g.window},
            {"grey_scale", g.grey_scale}, {"local_minima", g.local_minima}, {"selected", g.selected},
            {"offset", g.offset}};
}

// Per-element objects of the summary and the graph file are built with emplace: each value is
// made in place, where an initializer list makes and destroys a [key, value] array per field
// (~16 json destructions per value). That mattered in the browser's threaded module: its
// exceptions are JavaScript ones, so every destruction there was a call out to JavaScript and
// back (129,866 for the walker's summary; about 27,000 now).
json edge_json(const GraphEdge& e) {
    json o = json::object();
    o.emplace("from", e.from);
    o.emplace("to", e.to);
    o.emplace("kind", e.kind == EdgeKind::Original ? "original" : "transition");
    o.emplace("clip_a", e.clip_a);
    o.emplace("a_first", e.a_first);
    o.emplace("a_last", e.a_last);
    o.emplace("clip_b", e.clip_b);
    o.emplace("b_first", e.b_first);
    o.emplace("b_last", e.b_last);
    o.emplace("frames", e.frames);
    o.emplace("duration", e.duration);
    o.emplace("dx", e.dx);
    o.emplace("dz", e.dz);
    o.emplace("dyaw", e.dyaw);
    o.emplace("distance", e.distance);
    return o;
}

namespace {

// Per clip: the frame ranges [first, last] that the graph's original edges play, merged.
std::vector<std::vector<std::pair<int, int>>> kept_frames(const MotionGraph& g) {
    std::vector<std::vector<std::pair<int, int>>> kept(g.clips.size());
    for (const GraphEdge& e : g.edges)
        if (e.kind == EdgeKind::Original && e.clip_a >= 0 && e.clip_a < int(kept.size()))
            kept[size_t(e.clip_a)].push_back({e.a_first, e.a_last});
    for (auto& ranges : kept) {
        std::sort(ranges.begin(), ranges.end());
        std::vector<std::pair<int, int>> merged;
        for (const auto& r : ranges)
            if (!merged.empty() && r.first <= merged.back().second) merged.back().second = std::max(merged.back().second, r.second);
            else merged.push_back(r);
        ranges = merged;
    }
    return kept;
}

}  // namespace

json graph_summary_json(const MotionGraph& g, const GraphBuildReport* report, const GridImage* grid, bool elements) {
    json clips = json::array();
    const auto kept = kept_frames(g);
    for (size_t c = 0; c < g.clips.size(); ++c) {
        json ranges = json::array();
        for (const auto& [first, last] : kept[c]) ranges.push_back({first, last});
        const Motion& m = g.clips[c];
        clips.push_back({{"name", m.name}, {"frames", m.frames()}, {"fps", m.fps}, {"kept_frames", ranges}});
    }
    int transitions = 0;
    long original_frames = 0;
    for (const GraphEdge& e : g.edges) {
        if (e.kind == EdgeKind::Transition) ++transitions;
        else original_frames += e.a_last - e.a_first;
    }
    json j = {{"version", MotionGraph::kFormatVersion}, {"params", graph_params_json(g.params)},
              {"node_count", g.node_count()}, {"edge_count", g.edge_count()}, {"transition_count", transitions},
              {"clip_count", int(g.clips.size())}, {"frames_in_original_edges", original_frames},
              {"clips", std::move(clips)}};
    if (elements) {
        json nodes = json::array(), edges = json::array();
        nodes.get_ref<json::array_t&>().reserve(g.nodes.size());
        edges.get_ref<json::array_t&>().reserve(g.edges.size());
        for (const GraphNode& v : g.nodes) {
            json o = json::object();
            o.emplace("clip", v.clip);
            o.emplace("frame", v.frame);
            nodes.push_back(std::move(o));
        }
        for (const GraphEdge& e : g.edges) edges.push_back(edge_json(e));
        j["nodes"] = std::move(nodes);
        j["edges"] = std::move(edges);
    }
    if (report) j["report"] = report_json(*report);
    if (grid) j["grid"] = grid_json(*grid);
    return j;
}

GraphColumns graph_columns(const MotionGraph& g) {
    GraphColumns c;
    for (const GraphNode& v : g.nodes) {
        c.node_clip.push_back(v.clip);
        c.node_frame.push_back(v.frame);
    }
    for (const GraphEdge& e : g.edges) {
        c.from.push_back(e.from);
        c.to.push_back(e.to);
        c.kind.push_back(e.kind == EdgeKind::Original ? 0 : 1);
        c.clip_a.push_back(e.clip_a);
        c.a_first.push_back(e.a_first);
        c.a_last.push_back(e.a_last);
        c.clip_b.push_back(e.clip_b);
        c.b_first.push_back(e.b_first);
        c.b_last.push_back(e.b_last);
        c.frames.push_back(e.frames);
        c.duration.push_back(e.duration);
        c.dx.push_back(e.dx);
        c.dz.push_back(e.dz);
        c.dyaw.push_back(e.dyaw);
        c.distance.push_back(e.distance);
    }
    return c;
}

}  // namespace mograph
