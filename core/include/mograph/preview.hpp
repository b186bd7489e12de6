// Transition preview (the page's distance grid, clicked): the two windows one grid entry compares,
// the second moved onto the first by Eq.1's transform, and the transition clip blended from them
// (Eq.2-3), with the entry's distance and alignment, so a transition can be looked at.
#pragma once
#include "mograph/alignment.hpp"
#include "mograph/motion.hpp"
#include "mograph/motion_graph.hpp"

namespace mograph {

struct TransitionPreview {
    // The grid entry D(clip_a, frame_a, clip_b, frame_b) (distance_grid.hpp): clip a's window
    // starts at frame_a, clip b's ends at frame_b.
    int clip_a = 0, frame_a = 0, clip_b = 0, frame_b = 0;
    int window = 0;              // frames compared (Kovar's window)
    int blend = 0;               // frames of the transition clip (Eq.3's k)
    double distance = 0;         // Eq.1, as the build refines selected transitions (double reference)
    PlanarTransform align;       // maps b's window onto a's (theta, x0, z0)
    Motion window_a;             // a[frame_a, frame_a + window - 1]
    Motion window_b;             // b[frame_b - window + 1, frame_b], moved by align
    Motion blended;              // a[frame_a ..] blended into b[.. frame_b] (blend frames); empty when it
                                 // does not fit inside the clips (the build skips such transitions)
    int edge = -1;               // the graph's transition edge with these ends, -1 if none (not
                                 // selected, or pruned with the parts outside the largest SCC)
};

// Throws InputError for a clip outside the graph or a window that leaves its clip (naming both).
// block > 1: the entry with the smallest distance among the block x block entries from (frame_a,
// frame_b) on (one pixel of the grid picture, which shows each block's minimum), clipped to the grid.
TransitionPreview transition_preview(const MotionGraph& g, int clip_a, int frame_a, int clip_b, int frame_b,
                                     int block = 1);

// Frames [first, first + count) of m as a motion of their own (same skeleton, fps, units).
Motion motion_slice(const Motion& m, int first, int count);

}  // namespace mograph
