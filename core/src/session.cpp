// Session: plain-data glue over the core for the browser and the server (see session.hpp).
#include "mograph/session.hpp"

#include <cmath>
#include <cstring>
#include <limits>

#include "mograph/error.hpp"
#include "mograph/kinematics.hpp"
#include "mograph/environment.hpp"
#include "mograph/graph_build.hpp"
#include "mograph/graph_io.hpp"
#include "mograph/grid_image.hpp"
#include "mograph/params_json.hpp"
#include "mograph/policy.hpp"
#include "mograph/q_learning.hpp"
#include "mograph/rollout.hpp"
#include "mograph/synthesis.hpp"
#include "mograph/bvh.hpp"
#include "mograph/schedule.hpp"
#include "mograph/synthetic.hpp"
#include "mograph/value_iteration.hpp"

namespace mograph {

namespace {

template <class T> T get_or(const nlohmann::json& j, const char* key, T fallback) {
    if (!j.contains(key) || j[key].is_null()) return fallback;
    try {
        return j[key].get<T>();
    } catch (const nlohmann::json::exception&) {
        throw InputError(std::string("parameter '") + key + "' has the wrong type: " + j[key].dump());
    }
}

}  // namespace

// ---- session --------------------------------------------------------------------------------

struct Session::Impl {
    std::vector<Motion> motions;
    std::unique_ptr<MotionGraph> graph;
    nlohmann::json build_report = nlohmann::json::object();  // timings and sizes of the last build
    std::unique_ptr<GridImage> grid;                           // painted by the last build

    // Learning: the environment the learner and the policy were made for (it points into graph).
    std::unique_ptr<Environment> env;
    std::unique_ptr<QLearner> learner;
    std::unique_ptr<Policy> policy;
    Schedule training;
    QParams qparams;
    size_t returns_reported = 0;
    std::unique_ptr<Motion> last_rollout;

    // Steering: its own relative-mode environment and exact (value iteration) policy.
    std::unique_ptr<Environment> steer_env;
    std::unique_ptr<Policy> steer_policy;
    int steer_node = 0;
    int steer_last_edge = -1;
    PlanarTransform steer_T;

    void drop_learning() {
        learner.reset();
        policy.reset();
        env.reset();
        returns_reported = 0;
    }
    void drop_graph() {
        drop_learning();
        steer_policy.reset();
        steer_env.reset();
        last_rollout.reset();
        graph.reset();
        grid.reset();
    }
    const MotionGraph& need_graph() const {
        if (!graph) throw InputError("no motion graph yet: build one first");
        return *graph;
    }
};

Session::Session() : impl_(std::make_unique<Impl>()) { }
Session::~Session() = default;

nlohmann::json Session::load_walker() {
    std::vector<Motion> m;
    m.push_back(make_walker());
    impl_->motions = std::move(m);
    impl_->drop_graph();
    return motions_json();
}

nlohmann::json Session::load_files(const std::vector<NamedBytes>& files, const LoadOptions& options) {
    if (files.empty()) throw InputError("no files given");
    std::vector<Motion> m = load_motions_from_bytes(files, options);  // throws before we change anything
    if (m.empty()) throw InputError("the files hold no motion (an ASF needs its AMC files)");
    impl_->motions = std::move(m);
    impl_->drop_graph();
    return motions_json();
}

nlohmann::json Session::motions_json() const {
    nlohmann::json a = nlohmann::json::array();
    for (const Motion& m : impl_->motions)
        a.push_back({{"name", m.name}, {"format", m.format}, {"frames", m.frames()}, {"fps", m.fps},
                     {"joints", m.joints()}, {"duration", m.duration()}, {"unit", m.unit}});
    return a;
}

int Session::motion_count() const { return int(impl_->motions.size()); }

const Motion& Session::motion(int i) const {
    if (i < 0 || i >= motion_count())
        throw InputError("no motion " + std::to_string(i) + " (" + std::to_string(motion_count()) + " loaded)");
    return impl_->motions[size_t(i)];
}

ViewerFrames Session::motion_frames(int i) const { return viewer_frames(motion(i)); }

}  // namespace mograph

namespace mograph {

// ---- learning -------------------------------------------------------------------------------


nlohmann::json Session::start_training(const nlohmann::json& spec) {
    const MotionGraph& g = impl_->need_graph();
    if (!spec.is_object()) throw InputError("training spec must be a JSON object");
    Schedule schedule = parse_training_schedule(get_or<std::string>(spec, "schedule", "exp1"));
    long episodes = get_or<long>(spec, "episodes", 0);
    if (episodes < 0) throw InputError("episodes must be positive");
    if (episodes > 0) schedule = scaled_to(schedule, episodes);
    EnvOptions eo;
    eo.mode = parse_mode(get_or<std::string>(spec, "mode", "paper"));
    eo.bins = get_or<int>(spec, "bins", eo.bins);
    eo.reward_joint = get_or<std::string>(spec, "reward_joint", "");
    QParams q;
    q.max_steps = get_or<int>(spec, "max_steps", q.max_steps);
    q.mu = get_or<double>(spec, "learning_rate", q.mu);
    q.gamma = get_or<double>(spec, "gamma", q.gamma);
    q.epsilon = get_or<double>(spec, "epsilon", q.epsilon);
    q.gamma_per_second = get_or<bool>(spec, "gamma_per_second", q.gamma_per_second);
    q.seed = get_or<uint64_t>(spec, "seed", q.seed);
    check_q_params(resolved(q, eo.mode));  // mu, epsilon < 0 mean the mode's defaults

    auto env = std::make_unique<Environment>(g, eo);  // throws on dead ends, bad bins ...
    auto learner = std::make_unique<QLearner>(*env, schedule, q);
    impl_->drop_learning();
    impl_->env = std::move(env);
    impl_->learner = std::move(learner);
    impl_->training = schedule;
    impl_->qparams = q;
    return {{"episodes", impl_->learner->total_episodes()}, {"schedule", schedule.text()},
            {"mode", mode_name(eo.mode)}, {"contexts", impl_->learner->contexts()}};
}

nlohmann::json Session::train_chunk(int n) {
    if (!impl_->learner) throw InputError("no training started");
    if (n <= 0) throw InputError("train_chunk needs a positive episode count");
    QLearner& L = *impl_->learner;
    L.train_some(n);
    const std::vector<double>& r = L.returns();
    std::vector<double> fresh(r.begin() + long(impl_->returns_reported), r.end());
    impl_->returns_reported = r.size();
    impl_->policy = std::make_unique<Policy>(L.policy());
    return {{"done", L.episodes_done()}, {"total", L.total_episodes()}, {"finished", L.done()},
            {"steps", L.steps_done()}, {"returns", fresh}};
}

std::string Session::q_hash() const { return impl_->policy ? q_table_hash(*impl_->policy) : std::string(); }

nlohmann::json Session::load_policy(const nlohmann::json& j) {
    const MotionGraph& g = impl_->need_graph();
    const nlohmann::json& pj = j.is_object() && j.contains("policy") ? j["policy"] : j;
    auto policy = std::make_unique<Policy>(policy_from_json(pj, "policy"));
    check_policy_matches(*policy, g);
    EnvOptions eo;  // the environment the server trained it in (pipeline.cpp's make_env)
    eo.mode = policy->mode;
    if (policy->mode == StateMode::Relative) eo.bins = policy->bins;
    auto env = std::make_unique<Environment>(g, eo);
    impl_->drop_learning();
    impl_->env = std::move(env);
    impl_->policy = std::move(policy);
    const Policy& p = *impl_->policy;
    return {{"hash", q_table_hash(p)}, {"mode", mode_name(p.mode)}, {"contexts", p.contexts()},
            {"episodes", p.episodes}, {"schedule", p.schedule}};
}

nlohmann::json Session::value_iteration() {
    const MotionGraph& g = impl_->need_graph();
    // The exact optimum exists for relative mode: switch to it (keeping bins if relative already).
    EnvOptions eo;
    eo.mode = StateMode::Relative;
    if (impl_->env && impl_->env->options().mode == StateMode::Relative) eo = impl_->env->options();
    auto env = std::make_unique<Environment>(g, eo);
    ViParams vp;
    vp.gamma = impl_->qparams.gamma;
    vp.gamma_per_second = impl_->qparams.gamma_per_second;
    ViResult r = value_iteration_relative(*env, vp);
    auto policy = std::make_unique<Policy>(vi_policy(*env, r));
    impl_->drop_learning();
    impl_->env = std::move(env);
    impl_->policy = std::move(policy);
    return {{"iterations", r.iterations}, {"residual", r.residual}, {"converged", r.converged},
            {"mean_reward", model_mean_reward(*impl_->env, r.q, 50)}, {"hash", q_table_hash(*impl_->policy)}};
}

}  // namespace mograph

namespace mograph {

// ---- rollout, export, steering --------------------------------------------------------------

namespace {

// Root on the ground per frame, and which edge each frame plays (from synthesize's trace).
void fill_replay(Session::Replay& out, const Motion& m, const std::vector<int>& path,
                 const std::vector<int>& first_frame, const std::vector<double>& target_per_edge) {
    out.frames = viewer_frames(m);
    const int F = m.frames();
    out.trajectory.assign(size_t(F) * 3, 0.f);
    for (int f = 0; f < F; ++f) {
        out.trajectory[size_t(f) * 3] = float(m.root_position[f].x());
        out.trajectory[size_t(f) * 3 + 2] = float(m.root_position[f].z());
    }
    out.edge.assign(size_t(F), path.empty() ? -1 : path.front());
    out.target.assign(size_t(F) * 2, 0.f);
    for (size_t i = 0; i < path.size(); ++i) {
        int begin = first_frame[i], end = i + 1 < path.size() ? first_frame[i + 1] : F;
        double tx, tz;
        direction_vector(target_per_edge[i], tx, tz);
        for (int f = std::max(0, begin); f < std::min(end, F); ++f) {
            out.edge[size_t(f)] = path[i];
            out.target[size_t(f) * 2] = float(tx);
            out.target[size_t(f) * 2 + 1] = float(tz);
        }
    }
}

}  // namespace

Session::Replay Session::rollout(const std::string& replay_schedule, uint64_t seed) {
    const MotionGraph& g = impl_->need_graph();
    if (!impl_->policy || !impl_->env) throw InputError("no policy yet: train first (or run value iteration)");
    Schedule replay = parse_replay_schedule(replay_schedule);
    RolloutOptions opt;
    opt.seed = seed;
    mograph::RolloutResult r = mograph::rollout(*impl_->env, *impl_->policy, replay, opt);
    if (r.edges.empty()) throw InputError("the replay schedule played no edge");
    SynthesisTrace trace;
    Motion m = synthesize(g, r.edges, PlanarTransform{}, &trace);
    m.name = "rollout";
    Replay out;
    fill_replay(out, m, r.edges, trace.edge_first_frame, r.target);
    out.mean_reward = mean_reward(r);
    out.steps = r.steps();
    impl_->last_rollout = std::make_unique<Motion>(std::move(m));
    return out;
}

std::string Session::export_bvh() const {
    if (!impl_->last_rollout) throw InputError("nothing to export yet: replay a policy first");
    return write_bvh(*impl_->last_rollout);
}

void Session::steer_reset() {
    const MotionGraph& g = impl_->need_graph();
    if (!impl_->steer_policy) {
        EnvOptions eo;
        eo.mode = StateMode::Relative;
        auto env = std::make_unique<Environment>(g, eo);
        ViResult r = value_iteration_relative(*env, ViParams{});
        impl_->steer_policy = std::make_unique<Policy>(vi_policy(*env, r));
        impl_->steer_env = std::move(env);
    }
    impl_->steer_node = 0;
    impl_->steer_last_edge = -1;
    impl_->steer_T = PlanarTransform{};
}

Session::Replay Session::steer_step(double target_angle) {
    const MotionGraph& g = impl_->need_graph();
    if (!impl_->steer_policy) steer_reset();
    if (!std::isfinite(target_angle)) throw InputError("steering angle is not a number");
    Impl& I = *impl_;
    // Where the character stands and faces now: the last synthesized frame (or the start node).
    Pose pose = I.steer_env->start_pose(I.steer_node);
    if (I.steer_last_edge >= 0) {
        Motion last = edge_clip(g, I.steer_last_edge);
        int f = last.frames() - 1;
        Vec3 root = I.steer_T.apply(last.root_position[f]);
        pose.x = root.x();
        pose.z = root.z();
        pose.yaw = yaw_of(I.steer_T.apply(last.rot(f, 0)));
    }
    int ctx = I.steer_env->bin_of(relative_angle(target_angle, pose.yaw));
    int e = I.steer_policy->greedy_edge(g, I.steer_node, ctx);
    if (e < 0) throw InputError("node " + std::to_string(I.steer_node) + " has no way out");
    SynthesisTrace trace;
    Motion m;
    int skip = 0;
    if (I.steer_last_edge < 0) {
        m = synthesize(g, {e}, I.steer_T, &trace);
        I.steer_T = trace.edge_transform[0];
    } else {
        m = synthesize(g, {I.steer_last_edge, e}, I.steer_T, &trace);
        skip = trace.edge_first_frame[1] + 1;  // the shared frame was already played
        I.steer_T = trace.edge_transform[1];
    }
    // Keep only the new edge's frames.
    Motion part = m;
    part.root_position.assign(m.root_position.begin() + skip, m.root_position.end());
    part.rotation.assign(m.rotation.begin() + long(skip) * m.joints(), m.rotation.end());
    if (!m.translation.empty()) part.translation.assign(m.translation.begin() + long(skip) * m.joints(), m.translation.end());
    I.steer_last_edge = e;
    I.steer_node = g.edges[e].to;
    Replay out;
    fill_replay(out, part, {e}, {0}, {target_angle});
    out.steps = 1;
    double dx = part.root_position.back().x() - pose.x, dz = part.root_position.back().z() - pose.z;
    double tx, tz;
    direction_vector(target_angle, tx, tz);
    out.mean_reward = reward_eq4(dx, dz, tx, tz);
    return out;
}

}  // namespace mograph

namespace mograph {

// ---- graph ----------------------------------------------------------------------------------

namespace {

GraphParams graph_params_from(const nlohmann::json& j) {
    if (!j.is_object()) throw InputError("graph parameters must be a JSON object");
    GraphParams p;
    p.fps = get_or<double>(j, "fps", p.fps);
    p.window_seconds = get_or<double>(j, "window", p.window_seconds);
    p.blend_seconds = get_or<double>(j, "blend", p.blend_seconds);
    p.ratio = get_or<double>(j, "ratio", p.ratio);
    p.threshold = get_or<double>(j, "threshold", p.threshold);
    p.min_clip_gap_frames = get_or<int>(j, "min_clip_gap_frames", p.min_clip_gap_frames);
    return p;
}

}  // namespace

nlohmann::json Session::build_graph(const nlohmann::json& params, const Progress& progress, int grid_size) {
    if (impl_->motions.empty()) throw InputError("no motion loaded: load files or the walker first");
    if (grid_size < 0 || grid_size > 4096) throw InputError("grid image size must be 0 (none) to 4096 pixels");
    GraphParams p = graph_params_from(params);
    GraphBuildReport report;
    std::unique_ptr<GridPainter> painter = grid_size > 0 ? std::make_unique<GridPainter>(grid_size) : nullptr;
    auto g = std::make_unique<MotionGraph>(build_motion_graph(impl_->motions, p, progress, &report, painter.get()));
    if (g->node_count() == 0 || g->edge_count() == 0)
        throw InputError(report.message.empty() ? std::string("the motion graph is empty: no transitions; try a larger ratio or threshold")
                                                : "the motion graph is empty: " + report.message);
    impl_->drop_graph();
    impl_->graph = std::move(g);
    impl_->build_report = report_json(report);
    if (painter) impl_->grid = std::make_unique<GridImage>(painter->take());
    return graph_summary();
}

bool Session::has_graph() const { return impl_->graph != nullptr; }

nlohmann::json Session::graph_summary() const {
    const MotionGraph& g = impl_->need_graph();
    int transitions = 0;
    long frames = 0;
    for (const GraphEdge& e : g.edges) {
        if (e.kind == EdgeKind::Transition) ++transitions;
        else frames += e.a_last - e.a_first;
    }
    nlohmann::json j = {{"nodes", g.node_count()}, {"edges", g.edge_count()}, {"transitions", transitions},
                        {"clips", int(g.clips.size())}, {"frames_in_original_edges", frames},
                        {"fps", g.params.fps}, {"window", g.params.window_seconds}, {"ratio", g.params.ratio},
                        {"threshold", g.params.threshold}, {"blend", g.params.blend_seconds}};
    for (const auto& [k, v] : impl_->build_report.items()) j[k] = v;
    if (impl_->grid) j["grid"] = grid_json(*impl_->grid);
    return j;
}

nlohmann::json Session::graph_view_json() const {
    const MotionGraph& g = impl_->need_graph();
    nlohmann::json nodes = nlohmann::json::array(), edges = nlohmann::json::array();
    for (int i = 0; i < g.node_count(); ++i)
        nodes.push_back({{"id", i}, {"clip", g.nodes[i].clip}, {"frame", g.nodes[i].frame}});
    for (int i = 0; i < g.edge_count(); ++i) {
        const GraphEdge& e = g.edges[i];
        edges.push_back({{"id", i}, {"from", e.from}, {"to", e.to},
                         {"kind", e.kind == EdgeKind::Transition ? "transition" : "original"},
                         {"frames", e.frames}, {"distance", e.distance}});
    }
    return {{"nodes", nodes}, {"edges", edges}};
}

std::string Session::graph_json() const { return graph_to_json(impl_->need_graph()); }

nlohmann::json Session::load_graph(const std::string& bytes, const std::string& name) {
    auto g = std::make_unique<MotionGraph>(graph_from_bytes(bytes, name));  // validates
    if (g->node_count() == 0 || g->edge_count() == 0) throw InputError(name + ": the graph is empty");
    std::vector<Motion> clips = g->clips;
    impl_->drop_graph();
    impl_->motions = std::move(clips);
    impl_->graph = std::move(g);
    impl_->build_report = nlohmann::json::object({{"source", name}});
    return graph_summary();
}

}  // namespace mograph

namespace mograph {

// ---- distance grid picture ------------------------------------------------------------------

const GridImage& Session::grid_image() const {
    impl_->need_graph();
    if (!impl_->grid) throw InputError("this graph has no grid picture: it was loaded, not built here");
    return *impl_->grid;
}

}  // namespace mograph
