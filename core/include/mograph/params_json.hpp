// The one JSON dialect of mograph's parameter sets, summaries and reports, mapped in one place:
// the browser session (session.cpp, wasm/bindings.cpp), the server (server/pipeline.cpp) and graph
// files (graph_io.cpp) read and write them only through these functions, and every range check
// is one check_params.
//
// The dialect (request fields are all optional; defaults in brackets):
//   graph params   {fps [30], window_seconds [1/3], blend_seconds [0 = the window], ratio [0.2],
//                   threshold [0 = none], min_clip_gap_frames [0 = the window]}
//                   the same object is the "params" of a graph file (graph_to_json)
//   load options   {drop_tpose [false], bvh_unit_scale [0 = detect], amc_fps [120],
//                   bvh_positions ["auto" | "add" | "replace"; bvh.hpp], root_joint ["" = detected;
//                   kinematics.hpp detect_ground_joint]} (the last two written only when given)
//                   the server's graph request takes them beside the graph params
//   training spec  {schedule ["exp1"; a preset or "N:DIR,..."], episodes [0 = the schedule's
//                   own total, else the schedule scaled to it], mode ["paper" | "relative"],
//                   seed [1], max_steps [50], mu [paper 0.1, relative 1], gamma [0.9],
//                   epsilon [paper 0.1, relative 0.5], gamma_per_second [false],
//                   bins [16; relative mode], reward_joint ["" = the root]}
//                   start ["random" | "fixed" | "fixed:NODE"]
//   experiment options (the page's "Run the paper's experiments", `mograph experiment paper`'s
//                  flags): {ratios [[0.2, 0.25, 0.5]], experiments [["exp1", "exp2-1", "exp2-2"]],
//                   modes [["paper", "relative"]], starts [["random", "fixed"]], seeds [20],
//                   seed [1, the first], episodes [10000], max_steps [50], mu, gamma, epsilon,
//                   gamma_per_second, bins [16], replay_seconds [12], heading_seconds [30],
//                   heading_lead_in [5], steering ["exact" | "bins"], course_lookahead [3],
//                   label [""], params [graph params without ratio: the ratios set it]}
//   summary        graph_summary_json; its "report" is report_json, its "grid" grid_json
// Old spellings are still read for one release; each use adds a sentence to `deprecated`,
// which replies carry as "deprecated": [...]: window -> window_seconds, blend -> blend_seconds,
// learning_rate -> mu, and the server's nested training {"params": {...}} -> the flat spec.
//
// Layering: this header includes only the graph and loader data types it maps; the build report,
// the grid picture and the training spec (training_spec.hpp) are declared, so graph_build.cpp and
// graph_io.cpp can use the dialect without including the learner's headers.
#pragma once
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "mograph/motion_graph.hpp"
#include "mograph/motion_io.hpp"

namespace mograph {

struct ExperimentOptions; // experiment.hpp
struct GraphBuildReport;  // graph_build.hpp
struct GridImage;         // grid_image.hpp
struct TrainingSpec;      // training_spec.hpp

using Deprecations = std::vector<std::string>;

// A graph request of the server: what to build and how to load its files.
struct GraphRequest {
    GraphParams graph;
    LoadOptions load;
};

// Range checks, one per parameter set (InputError naming the field). build_motion_graph and the
// JSON readers below call them; check_params(TrainingSpec) adds the schedule, bins and job size
// to q_learning's check_q_params (the learner's own ranges).
void check_params(const GraphParams& p);
void check_params(const LoadOptions& o);
void check_params(const TrainingSpec& t);
// Every list non-empty, ratios in (0, 1], seeds in [1, 1000], episodes within limits, the learner's
// and the graph's ranges, and the whole job (configurations x seeds x episodes x steps) bounded.
void check_params(const ExperimentOptions& o);

// Readers: unknown fields, wrong types and out-of-range values throw InputError naming the field.
GraphParams graph_params_from_json(const nlohmann::json& params, Deprecations* deprecated = nullptr);
LoadOptions load_options_from_json(const nlohmann::json& options);
GraphRequest graph_request_from_json(const nlohmann::json& params, Deprecations* deprecated = nullptr);
TrainingSpec training_spec_from_json(const nlohmann::json& spec, Deprecations* deprecated = nullptr);
ExperimentOptions experiment_options_from_json(const nlohmann::json& options);

// Writers: every field, defaults filled in, so equal requests write equal JSON (the server's
// content ids hash it). Reading what they write gives the same values back.
nlohmann::json graph_params_json(const GraphParams& p);
nlohmann::json load_options_json(const LoadOptions& o);
nlohmann::json graph_request_json(const GraphRequest& r);  // graph params and load options, flat
nlohmann::json training_spec_json(const TrainingSpec& t);  // schedule as scaled text, no "episodes"
nlohmann::json experiment_options_json(const ExperimentOptions& o);  // mu / epsilon only when set

// Build report: {clips, frames, window_frames, blend_frames, pairs, local_minima, selected,
// transitions_skipped, nodes_before, edges_before, transition_edges_before, nodes_after,
// edges_after, transition_edges_after, frames_kept, frames_kept_share, stage_seconds: {resample,
// points, grid, edges, scc}, seconds, message}.
nlohmann::json report_json(const GraphBuildReport& report);

// Distance-grid picture without its pixels: {width, height, block, window_frames, grey_scale,
// local_minima, selected, offset}. offset[c] is the first stacked row (and column) of clip c, the
// last entry the total: pixel row y shows window start (y * block - offset[c]) of the clip c with
// offset[c] <= y * block < offset[c + 1]; column x the window end (x * block - offset[c] +
// window_frames - 1). The pixels travel as a PNG (encode_png), the per-pixel distances (block
// minima) as float32.
nlohmann::json grid_json(const GridImage& image);

// One edge without its alignment: {from, to, kind, clip_a, a_first, a_last, clip_b, b_first,
// b_last, frames, duration, dx, dz, dyaw, distance} (graph files add "align").
nlohmann::json edge_json(const GraphEdge& e);

// The graph summary, the one shape the session, the server and the page use: {version, params,
// node_count, edge_count, transition_count, clip_count, frames_in_original_edges, clips: [{name,
// frames, fps, kept_frames}], nodes: [{clip, frame}], edges: [edge_json...]} and, when given,
// "report" and "grid". No pose data. kept_frames: the clip's frame ranges [[first, last], ...]
// (inclusive) that original edges of the graph still play; the rest was cut by the SCC prune
// (or lies beyond the clip's last node), which the page greys. (The server adds id, datasets,
// request and urls.)
// elements = false leaves out "nodes" and "edges" (graph_columns has them as arrays).
nlohmann::json graph_summary_json(const MotionGraph& g, const GraphBuildReport* report = nullptr,
                                  const GridImage* grid = nullptr, bool elements = true);

// The summary's nodes and edges as one array per field, in graph order (edge_json's fields;
// kind: 0 original, 1 transition). The browser's worker builds the page's objects from these:
// as JSON text, 309 edges of the walker were a sixth of its first build (the serializer ran in
// V8's baseline tier, then was optimized on the other core while the build went on).
struct GraphColumns {
    std::vector<int> node_clip, node_frame;
    std::vector<int> from, to, kind, clip_a, a_first, a_last, clip_b, b_first, b_last, frames;
    std::vector<double> duration, dx, dz, dyaw, distance;
};
GraphColumns graph_columns(const MotionGraph& g);

}  // namespace mograph
