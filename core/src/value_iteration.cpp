#include "mograph/value_iteration.hpp"

#include <cmath>
#include <limits>

#include "mograph/detmath.hpp"
#include "mograph/error.hpp"

namespace mograph {

namespace {

std::vector<double> discounts(const Environment& env, const ViParams& p) {
    if (!(p.gamma >= 0 && p.gamma < 1)) throw InputError("gamma must be in [0, 1) for value iteration");
    std::vector<double> d(env.edges());
    for (int e = 0; e < env.edges(); ++e) {
        double t = env.graph().edges[e].duration;
        d[e] = p.gamma_per_second ? det::pow(p.gamma, t > 0 ? t : 0.0) : p.gamma;
    }
    return d;
}

// Generic sweep: C contexts; reward(c, e), next context(c, e).
template <class R, class N>
ViResult iterate(const Environment& env, int C, const ViParams& p, R reward, N next_ctx) {
    const MotionGraph& g = env.graph();
    const int E = env.edges(), V = env.nodes();
    auto disc = discounts(env, p);
    ViResult res;
    res.gamma = p.gamma;
    res.gamma_per_second = p.gamma_per_second;
    res.q.assign(size_t(C) * E, 0.0);
    res.v.assign(size_t(C) * V, 0.0);
    std::vector<double> nv(res.v.size());
    for (int it = 1; it <= p.max_iterations; ++it) {
        double change = 0;
        for (int c = 0; c < C; ++c)
            for (int e = 0; e < E; ++e) {
                const GraphEdge& ed = g.edges[e];
                res.q[size_t(c) * E + e] = reward(c, e) + disc[e] * res.v[size_t(next_ctx(c, e)) * V + ed.to];
            }
        for (int c = 0; c < C; ++c)
            for (int n = 0; n < V; ++n) {
                double best = -std::numeric_limits<double>::infinity();
                for (int e : g.out[n]) best = std::max(best, res.q[size_t(c) * E + e]);
                nv[size_t(c) * V + n] = best;
                change = std::max(change, std::fabs(best - res.v[size_t(c) * V + n]));
            }
        res.v.swap(nv);
        res.iterations = it;
        res.residual = change;
        if (change < p.tolerance) { res.converged = true; break; }
    }
    // Final Q consistent with the final V.
    for (int c = 0; c < C; ++c)
        for (int e = 0; e < E; ++e)
            res.q[size_t(c) * E + e] = reward(c, e) + disc[e] * res.v[size_t(next_ctx(c, e)) * V + g.edges[e].to];
    return res;
}

}  // namespace

ViResult value_iteration_relative(const Environment& env, const ViParams& p) {
    if (env.options().mode != StateMode::Relative) throw InputError("value iteration: the environment is not in relative mode");
    return iterate(env, env.bins(), p, [&](int c, int e) { return env.bin_reward(c, e); },
                   [&](int c, int e) { return env.next_bin(c, e); });
}

ViResult value_iteration_fixed_direction(const Environment& env, double target_angle, const ViParams& p) {
    const MotionGraph& g = env.graph();
    std::vector<double> r(env.edges());
    for (int e = 0; e < env.edges(); ++e) r[e] = env.reward(e, env.start_pose(g.edges[e].from).yaw, target_angle);
    return iterate(env, 1, p, [&](int, int e) { return r[e]; }, [](int, int) { return 0; });
}

Policy vi_policy(const Environment& env, const ViResult& r) {
    Policy p;
    p.mode = StateMode::Relative;
    p.bins = env.bins();
    p.nodes = env.nodes();
    p.edges = env.edges();
    p.q = r.q;
    p.graph_shape = graph_shape_hash(env.graph());
    p.schedule = "value-iteration";
    p.gamma = r.gamma;
    p.gamma_per_second = r.gamma_per_second;
    return p;
}

double model_mean_reward(const Environment& env, const std::vector<double>& q, int steps) {
    const MotionGraph& g = env.graph();
    const int E = env.edges();
    if (env.options().mode != StateMode::Relative) throw InputError("model_mean_reward: the environment is not in relative mode");
    if (q.size() != size_t(env.bins()) * size_t(E)) throw InputError("model_mean_reward: Q-table size does not match");
    Policy p;
    p.mode = StateMode::Relative;
    p.bins = env.bins();
    p.edges = E;
    p.nodes = env.nodes();
    p.q = q;
    double sum = 0;
    long count = 0;
    for (int n0 = 0; n0 < env.nodes(); ++n0)
        for (int b0 = 0; b0 < env.bins(); ++b0) {
            int n = n0, b = b0;
            for (int t = 0; t < steps; ++t) {
                int e = p.greedy_edge(g, n, b);
                sum += env.bin_reward(b, e);
                ++count;
                b = env.next_bin(b, e);
                n = g.edges[e].to;
            }
        }
    return count ? sum / double(count) : 0.0;
}

}  // namespace mograph
