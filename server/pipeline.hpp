// The server's only contact with the core's graph and learning code: validate request
// parameters, build a graph's stored files, train a policy, roll it out. Everything else in
// server/ is HTTP, storage and jobs.
#pragma once
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "datasets.hpp"
#include "mograph/graph_files.hpp"
#include "mograph/motion_graph.hpp"
#include "mograph/progress.hpp"

namespace mograph::server {

// Every graph is stored with its distance-grid picture, painted during the build (GET
// /api/graphs/{id}/grid.png, and its per-pixel distances as grid.f32), at most this many pixels a side.
constexpr int kGridImageSize = 512;

// Bumped when the stored files of a graph or policy change meaning; part of every content id.
// 2: one JSON dialect (params_json.hpp): window_seconds/blend_seconds, the flat training spec,
// the summary's "request" and "grid".
constexpr int kArtifactVersion = 2;

// A request in params_json.hpp's dialect with every default filled in, so {} and the spelled-out
// defaults get the same content id; `deprecated` lists the old names it used.
struct Normalized {
    nlohmann::json value;
    std::vector<std::string> deprecated;
};
// Graph request params (graph params and load options). Unknown keys, wrong types and values
// out of range throw InputError (400).
Normalized normalize_graph_params(const nlohmann::json& params);
// Policy request: the training spec, checked and completed the same way.
Normalized normalize_policy_spec(const nlohmann::json& body);

// A graph's files in write order (core graph_files.hpp). The last one, "json" (the summary), is
// the commit marker: a graph exists exactly when its summary does, so files of a build killed
// halfway stay invisible. The summary has "clip_count" "clip<i>.mgvf" viewer-frame files.
using StoredFile = GraphFile;
// The resolved datasets as the core build takes them (their bytes moved, not copied).
std::vector<GraphDataset> graph_datasets(std::vector<DatasetInput> inputs);
// Builds in this process. `params`: normalize_graph_params' value.
std::vector<StoredFile> build_graph_in_process(const std::vector<GraphDataset>& datasets,
                                                const nlohmann::json& params, const Progress& progress);

// Trains on the stored graph (its "graph" file) and returns the policy file: JSON with the greedy
// table, the learning curve and the Q-table hash.
std::string train_policy_file(const std::string& graph_bytes, const nlohmann::json& spec,
                              const Progress& progress);

// A stored graph file, decoded (and validated) by the core reader.
std::shared_ptr<const MotionGraph> load_graph_file(const std::string& graph_bytes);

// Greedy rollout of a stored policy under a replay schedule ("50:+x,50:+z"). JSON unless
// `frames`, then the viewer-frame binary (viewer_frames.hpp).
std::string rollout_policy(const MotionGraph& graph, const std::string& policy_bytes,
                           const std::string& schedule, uint64_t seed, bool frames);

}  // namespace mograph::server
