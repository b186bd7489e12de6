// Transition preview: see preview.hpp.
#include "mograph/preview.hpp"

#include <cmath>
#include <string>

#include "mograph/blend.hpp"
#include "mograph/distance_grid.hpp"
#include "mograph/error.hpp"
#include "mograph/point_clouds.hpp"

namespace mograph {

Motion motion_slice(const Motion& m, int first, int count) {
    if (first < 0 || count < 0 || first + count > m.frames())
        throw InputError("frames " + std::to_string(first) + ".." + std::to_string(first + count - 1) + " are outside '" +
                         m.name + "' (" + std::to_string(m.frames()) + " frames)");
    Motion out = m;
    const size_t J = size_t(m.joints());
    out.root_position.assign(m.root_position.begin() + first, m.root_position.begin() + first + count);
    out.rotation.assign(m.rotation.begin() + long(first * J), m.rotation.begin() + long((first + count) * J));
    if (!m.translation.empty())
        out.translation.assign(m.translation.begin() + long(first * J), m.translation.begin() + long((first + count) * J));
    return out;
}

namespace {

const Motion& clip_of(const MotionGraph& g, int c, const char* which) {
    if (c < 0 || c >= int(g.clips.size()))
        throw InputError(std::string("transition preview: ") + which + " " + std::to_string(c) + " is not a clip of the graph (" +
                         std::to_string(g.clips.size()) + " clips)");
    return g.clips[size_t(c)];
}

// The grid's ranges: a's window starts in [0, frames - k], b's ends in [k - 1, frames - 1].
void check_window(const Motion& m, int frame, int k, bool start, const char* which) {
    const int lo = start ? 0 : k - 1, hi = start ? m.frames() - k : m.frames() - 1;
    if (frame < lo || frame > hi)
        throw InputError(std::string("transition preview: ") + which + " frame " + std::to_string(frame) + " of '" + m.name +
                         "' is outside " + std::to_string(lo) + ".." + std::to_string(hi) + " (a " + std::to_string(k) +
                         "-frame window " + (start ? "starting" : "ending") + " there must fit in its " +
                         std::to_string(m.frames()) + " frames)");
}

int transition_edge(const MotionGraph& g, const TransitionPreview& p) {
    for (int e = 0; e < g.edge_count(); ++e) {
        const GraphEdge& ed = g.edges[e];
        if (ed.kind == EdgeKind::Transition && ed.clip_a == p.clip_a && ed.a_first == p.frame_a && ed.clip_b == p.clip_b &&
            ed.b_last == p.frame_b)
            return e;
    }
    return -1;
}

}  // namespace

TransitionPreview transition_preview(const MotionGraph& g, int clip_a, int frame_a, int clip_b, int frame_b, int block) {
    const Motion& a = clip_of(g, clip_a, "clip_a");
    const Motion& b = clip_of(g, clip_b, "clip_b");
    if (block < 1 || block > 64) throw InputError("transition preview: block must be 1 to 64 entries");
    TransitionPreview p;
    p.clip_a = clip_a;
    p.clip_b = clip_b;
    p.window = g.window_frames();
    p.blend = g.blend_frames();
    check_window(a, frame_a, p.window, true, "clip_a");
    check_window(b, frame_b, p.window, false, "clip_b");
    // The build's point clouds (every joint and end site, weight 1) and its reference distance;
    // for a block, its smallest entry (ties: the first in row-major order).
    const PointClouds pa = motion_points(a), pb = motion_points(b);
    p.distance = INFINITY;
    for (int i = frame_a; i < frame_a + block && i <= a.frames() - p.window; ++i)
        for (int j = frame_b; j < frame_b + block && j < b.frames(); ++j) {
            PlanarTransform t;
            const double d = window_distance_reference(pa, i, pb, j, p.window, &t);
            if (d < p.distance) {
                p.distance = d;
                p.align = t;
                p.frame_a = i;
                p.frame_b = j;
            }
        }
    frame_a = p.frame_a;
    frame_b = p.frame_b;
    p.window_a = motion_slice(a, frame_a, p.window);
    p.window_b = motion_slice(b, frame_b - p.window + 1, p.window);
    for (int f = 0; f < p.window_b.frames(); ++f) transform_frame(p.window_b, f, p.align);
    if (frame_a + p.blend <= a.frames() && frame_b - p.blend + 1 >= 0)
        p.blended = blend_transition(a, frame_a, b, frame_b - p.blend + 1, p.blend, p.align);
    p.edge = transition_edge(g, p);
    return p;
}

}  // namespace mograph
