// The one JSON dialect of mograph's parameters and reports, mapped in one place for every front
// end (the browser session, the server, graph files, the bindings).
#pragma once
#include <nlohmann/json.hpp>

#include "mograph/graph_build.hpp"
#include "mograph/grid_image.hpp"

namespace mograph {

// Build report: {clips, frames, window_frames, blend_frames, pairs, local_minima, selected,
// transitions_skipped, nodes_before, edges_before, transition_edges_before, nodes_after,
// edges_after, transition_edges_after, frames_kept, frames_kept_share, stage_seconds: {resample,
// points, grid, edges, scc}, seconds, message}.
nlohmann::json report_json(const GraphBuildReport& report);

// Distance-grid picture, without its pixels: {width, height, block, window_frames, grey_scale,
// local_minima, selected, offset}. offset[c] is the first stacked row (and column) of clip c, the
// last entry the total: pixel row y shows window start (y * block - offset[c]) of the clip c with
// offset[c] <= y * block < offset[c + 1]; column x the window end (x * block - offset[c] + window_frames - 1).
// The pixels travel as a PNG (encode_png) and the per-pixel distances as float32 (the block minima).
nlohmann::json grid_json(const GridImage& image);

}  // namespace mograph
