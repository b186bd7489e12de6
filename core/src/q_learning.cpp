#include "mograph/q_learning.hpp"

#include <cmath>
#include <limits>

#include "mograph/detmath.hpp"
#include "mograph/error.hpp"
#include "mograph/limits.hpp"

namespace mograph {

QParams resolved(const QParams& p, StateMode mode) {
    QParams r = p;
    const bool rel = mode == StateMode::Relative;
    if (r.mu < 0) r.mu = rel ? 1.0 : 0.1;
    if (r.epsilon < 0) r.epsilon = rel ? 0.5 : 0.1;
    return r;
}

void check_q_params(const QParams& p) {
    if (!(p.mu > 0 && p.mu <= 1)) throw InputError("mu (learning rate) must be in (0, 1], got " + std::to_string(p.mu));
    if (!(p.gamma >= 0 && p.gamma < 1)) throw InputError("gamma (discount) must be in [0, 1), got " + std::to_string(p.gamma));
    if (!(p.epsilon >= 0 && p.epsilon <= 1)) throw InputError("epsilon must be in [0, 1], got " + std::to_string(p.epsilon));
    if (p.max_steps < 1 || p.max_steps > limits().max_steps)
        throw InputError("steps per episode must be in [1, " + std::to_string(limits().max_steps) +
                         "] (limits().max_steps), got " + std::to_string(p.max_steps));
}

QLearner::QLearner(const Environment& env, const Schedule& training, const QParams& p)
    : env_(&env), schedule_(training), p_(resolved(p, env.options().mode)), rng_(p.seed) {
    check_q_params(p_);
    if (schedule_.segments.empty()) throw InputError("the training schedule has no segments");
    for (const auto& s : schedule_.segments)
        if (s.unit != SegmentUnit::Episodes) throw InputError("a training schedule counts episodes, not steps or seconds");
    double total = schedule_.total();
    if (!(total >= 1)) throw InputError("the training schedule has zero episodes");
    total_ = long(total);
    const bool paper = env.options().mode == StateMode::Paper;
    contexts_ = paper ? int(schedule_.directions().size()) : env.bins();
    q_.assign(size_t(contexts_) * size_t(env.edges()), 0.0);
    discount_.resize(env.edges());
    for (int e = 0; e < env.edges(); ++e) {
        double d = env.graph().edges[e].duration;
        discount_[e] = p_.gamma_per_second ? det::pow(p_.gamma, d > 0 ? d : 0.0) : p_.gamma;
    }
    for (const auto& s : schedule_.segments) seg_ctx_.push_back(schedule_.direction_index(s.angle));
    if (p_.start.fixed()) fixed_ = env.fixed_start(p_.start);
    returns_.reserve(size_t(total_));
}

// Inlined into the step loop: it runs once per step (the WASM build keeps large one-caller
// functions apart, wasm/CMakeLists.txt, and this one is hot).
[[gnu::always_inline]] inline int QLearner::choose(int node, int ctx) {
    const auto& out = env_->graph().out[node];
    const int k = int(out.size());
    if (p_.epsilon > 0 && rng_.uniform() < p_.epsilon) return out[rng_.below(uint64_t(k))];
    const double* row = q_.data() + size_t(ctx) * size_t(env_->edges());
    double best = row[out[0]];
    int ties = 1;
    for (int i = 1; i < k; ++i) {
        double v = row[out[i]];
        if (v > best) { best = v; ties = 1; }
        else if (v == best) ++ties;
    }
    if (ties == 1)
        for (int e : out) if (row[e] == best) return e;
    uint64_t pick = rng_.below(uint64_t(ties));
    for (int e : out)
        if (row[e] == best && pick-- == 0) return e;
    return out[0];  // not reached
}

void QLearner::start_episode(double theta, int seg, int& node, Pose& pose, int& ctx) {
    const bool paper = env_->options().mode == StateMode::Paper;
    if (p_.start.fixed()) {
        node = fixed_.node;
        pose = fixed_.pose;
        ctx = paper ? seg_ctx_[seg] : env_->bin_of(relative_angle(theta, pose.yaw));
        return;
    }
    // Random starts draw the node, then (relative mode) the bin: the order every existing
    // Q-table hash was made with.
    node = int(rng_.below(uint64_t(env_->nodes())));
    pose = env_->start_pose(node);
    if (paper) {
        ctx = seg_ctx_[seg];
    } else {
        ctx = int(rng_.below(uint64_t(env_->bins())));
        pose.yaw = env_->bin_centre(ctx) - theta;  // so that the target sits at the bin's centre
    }
}

template <bool Record>
[[gnu::noinline]] void QLearner::run_episode(EpisodeTrace* trace) {
    const MotionGraph& g = env_->graph();
    const int E = env_->edges();
    const bool paper = env_->options().mode == StateMode::Paper;
    const int seg = schedule_.segment_of_episode(episode_);
    const double theta = schedule_.segments[seg].angle;

    int node, ctx;
    Pose pose;
    start_episode(theta, seg, node, pose, ctx);
    if constexpr (Record) {
        *trace = EpisodeTrace{};
        trace->episode = episode_;
        trace->start_node = node;
        trace->target_angle = theta;
        trace->start_bin = paper ? -1 : ctx;
        trace->poses.push_back(pose);
    }
    // Paper mode: the target in the heading frame, (cos rho, sin rho) with rho = theta + yaw, is
    // turned by each edge's dyaw (a 2x2 rotation; the drift over one episode is ~1e-14).
    double cr = det::cos(theta + pose.yaw), sr = det::sin(theta + pose.yaw), ret = 0;
    const double mu = p_.mu;
    for (int t = 0; t < p_.max_steps; ++t) {
        const int e = choose(node, ctx);
        const GraphEdge& ed = g.edges[e];
        const double r = paper ? env_->unit_x(e) * cr + env_->unit_z(e) * sr : env_->bin_reward(ctx, e);
        const int next = ed.to;
        const int next_ctx = paper ? ctx : env_->next_bin(ctx, e);
        // Bootstrap from max_a' Q(s', a') even at the step limit: that is a truncation.
        const double* row = q_.data() + size_t(next_ctx) * size_t(E);
        double best = -std::numeric_limits<double>::infinity();
        for (int e2 : g.out[next]) best = row[e2] > best ? row[e2] : best;
        double& qsa = q_[size_t(ctx) * size_t(E) + size_t(e)];
        qsa = (1.0 - mu) * qsa + mu * (r + discount_[e] * best);
        ret += r;
        if (paper) {
            const double c = env_->cos_dyaw(e), s = env_->sin_dyaw(e);
            const double ncr = cr * c - sr * s;
            sr = sr * c + cr * s;
            cr = ncr;
        }
        if constexpr (Record) {
            pose = env_->step(pose, e);
            trace->edges.push_back(e);
            trace->poses.push_back(pose);
            trace->rewards.push_back(r);
        }
        node = next;
        ctx = next_ctx;
    }
    steps_ += p_.max_steps;
    returns_.push_back(ret);
}

long QLearner::train_some(long n, const Progress& progress) {
    long ran = 0;
    const long report_every = total_ / 100 > 0 ? total_ / 100 : 1;
    while (ran < n && episode_ < total_) {
        bool first = episode_ == 0, last = episode_ == total_ - 1;
        if (first) run_episode<true>(&first_);
        else if (last) run_episode<true>(&last_);
        else run_episode<false>(nullptr);
        if (first && last) last_ = first_;
        ++episode_;
        ++ran;
        if (progress && episode_ % report_every == 0) progress("train", double(episode_) / double(total_));
    }
    if (progress) progress("train", double(episode_) / double(total_));
    return ran;
}

Policy QLearner::policy() const {
    Policy p;
    p.mode = env_->options().mode;
    p.bins = env_->bins();
    if (p.mode == StateMode::Paper) p.directions = schedule_.directions();
    p.nodes = env_->nodes();
    p.edges = env_->edges();
    p.q = q_;
    p.graph_shape = graph_shape_hash(env_->graph());
    p.schedule = schedule_.text();
    p.seed = p_.seed;
    p.start = start_text(p_.start);
    p.mu = p_.mu;
    p.gamma = p_.gamma;
    p.epsilon = p_.epsilon;
    p.gamma_per_second = p_.gamma_per_second;
    p.episodes = int(episode_);
    p.max_steps = p_.max_steps;
    return p;
}

}  // namespace mograph
