// Job folders for `mograph graph build-job DIR` tests, written as mograph-server --mpi writes them
// (core graph_files.hpp), and the files a finished job left in DIR/out.
#pragma once
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "mograph/bvh.hpp"
#include "mograph/graph_files.hpp"
#include "mograph/json_text.hpp"
#include "mograph/synthetic.hpp"
#include "test_support.hpp"

namespace mograph::test {

inline std::string walker_bvh(double seconds) {
    WalkerOptions wo;
    wo.seconds = seconds;
    return write_bvh(make_walker(wo));
}

inline void write_bytes(const std::filesystem::path& p, const std::string& bytes) {
    std::filesystem::create_directories(p.parent_path());
    std::ofstream(p, std::ios::binary) << bytes;
}

// The folder of `job`, whose datasets carry their bytes.
inline void write_job_folder(const std::filesystem::path& dir, const GraphJob& job) {
    std::filesystem::create_directories(dir);
    for (size_t d = 0; d < job.datasets.size(); ++d)
        for (size_t f = 0; f < job.datasets[d].files.size(); ++f)
            write_bytes(dir / graph_job_input(d, f), job.datasets[d].files[f].bytes);
    write_bytes(dir / kGraphJobFile, dump_json(graph_job_json(job)));
}

// Two uploaded BVH walkers of different length, with a ratio that keeps more transitions.
inline GraphJob two_bvh_job() {
    GraphJob job;
    job.request.graph.ratio = 0.3;
    job.grid_size = 96;  // blocks of several entries per pixel
    job.datasets.push_back({"upload:aaaaaaaaaaaaaaaa", false, {{"walk6.bvh", walker_bvh(6.0)}}});
    job.datasets.push_back({"upload:bbbbbbbbbbbbbbbb", false, {{"walk9.bvh", walker_bvh(9.0)}}});
    return job;
}

// DIR/out's files in the order DIR/done lists them; empty when there is no done.
inline std::vector<GraphFile> job_output(const std::filesystem::path& dir) {
    std::vector<GraphFile> files;
    if (!std::filesystem::exists(dir / kGraphJobDone)) return files;
    const auto done = nlohmann::json::parse(read_file((dir / kGraphJobDone).string()));
    for (const std::string& suffix : graph_job_done_from_json(done, "done"))
        files.push_back({suffix, read_file((dir / kGraphJobOut / suffix).string())});
    return files;
}

}  // namespace mograph::test
