// A training request, resolved: what the learner is asked to do (params_json.hpp reads and
// writes it in the one JSON dialect). The session and the server train from it.
#pragma once
#include "mograph/environment.hpp"
#include "mograph/q_learning.hpp"
#include "mograph/schedule.hpp"

namespace mograph {

struct TrainingSpec {
    Schedule schedule;  // already scaled to the request's "episodes", when given
    EnvOptions env;     // mode, bins, reward_joint
    QParams q;          // max_steps, mu, gamma, epsilon, gamma_per_second, seed; mu and epsilon
                        // already the mode's defaults when not given (q_learning.hpp resolved)
};

}  // namespace mograph
