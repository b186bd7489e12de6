// Hand-made motion graphs for the RL tests: edges carry only what the learners read.
#pragma once
#include "mograph/motion_graph.hpp"

namespace mograph::test {

// An edge that moves the root (dx, dz) in its start heading frame and turns by dyaw.
inline GraphEdge edge(int from, int to, double dx, double dz, double dyaw, double dur = 1.0) {
    GraphEdge e;
    e.from = from; e.to = to; e.dx = dx; e.dz = dz; e.dyaw = dyaw; e.duration = dur; e.frames = 30;
    return e;
}

}  // namespace mograph::test
