// Q-learning speed: steps per second on a graph the size of a small built motion graph, both
// state models. Target (issue 4): 10000 episodes x 50 steps in under 50 ms. Prints, never asserts.
#include <chrono>
#include <cstdio>

#include "mograph/detmath.hpp"
#include "mograph/q_learning.hpp"
#include "mograph/rng.hpp"

using namespace mograph;

int main() {
    // 400 nodes, about 4 out-edges each (a 25 % ratio graph of a few clips looks like this).
    MotionGraph g;
    const int N = 400;
    g.nodes.resize(N);
    Rng rng(3);
    for (int n = 0; n < N; ++n) {
        auto add = [&](int to) {
            GraphEdge e;
            e.from = n;
            e.to = to;
            e.duration = 0.3 + 0.5 * rng.uniform();
            double yaw = (rng.uniform() - 0.5) * 0.8;
            e.dx = 0.2 * (rng.uniform() - 0.5);
            e.dz = 1.3 * e.duration;
            e.dyaw = yaw;
            e.frames = int(e.duration * 30);
            g.edges.push_back(e);
        };
        add((n + 1) % N);
        for (int k = 0; k < 3; ++k) add(int(rng.below(N)));
    }
    g.rebuild_adjacency();
    for (StateMode mode : {StateMode::Paper, StateMode::Relative}) {
        EnvOptions eo;
        eo.mode = mode;
        Environment env(g, eo);
        double best = 1e9;
        long steps = 0;
        for (int rep = 0; rep < 5; ++rep) {
            QLearner ql(env, training_preset("exp2-2"), QParams{});
            auto t0 = std::chrono::steady_clock::now();
            ql.train();
            double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
            best = std::min(best, s);
            steps = ql.steps_done();
        }
        std::printf("%-8s mode: %d nodes, %d edges: 10000 episodes x 50 steps in %.1f ms (%.1f M steps/s; target < 50 ms: %s)\n",
                    mode_name(mode), g.node_count(), g.edge_count(), best * 1e3, steps / best / 1e6,
                    best < 0.05 ? "met" : "NOT met");
    }
    return 0;
}
