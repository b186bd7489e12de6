// Transition points (Kovar 2002 §3.1, seed §2.2): local minima of the distance grid, kept when
// below a threshold and/or among the best fraction r of all local minima.
#pragma once
#include <cstdint>
#include <functional>
#include <vector>

#include "mograph/alignment.hpp"
#include "mograph/distance_grid.hpp"
#include "mograph/motion.hpp"
#include "mograph/progress.hpp"

namespace mograph {

// A transition from node (clip_a, frame_a) to node (clip_b, frame_b): the grid entry
// D(clip_a, frame_a, clip_b, frame_b), i.e. clip a's frames [frame_a, frame_a + k - 1] against
// clip b's frames [frame_b - k + 1, frame_b] (distance_grid.hpp).
struct Transition {
    int clip_a = 0, frame_a = 0, clip_b = 0, frame_b = 0;
    double distance = 0;  // local_minima: the grid's (float) value; selected: recomputed in double (reference)
    PlanarTransform align;  // maps clip b's window onto clip a's (Eq.1); set for `selected` only
};

// A local minimum of the grid by its stacked position, all clips' windows stacked: row = first
// row of clip a + frame_a, col = first column of clip b + (frame_b - (k - 1)). The grid
// picture's coordinates (GridImage: pixel = position / block).
struct GridMinimum {
    float distance;
    uint32_t row, col;
};
using MinimaVisitor = std::function<void(const std::vector<GridMinimum>&)>;

// How the processes of a sharded build (one per GridShard, e.g. MPI ranks) pool what their
// shards found. Core knows no MPI: the CLI fills these in (cli/mpi_exchange.cpp). Every process
// calls find_transitions with the same clips and options; rank 0 (shard.index 0) ends with the
// selection, the others with an empty one. Both calls are collective: every process makes them.
struct ShardExchange {
    GridShard shard;
    int threads = 0;  // grid workers of this process (0 = hardware): ranks sharing a node split its cores
    std::function<int64_t(int64_t)> sum;  // the sum of a value over all processes, on every one
    // Every process's bytes, concatenated in shard order, on rank 0; empty on the others.
    std::function<std::vector<char>(const std::vector<char>&)> gather;
};

struct TransitionOptions {
    int window = 10;         // k frames
    double ratio = 0.2;      // keep the best fraction of the local minima, in (0, 1]
    double threshold = 0;    // keep only local minima with distance < threshold; 0 = no threshold
    int min_gap = 0;         // same-clip pairs whose windows start closer than this are trivial; 0 = window
    int tile = 256;          // grid tile edge (memory O(N * tile)); does not change the result
    int threads = 0;         // grid workers (0 = hardware); does not change the result
    bool keep_minima = false;  // also list every local minimum (TransitionSearch::local_minima): memory O(minima)
    // Candidates kept while the grid streams: 0 = automatic (about 4x the selection so far, at least 2^20).
    // When the selection turns out to need more than were kept, a second grid pass finds them; the
    // result is the same either way (tests use a small budget to force that pass).
    int64_t max_candidates = 0;
    // A sharded build: this process computes its shard of the grid only, and the shards' smallest
    // candidates are gathered to rank 0, which selects and refines them. The same selection as
    // one process, whatever the shard count. Not with keep_minima.
    const ShardExchange* exchange = nullptr;
};

struct TransitionSearch {
    int64_t minima = 0;                    // non-trivial local minima (below the threshold, if any)
    std::vector<Transition> local_minima;  // all of them, with options.keep_minima only (else empty)
    std::vector<Transition> selected;      // the best ceil(ratio * minima) of them
    int64_t pairs = 0;                     // grid entries visited
    int grid_passes = 1;                   // 2 when the candidates kept did not cover the selection
    int64_t sent_bytes = 0;                // sharded: candidate bytes this process sent to rank 0
    double seconds = 0;
    GridStats grid;                        // of the first pass
};

// Local minimum: an entry smaller than each of its (up to) 8 neighbours inside the same clip-pair
// grid, in the total order (distance, frame_a, frame_b) — so on a plateau of equal values only
// the entry with the smallest indices counts. Entries on the grid's border compare with the
// neighbours they have. Trivial same-clip pairs (windows starting fewer than min_gap frames
// apart) are never transitions, but they still count as neighbours.
// Selection: threshold first (if > 0), then the ceil(ratio * n) smallest by (distance, clip_a,
// frame_a, clip_b, frame_b). Both lists are sorted by (clip_a, frame_a, clip_b, frame_b).
// Throws InputError on bad clips (check_clips) or options; finding no local minimum below the
// threshold is not an error: the lists are empty.
// How: the grid streams tile by tile (for_each_grid_tile); the workers find each tile's local
// minima (the tile's halo holds the neighbours) and hand them to a bounded candidate store that
// keeps only the smallest ones (memory O(threads x tile^2 + frames x points + selected)); the
// selected ones are then recomputed in double on the workers.
// `also`, if given, sees every grid tile too (with its one-entry halo), e.g. to draw the grid: on
// the calling thread, in for_each_grid_tile's order, exactly as for_each_grid_tile calls `visit`.
// `minima`, if given, gets every local minimum the search counts (not trivial, below the
// threshold), a tile's at a time as the workers find them: one call at a time, from any thread,
// in no fixed order. Both see the first grid pass only (a second pass finds the same minima).
TransitionSearch find_transitions(const std::vector<PointClouds>& clips, const TransitionOptions& options,
                                  const Progress& progress = {}, const TileVisitor& also = {},
                                  const MinimaVisitor& minima = {});

// The local-minimum rule on one tile with a halo of at least 1 (exposed for tests): appends the
// core entries that are local minima and not trivial.
void tile_local_minima(const GridTile& tile, int grid_rows_a, int grid_cols_b, int window, int min_gap,
                       std::vector<Transition>& out);

}  // namespace mograph
