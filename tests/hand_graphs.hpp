// Hand-made motion graphs for the RL tests: edges carry only what the learners read.
#pragma once
#include "mograph/detmath.hpp"
#include "mograph/motion_graph.hpp"

namespace mograph::test {

// An edge that moves the root (dx, dz) in its start heading frame and turns by dyaw.
inline GraphEdge edge(int from, int to, double dx, double dz, double dyaw, double dur = 1.0) {
    GraphEdge e;
    e.from = from; e.to = to; e.dx = dx; e.dz = dz; e.dyaw = dyaw; e.duration = dur; e.frames = 30;
    return e;
}

// One node; walk 1 m forward (edge 0), or turn a quarter left (edge 1, dyaw +90 deg) / right
// (edge 2, -90 deg) while walking 1 m.
inline MotionGraph steerable() {
    MotionGraph g;
    g.nodes.resize(1);
    g.edges = {edge(0, 0, 0, 1, 0), edge(0, 0, 0, 1, det::kHalfPi), edge(0, 0, 0, 1, -det::kHalfPi)};
    g.rebuild_adjacency();
    return g;
}

// Three nodes; edges go straight, veer, turn by a quarter turn (multiples of the 4-bin width so
// the bin model is exact), with different lengths and durations.
inline MotionGraph small_graph() {
    MotionGraph g;
    g.nodes.resize(3);
    const double q = det::kHalfPi;
    g.edges = {edge(0, 1, 0.0, 1.0, 0.0, 1.0),  edge(0, 2, 0.5, 0.8, q, 0.5),   edge(1, 2, -0.4, 0.9, -q, 1.5),
               edge(1, 0, 0.0, 1.2, 0.0, 1.0),  edge(2, 0, 0.3, 1.0, 2 * q, 0.8), edge(2, 1, 0.0, 0.6, 0.0, 0.4),
               edge(2, 2, -0.2, 0.3, q, 0.3)};
    g.rebuild_adjacency();
    return g;
}

}  // namespace mograph::test
