// Fingerprints of the distance grid and the transition search, to compare builds bit for bit
// (native kernel variants, WASM with and without threads) from the same raw files, and to time
// the grid the same way everywhere. Runs what build_motion_graph runs up to the transitions:
// resample to params.fps, point clouds of every joint, find_transitions with the graph's window;
// on request also the whole graph build and a Q-learning run on it, so every step of the data
// path from the raw files to the Q-table is fingerprinted.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "mograph/motion.hpp"
#include "mograph/motion_graph.hpp"

namespace mograph {

struct GridDigestOptions {
    int threads = 0;         // grid workers (0 = hardware)
    bool tiles = true;       // hash every tile's distances (slower; off for timing)
    bool graph = false;      // also build the graph and hash graph_to_binary
    nlohmann::json train;    // a training spec (params_json.hpp): also train on the graph, hash the Q-table
    int repeat = 1;          // run the search this many times; seconds is the best run
    int walker_frames = 0;   // > 0: ignore the clips, use the built-in walker of this many frames
};

struct GridDigest {
    std::string kernel;      // the grid kernel variant that ran
    int threads = 0, clips = 0;
    int64_t frames = 0, pairs = 0, minima = 0, selected = 0;
    std::string clouds;      // FNV-1a 64 (hex) of the point clouds (loaders, resampling, FK)
    std::string tiles;       // of every tile's core distances in visiting order
    std::string transitions; // of the selected transitions: indices, double distance, alignment
    std::string graph;       // of graph_to_binary of the built graph ("" unless asked)
    std::string q_hash;      // q_table_hash after training on that graph ("" unless asked)
    double seconds = 0;      // find_transitions, best of `repeat` (the tile hashing included if asked)
    double first_seconds = 0;  // the first run
};

GridDigest grid_digest(const std::vector<Motion>& clips, const GraphParams& params, const GridDigestOptions& options);

// The same from JSON: request {threads, tiles, graph, train, repeat, walker_frames} (any may be
// missing; train is a training spec object), result {kernel, threads, clips, frames, pairs, minima,
// selected, clouds, tiles, transitions, graph, q_hash, seconds, first_seconds}. Throws InputError
// on bad values.
nlohmann::json grid_digest_json(const std::vector<Motion>& clips, const nlohmann::json& request);

}  // namespace mograph
