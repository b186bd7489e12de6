// Synthesis (seed §2.3): a path of graph edges becomes one continuous world-space motion.
#pragma once
#include <cstdint>
#include <vector>

#include "mograph/alignment.hpp"
#include "mograph/motion_graph.hpp"

namespace mograph {

// The frames edge `edge` plays, in its clip's own coordinates: the original frames
// [a_first, a_last] of clip_a, or the blended transition (blend.hpp) in clip_a's coordinates.
Motion edge_clip(const MotionGraph& g, int edge);

// Eq.1's T between the last frame of `current` and the first frame of `next` (all joints and end
// sites, weight 1): T maps next's first pose onto current's last pose. Computed around the
// current pose's ground centroid so float precision does not depend on where the clip lies.
PlanarTransform join_transform(const Motion& current, const Motion& next);

// What synthesize did, for tests and viewers.
struct SynthesisTrace {
    std::vector<int> edge_first_frame;           // output frame where each edge's first frame lies
    std::vector<PlanarTransform> edge_transform; // clip coordinates -> world, per edge
    double max_join_error = 0;  // largest joint distance between a shared frame's two poses (m)
};

// Plays the edges of `edge_path` one after another. The first clip is placed by `start`; each next
// clip is transformed by Eq.1's T between the (world) last frame of the current clip and the first
// frame of the next, and the shared frame is played once. Each T is solved between the two clips
// in their own coordinates and composed in double, so the error per join stays at double rounding
// and does not grow with the path length. Throws InputError for an empty path, an edge index out
// of range, or consecutive edges that do not meet at a node.
Motion synthesize(const MotionGraph& g, const std::vector<int>& edge_path,
                  const PlanarTransform& start = {}, SynthesisTrace* trace = nullptr);

// A random walk of `steps` edges: from start_node (-1 = a node drawn by Rng(seed)), each step takes
// an out edge drawn uniformly. Stops early at a node without out edges (none after SCC pruning).
std::vector<int> random_walk(const MotionGraph& g, int steps, uint64_t seed, int start_node = -1);

}  // namespace mograph
