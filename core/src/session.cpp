// Session: plain-data glue over the core for the browser and the server (see session.hpp). The
// JSON it reads and writes is params_json.hpp's dialect.
#include "mograph/session.hpp"

#include <cmath>

#include "mograph/bvh.hpp"
#include "mograph/environment.hpp"
#include "mograph/error.hpp"
#include "mograph/experiment.hpp"
#include "mograph/graph_build.hpp"
#include "mograph/graph_io.hpp"
#include "mograph/gltf_write.hpp"
#include "mograph/kinematics.hpp"
#include "mograph/params_json.hpp"
#include "mograph/training_spec.hpp"
#include "mograph/policy.hpp"
#include "mograph/preview.hpp"
#include "mograph/q_learning.hpp"
#include "mograph/rollout.hpp"
#include "mograph/schedule.hpp"
#include "mograph/synthesis.hpp"
#include "mograph/synthetic.hpp"
#include "mograph/value_iteration.hpp"

namespace mograph {

namespace {

// The ground joint on the ground per frame, and which edge (and schedule segment) each frame
// plays (from synthesize's trace); the schedule names the segments.
void fill_replay(Session::Replay& out, const Motion& m, const std::vector<int>& path, const std::vector<int>& first_frame,
                 const std::vector<double>& target_per_edge, const std::vector<int>& segment_per_edge,
                 const Schedule& schedule) {
    out.frames = viewer_frames(m);
    const int F = m.frames();
    out.trajectory.assign(size_t(F) * 3, 0.f);
    const std::vector<Vec3> path_on_ground = root_trajectory(m);  // the ground joint's (the root for most files)
    for (int f = 0; f < F; ++f) {
        out.trajectory[size_t(f) * 3] = float(path_on_ground[size_t(f)].x());
        out.trajectory[size_t(f) * 3 + 2] = float(path_on_ground[size_t(f)].z());
    }
    out.edge.assign(size_t(F), path.empty() ? -1 : path.front());
    out.target.assign(size_t(F) * 2, 0.f);
    out.segment.assign(size_t(F), 0);
    for (size_t i = 0; i < path.size(); ++i) {
        int begin = first_frame[i], end = i + 1 < path.size() ? first_frame[i + 1] : F;
        double tx, tz;
        direction_vector(target_per_edge[i], tx, tz);
        for (int f = std::max(0, begin); f < std::min(end, F); ++f) {
            out.edge[size_t(f)] = path[i];
            out.target[size_t(f) * 2] = float(tx);
            out.target[size_t(f) * 2 + 1] = float(tz);
            out.segment[size_t(f)] = segment_per_edge[i];
        }
    }
    out.labels.clear();
    out.angles.clear();
    for (const auto& seg : schedule.segments) {
        out.labels.push_back(seg.label);
        out.angles.push_back(seg.angle);
    }
}

// A replay schedule of one direction for `steps` steps (training episodes, steering).
Schedule one_direction(double angle, int steps) {
    Schedule s;
    s.segments.push_back({double(steps), SegmentUnit::Steps, angle, direction_label(angle)});
    return s;
}

// A training episode of the server's policy document (pipeline's trace_json): {episode,
// start_node, target, edges, x, z, yaw, rewards}, checked against the graph.
EpisodeTrace trace_from_json(const nlohmann::json& j, const std::string& field, const MotionGraph& g) {
    auto bad = [&](const std::string& what) { return InputError("policy." + field + ": " + what); };
    if (!j.is_object()) throw bad("must be a JSON object");
    EpisodeTrace t;
    try {
        t.episode = j.at("episode").get<long>();
        if (t.episode < 0) return t;  // never ran (training stopped before it)
        t.start_node = j.at("start_node").get<int>();
        t.target_angle = j.at("target").get<double>();
        t.edges = j.at("edges").get<std::vector<int>>();
        t.rewards = j.at("rewards").get<std::vector<double>>();
        const auto x = j.at("x").get<std::vector<double>>(), z = j.at("z").get<std::vector<double>>(),
                   yaw = j.at("yaw").get<std::vector<double>>();
        if (x.size() != t.edges.size() + 1 || z.size() != x.size() || yaw.size() != x.size() || t.rewards.size() != t.edges.size())
            throw bad("x, z and yaw need one entry more than edges, rewards one per edge");
        for (size_t i = 0; i < x.size(); ++i) t.poses.push_back({x[i], z[i], yaw[i]});
    } catch (const nlohmann::json::exception& e) {
        throw bad(std::string("malformed (") + e.what() + ")");
    }
    if (t.start_node < 0 || t.start_node >= g.node_count()) throw bad("start_node is outside the graph");
    for (int e : t.edges)
        if (e < 0 || e >= g.edge_count()) throw bad("edge " + std::to_string(e) + " is outside the graph");
    return t;
}

// The motion of edge e played after `last` (or first, when last < 0) from transform T: only
// e's own frames (the frame it shares with `last` was played already); T becomes e's transform.
Motion next_edge_motion(const MotionGraph& g, int last, int e, PlanarTransform& T) {
    SynthesisTrace trace;
    if (last < 0) {
        Motion m = synthesize(g, {e}, T, &trace);
        T = trace.edge_transform[0];
        return m;
    }
    Motion m = synthesize(g, {last, e}, T, &trace);
    const int skip = trace.edge_first_frame[1] + 1;
    T = trace.edge_transform[1];
    Motion part = m;
    part.root_position.assign(m.root_position.begin() + skip, m.root_position.end());
    part.rotation.assign(m.rotation.begin() + long(skip) * m.joints(), m.rotation.end());
    if (!m.translation.empty()) part.translation.assign(m.translation.begin() + long(skip) * m.joints(), m.translation.end());
    return part;
}

}  // namespace

struct Session::Impl {
    std::vector<Motion> motions;
    std::unique_ptr<MotionGraph> graph;
    std::unique_ptr<GraphBuildReport> report;  // the last build's, when the graph was built here
    std::unique_ptr<GridImage> grid;           // painted by the last build

    // Learning: the environment the learner and the policy were made for (it points into graph).
    std::unique_ptr<Environment> env;
    std::unique_ptr<QLearner> learner;
    std::unique_ptr<Policy> policy;
    std::unique_ptr<EpisodeTrace> loaded_first, loaded_last;  // a loaded policy document's episodes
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
        loaded_first.reset();
        loaded_last.reset();
        env.reset();
        returns_reported = 0;
    }
    void drop_graph() {
        drop_learning();
        steer_policy.reset();
        steer_env.reset();
        last_rollout.reset();
        graph.reset();
        report.reset();
        grid.reset();
    }
    const MotionGraph& need_graph() const {
        if (!graph) throw InputError("no motion graph yet: build one first");
        return *graph;
    }
    // Where the steered character stands and faces: the last synthesized frame (or the start node).
    Pose steer_pose() const {
        Pose pose = steer_env->start_pose(steer_node);
        if (steer_last_edge < 0) return pose;
        Motion last = edge_clip(*graph, steer_last_edge);
        const int f = last.frames() - 1;
        const Vec3 root = steer_T.apply(ground_position(last, f));
        pose.x = root.x();
        pose.z = root.z();
        pose.yaw = yaw_of(steer_T.apply(ground_rotation(last, f)));
        return pose;
    }
};

Session::Session() : impl_(std::make_unique<Impl>()) { }
Session::~Session() = default;

// ---- data --------------------------------------------------------------------------------------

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

namespace {

// A motion from outside the loaders: the shape Motion promises (parents first, one root, sizes
// that fit, finite numbers, unit quaternions), so the graph build can trust it.
void check_motion(const Motion& m) {
    const std::string who = "motion '" + m.name + "': ";
    if (m.joints() == 0 || m.frames() == 0) throw InputError(who + "no joints or no frames");
    if (!(m.fps > 0 && m.fps <= 1000)) throw InputError(who + "frame rate " + std::to_string(m.fps) + " outside (0, 1000]");
    if (m.rotation.size() != size_t(m.frames()) * size_t(m.joints()))
        throw InputError(who + "rotations are not frames x joints");
    if (!m.translation.empty() && m.translation.size() != m.rotation.size())
        throw InputError(who + "translations are not frames x joints");
    for (int j = 0; j < m.joints(); ++j) {
        const Joint& J = m.skeleton.joints[size_t(j)];
        if ((j == 0) != (J.parent < 0) || J.parent >= j)
            throw InputError(who + "joint " + std::to_string(j) + " '" + J.name + "': parent " + std::to_string(J.parent) + " (joint 0 is the only root, parents come first)");
        if (!J.offset.allFinite()) throw InputError(who + "joint '" + J.name + "': offset not finite");
    }
    for (const Vec3& p : m.root_position)
        if (!p.allFinite()) throw InputError(who + "root position not finite");
    for (size_t i = 0; i < m.rotation.size(); ++i)
        if (!m.rotation[i].coeffs().allFinite() || std::abs(m.rotation[i].squaredNorm() - 1) > 1e-3)
            throw InputError(who + "rotation " + std::to_string(i) + " (frame " + std::to_string(i / size_t(m.joints())) + ") is not a unit quaternion");
}

}  // namespace

nlohmann::json Session::load_motions(std::vector<Motion> motions) {
    if (motions.empty()) throw InputError("no motion given");
    for (const Motion& m : motions) check_motion(m);
    impl_->motions = std::move(motions);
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

// ---- graph -------------------------------------------------------------------------------------

nlohmann::json Session::build_graph(const nlohmann::json& params, const Progress& progress, int grid_size, bool elements) {
    if (impl_->motions.empty()) throw InputError("no motion loaded: load files or the walker first");
    if (grid_size < 0 || grid_size > 4096) throw InputError("grid image size must be 0 (none) to 4096 pixels");
    Deprecations deprecated;
    const GraphParams p = graph_params_from_json(params, &deprecated);
    auto report = std::make_unique<GraphBuildReport>();
    std::unique_ptr<GridPainter> painter = grid_size > 0 ? std::make_unique<GridPainter>(grid_size) : nullptr;
    auto g = std::make_unique<MotionGraph>(build_motion_graph(impl_->motions, p, progress, report.get(), painter.get()));
    if (g->node_count() == 0 || g->edge_count() == 0)
        throw InputError(report->message.empty() ? std::string("the motion graph is empty: no transitions; try a larger ratio or threshold")
                                                 : "the motion graph is empty: " + report->message);
    impl_->drop_graph();
    impl_->graph = std::move(g);
    impl_->report = std::move(report);
    if (painter) impl_->grid = std::make_unique<GridImage>(painter->take());
    nlohmann::json summary = graph_summary(elements);
    if (!deprecated.empty()) summary["deprecated"] = deprecated;
    return summary;
}

bool Session::has_graph() const { return impl_->graph != nullptr; }

nlohmann::json Session::graph_summary(bool elements) const {
    return graph_summary_json(impl_->need_graph(), impl_->report.get(), impl_->grid.get(), elements);
}

GraphColumns Session::graph_columns() const { return mograph::graph_columns(impl_->need_graph()); }

std::string Session::graph_json() const { return graph_to_json(impl_->need_graph()); }

nlohmann::json Session::load_graph(const std::string& bytes, const std::string& name) {
    auto g = std::make_unique<MotionGraph>(graph_from_bytes(bytes, name));  // validates
    if (g->node_count() == 0 || g->edge_count() == 0) throw InputError(name + ": the graph is empty");
    std::vector<Motion> clips = g->clips;
    impl_->drop_graph();
    impl_->motions = std::move(clips);
    impl_->graph = std::move(g);
    return graph_summary();
}

const GridImage& Session::grid_image() const {
    impl_->need_graph();
    if (!impl_->grid) throw InputError("this graph has no grid picture: it was loaded, not built here");
    return *impl_->grid;
}

// ---- learning ----------------------------------------------------------------------------------

nlohmann::json Session::start_training(const nlohmann::json& spec) {
    const MotionGraph& g = impl_->need_graph();
    Deprecations deprecated;
    const TrainingSpec t = training_spec_from_json(spec, &deprecated);
    auto env = std::make_unique<Environment>(g, t.env);  // throws on dead ends, bad reward joints ...
    auto learner = std::make_unique<QLearner>(*env, t.schedule, t.q);
    impl_->drop_learning();
    impl_->env = std::move(env);
    impl_->learner = std::move(learner);
    impl_->qparams = t.q;
    nlohmann::json out = {{"episodes", impl_->learner->total_episodes()}, {"schedule", t.schedule.text()},
                          {"mode", mode_name(t.env.mode)}, {"contexts", impl_->learner->contexts()}};
    if (!deprecated.empty()) out["deprecated"] = deprecated;
    return out;
}

Session::Chunk Session::train_some(int n) {
    if (!impl_->learner) throw InputError("no training started");
    if (n <= 0) throw InputError("train_chunk needs a positive episode count");
    QLearner& L = *impl_->learner;
    L.train_some(n);
    const std::vector<double>& r = L.returns();
    Chunk c;
    c.returns.assign(r.begin() + long(impl_->returns_reported), r.end());
    impl_->returns_reported = r.size();
    impl_->policy = std::make_unique<Policy>(L.policy());
    c.done = L.episodes_done();
    c.total = L.total_episodes();
    c.finished = L.done();
    c.steps = L.steps_done();
    return c;
}

nlohmann::json Session::train_chunk(int n) {
    Chunk c = train_some(n);
    return {{"done", c.done}, {"total", c.total}, {"finished", c.finished}, {"steps", c.steps},
            {"returns", std::move(c.returns)}};
}

std::string Session::q_hash() const { return impl_->policy ? q_table_hash(*impl_->policy) : std::string(); }

nlohmann::json Session::load_policy(const nlohmann::json& j) {
    const MotionGraph& g = impl_->need_graph();
    const bool stored = j.is_object() && j.contains("policy");  // the server's policy document
    auto policy = std::make_unique<Policy>(policy_from_json(stored ? j["policy"] : j, "policy"));
    check_policy_matches(*policy, g);
    EnvOptions eo;  // the environment it was trained in (as the server's pipeline makes it)
    eo.mode = policy->mode;
    if (policy->mode == StateMode::Relative) eo.bins = policy->bins;
    if (stored && j.contains("request")) eo.reward_joint = training_spec_from_json(j["request"]).env.reward_joint;
    auto env = std::make_unique<Environment>(g, eo);
    std::unique_ptr<EpisodeTrace> first, last;  // read before anything changes
    if (stored && j.contains("first_episode")) first = std::make_unique<EpisodeTrace>(trace_from_json(j["first_episode"], "first_episode", g));
    if (stored && j.contains("last_episode")) last = std::make_unique<EpisodeTrace>(trace_from_json(j["last_episode"], "last_episode", g));
    impl_->drop_learning();
    impl_->env = std::move(env);
    impl_->policy = std::move(policy);
    impl_->loaded_first = std::move(first);
    impl_->loaded_last = std::move(last);
    const Policy& p = *impl_->policy;
    return {{"q_hash", q_table_hash(p)}, {"mode", mode_name(p.mode)}, {"contexts", p.contexts()},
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
            {"mean_reward", model_mean_reward(*impl_->env, r.q, 50)}, {"q_hash", q_table_hash(*impl_->policy)}};
}

// ---- replay and steering -----------------------------------------------------------------------

Session::Replay Session::rollout(const std::string& replay_schedule, uint64_t seed) {
    if (!impl_->policy || !impl_->env) throw InputError("no policy yet: train first (or run value iteration)");
    Schedule replay = parse_replay_schedule(replay_schedule);
    RolloutOptions opt = replay_options(*impl_->env, *impl_->policy);
    opt.seed = seed;
    mograph::RolloutResult r = mograph::rollout(*impl_->env, *impl_->policy, replay, opt);
    if (r.edges.empty()) throw InputError("the replay schedule played no edge");
    SynthesisTrace trace;
    Motion m = rollout_motion(*impl_->env, r, opt.start_node, &trace);
    m.name = "rollout";
    Replay out;
    fill_replay(out, m, r.edges, trace.edge_first_frame, r.target, r.segment, replay);
    out.metrics = replay_metrics(r, replay, "replay");
    out.mean_reward = mean_reward(r);
    out.steps = r.steps();
    impl_->last_rollout = std::make_unique<Motion>(std::move(m));
    return out;
}

Session::Replay Session::training_episode(const std::string& which) {
    impl_->need_graph();
    if (which != "first" && which != "last") throw InputError("training episode: ask for 'first' or 'last', not '" + which + "'");
    const bool first = which == "first";
    const EpisodeTrace* t = nullptr;
    if (impl_->learner) t = first ? &impl_->learner->first_episode() : &impl_->learner->last_episode();
    else t = first ? impl_->loaded_first.get() : impl_->loaded_last.get();
    if (!t || !impl_->env) throw InputError("no training episodes here: train a policy first");
    if (t->episode < 0 || t->edges.empty())
        throw InputError(first ? "training episode 1 has not run yet" : "the last training episode has not run (training was stopped)");
    RolloutResult r;
    r.edges = t->edges;
    r.poses = t->poses;
    r.rewards = t->rewards;
    r.segment.assign(r.edges.size(), 0);
    r.target.assign(r.edges.size(), t->target_angle);
    for (int e : r.edges) r.duration += impl_->graph->edges[size_t(e)].duration;
    SynthesisTrace trace;
    Motion m = rollout_motion(*impl_->env, r, t->start_node, &trace);
    const Schedule s = one_direction(t->target_angle, r.steps());
    Replay out;
    fill_replay(out, m, r.edges, trace.edge_first_frame, r.target, r.segment, s);
    out.metrics = replay_metrics(r, s, first ? "training episode 1" : "the last training episode");
    out.metrics["episode"] = t->episode;
    out.metrics["start_node"] = t->start_node;
    out.mean_reward = mean_reward(r);
    out.steps = r.steps();
    return out;
}

std::string Session::export_bvh() const {
    if (!impl_->last_rollout) throw InputError("nothing to export yet: replay a policy first");
    return write_bvh(*impl_->last_rollout);
}

std::string Session::export_glb(bool body) const {
    if (!impl_->last_rollout) throw InputError("nothing to export yet: replay a policy first");
    GlbOptions o;
    o.body = body;
    return write_glb(*impl_->last_rollout, o);
}

Session::Replay Session::steer_step(double target_angle) {
    const MotionGraph& g = impl_->need_graph();
    if (!impl_->steer_policy) steer_reset();
    if (!std::isfinite(target_angle)) throw InputError("steering angle is not a number");
    Impl& I = *impl_;
    const Pose pose = I.steer_pose();
    // By the exact angle, as relative replays steer (policy.hpp steer_edge), not its bin's centre.
    const int e = steer_edge(*I.steer_env, *I.steer_policy, I.steer_node, relative_angle(target_angle, pose.yaw));
    if (e < 0) throw InputError("node " + std::to_string(I.steer_node) + " has no way out");
    const Motion part = next_edge_motion(g, I.steer_last_edge, e, I.steer_T);
    I.steer_last_edge = e;
    I.steer_node = g.edges[e].to;
    Replay out;
    fill_replay(out, part, {e}, {0}, {target_angle}, {0}, one_direction(target_angle, 1));
    out.steps = 1;
    double tx, tz;
    direction_vector(target_angle, tx, tz);
    const Vec3 end = ground_position(part, part.frames() - 1);
    out.mean_reward = reward_eq4(end.x() - pose.x, end.z() - pose.z, tx, tz);
    return out;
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

// ---- looking inside ----------------------------------------------------------------------------

nlohmann::json Session::node_q(int node, const nlohmann::json& context) const {
    const MotionGraph& g = impl_->need_graph();
    if (!impl_->policy || !impl_->env) throw InputError("no policy yet: train first (or run value iteration)");
    if (node < 0 || node >= g.node_count())
        throw InputError("node " + std::to_string(node) + " is outside the graph (0.." + std::to_string(g.node_count() - 1) + ")");
    if (!context.is_object() || !context.contains("target_angle") || !context["target_angle"].is_number())
        throw InputError("node_q needs {target_angle: radians from +x toward +z}");
    const double target = context["target_angle"].get<double>();
    const Policy& p = *impl_->policy;
    const Environment& env = *impl_->env;
    nlohmann::json out = {{"node", node}, {"clip", g.nodes[node].clip}, {"frame", g.nodes[node].frame},
                          {"mode", mode_name(p.mode)}, {"target_angle", target}};
    int ctx = 0, steer = -1;
    if (p.mode == StateMode::Paper) {  // the schedule direction nearest the target
        double best = INFINITY;
        for (size_t k = 0; k < p.directions.size(); ++k) {
            const double d = std::fabs(angle_difference(p.directions[k], target));
            if (d < best) { best = d; ctx = int(k); }
        }
        out["context_label"] = p.directions.empty() ? std::string("-") : direction_label(p.directions[size_t(ctx)]);
    } else {
        const bool given = context.contains("yaw") && context["yaw"].is_number();
        const double yaw = given ? context["yaw"].get<double>() : env.start_pose(node).yaw;
        const double rho = relative_angle(target, yaw);
        ctx = env.bin_of(rho);
        steer = steer_edge(env, p, node, rho);
        out["yaw"] = yaw;
        out["rho"] = rho;
        out["context_label"] = "bin " + std::to_string(ctx) + " of " + std::to_string(env.bins());
    }
    const int greedy = p.greedy_edge(g, node, ctx);
    out["context"] = ctx;
    out["greedy"] = greedy;
    out["steer"] = steer < 0 ? greedy : steer;
    nlohmann::json edges = nlohmann::json::array();
    for (int e : g.out[node]) {
        const GraphEdge& ed = g.edges[e];
        edges.push_back({{"edge", e}, {"to", ed.to}, {"to_clip", g.nodes[ed.to].clip}, {"to_frame", g.nodes[ed.to].frame},
                         {"kind", ed.kind == EdgeKind::Original ? "original" : "transition"}, {"frames", ed.frames},
                         {"distance", ed.distance}, {"q", p.at(ctx, e)}});
    }
    out["edges"] = edges;
    return out;
}

Session::Preview Session::transition_preview(int clip_a, int frame_a, int clip_b, int frame_b, int block) const {
    const MotionGraph& g = impl_->need_graph();
    const TransitionPreview t = mograph::transition_preview(g, clip_a, frame_a, clip_b, frame_b, block);
    Preview out;
    out.window_a = viewer_frames(t.window_a);
    out.window_b = viewer_frames(t.window_b);
    if (t.blended.frames() > 0) out.blended = viewer_frames(t.blended);
    out.info = {{"clip_a", t.clip_a}, {"frame_a", t.frame_a}, {"clip_b", t.clip_b}, {"frame_b", t.frame_b},
                {"clip_a_name", g.clips[size_t(t.clip_a)].name}, {"clip_b_name", g.clips[size_t(t.clip_b)].name},
                {"window_frames", t.window}, {"blend_frames", t.blend}, {"distance", t.distance},
                {"theta", t.align.theta}, {"theta_deg", t.align.theta * (180.0 / det::kPi)}, {"x0", t.align.x0},
                {"z0", t.align.z0}, {"edge", t.edge}, {"blended_frames", t.blended.frames()}};
    return out;
}

nlohmann::json Session::run_experiments(const nlohmann::json& options, const Progress& progress) const {
    if (impl_->motions.empty()) throw InputError("no motion loaded: load files or the walker first");
    ExperimentOptions o = experiment_options_from_json(options);
    if (o.label.empty()) o.label = impl_->motions.front().name;
    const ExperimentReport rep = run_paper_experiments(impl_->motions, o, progress);
    nlohmann::json configs = nlohmann::json::array();
    for (const auto& c : rep.configs) configs.push_back({{"id", c.id}, {"plan", c.plan}});
    return {{"options", experiment_options_json(o)}, {"summary", rep.summary},
            {"table", paper_results_markdown({rep.summary})}, {"configs", configs}};
}

}  // namespace mograph
