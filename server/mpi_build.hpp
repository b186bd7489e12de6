// The --mpi hand-off: a graph build run as an MPI job (`<launcher> mograph graph build-job DIR`)
// instead of in the server's process. The job folder (core graph_files.hpp) carries the request
// and the datasets' bytes; every rank reads it, rank 0 writes the files, the server stores them
// exactly as an in-process build's.
#pragma once
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "mograph/graph_files.hpp"
#include "mograph/progress.hpp"
#include "store.hpp"

namespace mograph::server {

struct MpiLauncher {
    std::vector<std::string> command;  // e.g. {"/usr/bin/mpirun", "-np", "8"}, the program resolved
    std::string mograph;               // the mograph CLI the ranks run
};

// From --mpi "CMD" and --mograph PATH ("" = the mograph next to this server, `server_exe`: in its
// folder or the one above, as the build lays them out). InputError naming the option when CMD
// does not split, names no program, or no mograph CLI is found.
MpiLauncher make_mpi_launcher(const std::string& command, const std::string& mograph, const std::string& server_exe);

// This process's executable ("" when unknown).
std::string this_executable();

// Writes the job folder under the store's temp area, runs the launcher on it, forwards the
// child's "progress STAGE FRACTION" lines to `progress` and returns the files of DIR/out in write
// order. The folder is removed in every case. A failed child: std::runtime_error with how it
// ended and its own error lines (which name the rank); `cancelled` true: the child is stopped
// and this throws.
std::vector<GraphFile> build_graph_with_mpi(const MpiLauncher& launcher, Store& store,
                                            const std::vector<GraphDataset>& datasets, const nlohmann::json& params,
                                            int grid_size, const Progress& progress,
                                            const std::function<bool()>& cancelled);

// The lines of a failed job's stderr worth showing: mograph's own error lines (rank 0's, and
// "rank N: mograph: ..." of a rank failing on its own) and mpirun's on a rank that died, else
// the last four non-empty lines; at most `max_chars`.
std::string child_error_lines(const std::string& stderr_text, size_t max_chars = 2000);

}  // namespace mograph::server
