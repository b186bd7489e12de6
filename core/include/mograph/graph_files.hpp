// A stored graph's files, built from its datasets and request: the glue of the server's builds
// (in process) and of `mograph graph build-job` (the same build handed to an MPI job), in one
// place so both store the same bytes. Also the job folder the two hand a build through.
#pragma once
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "mograph/motion_io.hpp"
#include "mograph/params_json.hpp"
#include "mograph/progress.hpp"
#include "mograph/transitions.hpp"

namespace mograph {

struct GraphBuildReport;  // graph_build.hpp

// One dataset of a graph request: the built-in walker, or files for the loader (an ASF before
// its AMCs).
struct GraphDataset {
    std::string id;                 // what the summary's "datasets" lists ("walker", "upload:...")
    bool walker = false;
    std::vector<NamedBytes> files;  // empty for the walker
};

struct GraphFile {
    std::string suffix;  // "clip<i>.mgvf", "graph", "png", "grid.f32", "json"
    std::string bytes;
};

// Loads the datasets with the request's options, builds the graph, painting its distance grid at
// most `grid_size` pixels a side, and returns its files in write order: "clip<i>.mgvf" (viewer
// frames), "graph" (graph_io binary), "png" and "grid.f32" (the picture and its per-pixel
// distances, little-endian float32, row-major), and last "json", the summary
// (graph_summary_json with the report and the grid, plus the normalized "request" and the dataset
// ids), which a store writes last as its commit marker. No motion, or no graph: InputError.
// `shard`: one process of a sharded build (every process calls this alike; transitions.hpp).
// Only rank 0 gets the files; the others get none. `report`, if given: this process's build
// report (its share of the grid, the bytes it sent).
std::vector<GraphFile> build_graph_files(const std::vector<GraphDataset>& datasets, const GraphRequest& request,
                                         int grid_size, const Progress& progress = {},
                                         const ShardExchange* shard = nullptr, GraphBuildReport* report = nullptr);

// ---- the job folder of `mograph graph build-job DIR` ---------------------------------------
// A build handed to other processes: the front end writes DIR, every process of the job reads it,
// rank 0 writes the files. Layout:
//   DIR/job.json       graph_job_json(): the request, the grid size, the datasets, and for each
//                      dataset file its loader name and where its bytes are (graph_job_input)
//   DIR/in/<d>-<f>     the bytes of dataset d's file f
//   DIR/out/<suffix>   the built files, in a folder renamed into place whole when all are written
//   DIR/done           graph_job_done_json(): written after out/, the suffixes in write order
struct GraphJob {
    GraphRequest request;
    int grid_size = 512;
    std::vector<GraphDataset> datasets;  // files' bytes are in the folder, not here
};

constexpr const char* kGraphJobFile = "job.json";
constexpr const char* kGraphJobOut = "out";
constexpr const char* kGraphJobDone = "done";

// "in/<d>-<f>": the folder's file with dataset d's file f (never the upload's own name).
std::string graph_job_input(size_t dataset, size_t file);
nlohmann::json graph_job_json(const GraphJob& job);
// Reads what graph_job_json wrote (file bytes left empty). A wrong format, version or field:
// InputError naming `where` and the field.
GraphJob graph_job_from_json(const nlohmann::json& j, const std::string& where);

nlohmann::json graph_job_done_json(const std::vector<GraphFile>& files);
// The suffixes, checked: each a plain file name (no folders), "json" last.
std::vector<std::string> graph_job_done_from_json(const nlohmann::json& j, const std::string& where);

}  // namespace mograph
