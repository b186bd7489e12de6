// The motion graph (Kovar et al. 2002, seed §2.1): nodes are choice frames, edges are clips.
// Building lives in graph_build.hpp; this header is the data every later stage (RL, synthesis,
// server, browser) reads.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "mograph/alignment.hpp"
#include "mograph/motion.hpp"

namespace mograph {

struct GraphParams {
    double fps = 30.0;             // clips are resampled to this rate before the grid
    double window_seconds = 1.0 / 3.0;  // Kovar window k (also the blend length unless set)
    double blend_seconds = 0.0;    // transition length; 0 = same as the window
    double ratio = 0.2;            // keep the best fraction of local minima (paper: 0.2/0.25/0.5)
    double threshold = 0.0;        // absolute distance threshold; 0 = none
    int min_clip_gap_frames = 0;   // same-clip pairs with |i - j| below this are trivial; 0 = window
};

// Frame conventions (shared endpoints): a node is one frame of one clip. An edge plays frames that
// START at its from-node's pose and END at its to-node's pose, both included. When a path joins
// edge e1 then e2, e2's first frame equals e1's last frame up to a planar rigid motion; synthesis
// aligns e2 by Eq.1 between those two frames and plays the shared frame once.
// Transition (Kovar): the grid entry D(a, i, b, j) compares clip a's frames [i, i+k-1] with clip
// b's frames [j-k+1, j]; the edge goes from node (a, i) to node (b, j) and plays k frames blended
// with alpha(p) (Eq.3): frame 0 is pure a[i], frame k-1 is pure (aligned) b[j]. (With
// blend_seconds set, the edge plays blend_frames() frames a[i, i+kb-1] into b[j-kb+1, j] instead.)
struct GraphNode {
    int clip = 0;                  // index into MotionGraph::clips
    int frame = 0;                 // frame of that clip where a choice can be made
};

enum class EdgeKind : uint8_t { Original, Transition };

struct GraphEdge {
    int from = 0, to = 0;          // node indices
    EdgeKind kind = EdgeKind::Original;
    // Original: frames [a_first, a_last] of clip_a. Transition: frames [a_first, a_last] of clip_a
    // blended (Eq.2-3) into frames [b_first, b_last] of clip_b (same length), clip_b aligned by Eq.1.
    int clip_a = 0, a_first = 0, a_last = 0;
    int clip_b = -1, b_first = -1, b_last = -1;
    int frames = 0;                // frames played along this edge
    double duration = 0;           // seconds
    // Root displacement over the edge on the ground plane, expressed in the heading frame of its
    // first frame: world displacement = yaw_rotation(h0) * (dx, 0, dz), h0 = yaw_of(first root
    // rotation). So dz is along the heading (forward) and dx along the heading frame's +x axis,
    // which in our Y-up right-handed frame is the character's LEFT. dyaw = heading change over
    // the edge, wrapped to (-pi, pi].
    double dx = 0, dz = 0, dyaw = 0;
    double distance = 0;           // Eq.1 distance (transitions), 0 for original pieces
    // Transitions: Eq.1's transform mapping clip_b's window onto clip_a's (what blending applies
    // to clip_b's frames). Identity for original pieces.
    PlanarTransform align;
};

// A length in seconds as whole frames at `fps` (nearest; 0 for a length <= 0): the one rounding
// of windows and blends, for graphs and for the grid search alike.
inline int frames_at(double seconds, double fps) { return seconds > 0 ? int(seconds * fps + 0.5) : 0; }

struct MotionGraph {
    static constexpr int kFormatVersion = 1;
    GraphParams params;
    std::vector<Motion> clips;     // the source clips, resampled to params.fps
    std::vector<GraphNode> nodes;
    std::vector<GraphEdge> edges;
    std::vector<std::vector<int>> out;  // out[node] = indices of edges leaving it

    // Transition length in frames (Eq.3's k) and the Kovar window in frames at params.fps.
    int window_frames() const { return frames_of(params.window_seconds); }
    int blend_frames() const { return params.blend_seconds > 0 ? frames_of(params.blend_seconds) : window_frames(); }
    int frames_of(double seconds) const { return frames_at(seconds, params.fps); }

    int node_count() const { return int(nodes.size()); }
    int edge_count() const { return int(edges.size()); }
    void rebuild_adjacency() {
        out.assign(nodes.size(), {});
        for (int e = 0; e < edge_count(); ++e) out[edges[e].from].push_back(e);
    }
};

}  // namespace mograph
