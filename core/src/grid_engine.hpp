// The grid's task loop (internal to core), shared by for_each_grid_tile and find_transitions.
//
// A task is one tile of the upper half of the grid: clip pairs a <= b, row tile r, column tile c
// (c >= r when a == b), in that order; its id is its index in that order. Because the grid is
// symmetric bit for bit (D(a, i, b, j) = D(b, j - k + 1, a, i + k - 1), see grid_kernel.hpp), a
// task also stands for the transposed tile of (b, a) unless it lies on the diagonal (a == b,
// r == c). Tasks are independent units of work: any subset, in any order, on any thread or
// process, gives the same bits.
#pragma once
#include <functional>
#include <vector>

#include "mograph/distance_grid.hpp"

namespace mograph::detail {

// Called on the worker that computed the tile (worker in [0, threads)), concurrently with other
// workers, tasks in no fixed order. `mirror`: the task also stands for the transposed tile.
using WorkerVisit = std::function<void(const GridTile& tile, bool mirror, int worker)>;

// Runs every task on `threads` workers (0 = hardware concurrency, at most 8; the calling thread
// is worker 0). `work` (may be empty) sees each task's tile on its worker; `ordered` (may be
// empty) then sees every tile of the grid, the task's tile followed by its transposed tile, on
// the calling thread in task order. Progress is reported from the calling thread.
// With a shard, only its tasks run (GridShard); `ordered` then sees only their tiles.
GridStats run_grid(const std::vector<PointClouds>& clips, int window, int tile, int halo, int threads,
                   const WorkerVisit& work, const TileVisitor& ordered, const Progress& progress,
                   const GridShard& shard = {});

// The loop itself: compute(q, worker) for every task q in [0, T) on `workers` threads (the
// calling thread is worker 0); then, if `visit` is given, visit(q) on the calling thread in
// order of q. At most `slots` tasks are computed ahead of the next visit (compute(q) may write
// into slot q % slots). Progress ("grid", fraction of tasks done) from the calling thread. The
// first exception of any worker or visit stops the loop and is rethrown.
void run_tasks(size_t T, int workers, size_t slots, const std::function<void(size_t q, int worker)>& compute,
               const std::function<void(size_t q)>& visit, const Progress& progress);

// The number of workers run_grid uses for `threads` (the same clamp).
int grid_workers(int threads);

// Runs f(worker) for worker = 0 .. workers-1 on that many threads (the calling thread is worker
// 0) and rethrows the first exception. workers <= 1, or a build without threads: f(0) inline.
void run_workers(int workers, const std::function<void(int worker)>& f);

}  // namespace mograph::detail
