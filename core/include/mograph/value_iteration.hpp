// Value iteration: the exact optimum of the deterministic MDPs the environment defines, to
// measure Q-learning against.
//   Q*(s,a) = r(s,a) + gamma_a V*(s'),  V*(s) = max_a Q*(s,a),  iterated until max |dV| < tolerance.
// Relative mode: s = (node, bin), exactly the model Q-learning learns (bin-centre rewards,
// next bin from dyaw). Paper mode with one fixed direction: s = node, and the reward of an edge
// is taken at its from-node's own heading in the clip; that is exact when headings do not drift
// (e.g. a graph whose edges never turn), and only a model otherwise (the heading is not in the
// paper's state).
#pragma once
#include <vector>

#include "mograph/environment.hpp"
#include "mograph/policy.hpp"

namespace mograph {

struct ViParams {
    double gamma = 0.9;
    bool gamma_per_second = false;
    double tolerance = 1e-12;      // stop when the largest change of V in one sweep is below this
    int max_iterations = 100000;
};

struct ViResult {
    std::vector<double> q;         // contexts x edges, the Policy layout
    std::vector<double> v;         // contexts x nodes
    int iterations = 0;
    double residual = 0;           // last sweep's max |dV|
    bool converged = false;
    double gamma = 0.9;            // the discount it was solved with (vi_policy keeps it, so
    bool gamma_per_second = false; // steer_edge discounts as the optimum did)
};

ViResult value_iteration_relative(const Environment& env, const ViParams& p = {});
ViResult value_iteration_fixed_direction(const Environment& env, double target_angle, const ViParams& p = {});

// The optimum as a Policy (relative mode), for comparisons and for replaying the exact optimum.
Policy vi_policy(const Environment& env, const ViResult& r);

// Mean per-step reward of the greedy policy of `q` (contexts x edges, ties to the lowest edge)
// in the relative-mode model, averaged over every start state (node, bin) and `steps` steps.
double model_mean_reward(const Environment& env, const std::vector<double>& q, int steps);

}  // namespace mograph
