// Building the motion graph (Kovar et al. 2002; seed §2.1-2.2) from clips of one skeleton.
#pragma once
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "mograph/grid_image.hpp"
#include "mograph/motion_graph.hpp"
#include "mograph/progress.hpp"
#include "mograph/transitions.hpp"

namespace mograph {

// What building did, stage by stage, for the CLI and the page to show.
struct GraphBuildReport {
    int clips = 0;
    int frames = 0;                  // all clips' frames after resampling to params.fps
    int window_frames = 0, blend_frames = 0;
    int64_t pairs = 0;               // grid entries evaluated
    int64_t shard_pairs = 0;         // sharded: the entries this process computed (else = pairs)
    int64_t sent_bytes = 0;          // sharded: candidate bytes this process sent to rank 0
    int local_minima = 0;            // 8-neighbour local minima (below the threshold, if any)
    int selected = 0;                // transitions kept by the ratio
    int transitions_skipped = 0;     // selected but the blend does not fit inside the clips
    int nodes_before = 0, edges_before = 0, transition_edges_before = 0;
    int nodes_after = 0, edges_after = 0, transition_edges_after = 0;
    int frames_kept = 0;             // source frames on original edges that survive SCC pruning
    double frames_kept_share = 0;    // frames_kept / frames
    std::vector<std::pair<std::string, double>> stage_seconds;  // resample, points, grid, edges, scc
    double seconds = 0;              // the whole build
    std::string message;             // why the graph is empty; empty otherwise
};

// The grid search of a graph's parameters: the window in frames (frames_at), ratio, threshold and
// the same-clip gap. Every caller that searches a graph's grid uses this one mapping.
TransitionOptions transition_options(const GraphParams& params);

// Resample every clip to params.fps, compute point clouds, find transitions (Eq.1 grid, local
// minima, threshold/ratio), put nodes at clip starts and ends and at every transition endpoint,
// make edges (original pieces between consecutive nodes of a clip + transition clips), then keep
// the largest strongly connected component. Bad input (no clips, a clip with fewer than two
// frames or shorter than the window or the blend, NaN, clips with different skeletons, bad
// parameters) throws InputError naming the clip. If no transition survives, returns a graph with
// the clips but no nodes or edges and says why in report->message.
// `shard`, if given, makes this one process of a sharded build (transitions.hpp: every process
// calls this with the same clips and parameters; rank 0 gets the graph, the others an empty one
// with report->message set); with `grid`, each process paints its shard and rank 0's picture is
// that of the whole grid.
// `grid`, if given, paints the distance-grid picture from the build's own grid pass (the tiles
// stream through it once; nothing is computed twice): afterwards grid->image() holds it.
// `clips` by value: a caller done with its clips moves them in (a large corpus is not copied).
MotionGraph build_motion_graph(std::vector<Motion> clips, const GraphParams& params,
                               const Progress& progress = {}, GraphBuildReport* report = nullptr,
                               GridPainter* grid = nullptr, const ShardExchange* shard = nullptr);

// Ground displacement (dx, dz) of `to` relative to `from` in from's heading frame, and the
// heading change wrapped to (-pi, pi] (GraphEdge's convention).
void edge_motion(const Vec3& from_pos, const Quat& from_rot, const Vec3& to_pos, const Quat& to_rot,
                 double& dx, double& dz, double& dyaw);

}  // namespace mograph
