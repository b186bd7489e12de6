// The "no pop" measure of issue 3: the largest per-frame joint jump at every join of a
// synthesized path and inside every transition clip, against the source clips' median jump.
#pragma once
#include <algorithm>
#include <vector>

#include "mograph/kinematics.hpp"
#include "mograph/motion_graph.hpp"
#include "mograph/synthesis.hpp"

namespace mograph::test {

// Largest joint displacement between frame f-1 and frame f.
inline double jump(const Motion& m, int f) {
    auto a = forward_kinematics(m, f - 1), b = forward_kinematics(m, f);
    double best = 0;
    for (size_t j = 0; j < a.size(); ++j) best = std::max(best, (b[j] - a[j]).norm());
    return best;
}

inline double median_jump(const std::vector<Motion>& clips) {
    std::vector<double> v;
    for (auto& m : clips)
        for (int f = 1; f < m.frames(); ++f) v.push_back(jump(m, f));
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
}

struct Pops {
    double median = 0;        // of the source clips
    double worst_join = 0;    // steps into and out of each shared frame of the path
    double worst_inside = 0;  // steps inside every transition clip of the graph
    int transitions = 0;
};

inline Pops measure_pops(const MotionGraph& g, const std::vector<int>& path, const Motion& out,
                         const SynthesisTrace& trace) {
    Pops p;
    p.median = median_jump(g.clips);
    for (size_t n = 1; n < path.size(); ++n) {
        int f = trace.edge_first_frame[n];  // the shared frame
        p.worst_join = std::max({p.worst_join, jump(out, f), jump(out, f + 1)});
    }
    for (int e = 0; e < g.edge_count(); ++e) {
        if (g.edges[e].kind != EdgeKind::Transition) continue;
        ++p.transitions;
        Motion m = edge_clip(g, e);
        for (int f = 1; f < m.frames(); ++f) p.worst_inside = std::max(p.worst_inside, jump(m, f));
    }
    return p;
}

}  // namespace mograph::test
