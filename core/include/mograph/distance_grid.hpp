// The windowed Eq.1 distance grid between frames of clips (Kovar 2002 §3.1, seed §2.2, Fig.1),
// computed tile by tile as matrix products so the N x N grid is never held in memory.
//
// Convention (see motion_graph.hpp): D(a, i, b, j) compares clip a's frames [i, i+k-1] with clip
// b's frames [j-k+1, j] as one cloud of k * points points each, after the Eq.1 alignment that maps
// b's window onto a's: D = min over T of sum w |p - T q|^2. Rows are i = 0 .. frames_a - k,
// columns j = k-1 .. frames_b - 1.
//
// How it is fast: every sum in Eq.1 and in the residual splits into per-frame dot products plus
// terms of the frames' centroids. With each frame's points centred on its own ground centroid c_u
// (and heights taken relative to a fixed per-point mean, which cancels in y - y'), for the window
// pairs (u_m, v_m) = (i+m, j-k+1+m), m = 0..k-1:
//   dot   = sum_m G(u_m, v_m) + w (sum_m c_u.c_v - k cA.cB),       G(u,v) = sum_p w (x x' + z z')
//   cross = sum_m H(u_m, v_m) + w (sum_m c_u x c_v - k cA x cB),   H(u,v) = sum_p w (x z' - x' z)
//   D = SA + SB - 2 sum_m Y(u_m, v_m) - 2 sqrt(dot^2 + cross^2),    Y(u,v) = sum_p w y y'
// where cA, cB are the windows' mean centroids and SA, SB their centred squared norms. G, H, Y
// for a tile are float matrix products of per-frame features (5P multiplies per frame pair, one
// pass); the frame-pair centroid products (double), the window sums along the diagonals and the
// residual are elementwise. sqrt(dot^2 + cross^2) is the
// value of the cross term at Eq.1's optimal theta = atan2(cross, dot), so no trig per pair.
// Accuracy: within 1e-4 of the double per-pair reference, relative to max(D, 1 % of the median D)
// (tests: walker, CMU BVH and ASF/AMC). Bits: every grid value is the same on every build and
// target, for any tile size, halo and thread count: the float products are summed by our own
// kernel in one fixed order (each entry a sequential sum over the points, multiply then add, no
// FMA) whatever the vector width -- SSE2, AVX2 and AVX-512 (picked at run time; MOGRAPH_SIMD=
// sse2|avx2|avx512 forces one) and WASM SIMD give the same distances (core/src/grid_kernel.hpp).
// The grid is symmetric bit for bit (D(a, i, b, j) = D(b, j-k+1, a, i+k-1)), so only the tiles
// of its upper half are computed; each lower tile is the transpose of an upper one.
#pragma once
#include <cstdint>
#include <functional>
#include <vector>

#include "mograph/alignment.hpp"
#include "mograph/motion.hpp"
#include "mograph/progress.hpp"

namespace mograph {

// One block of the grid: windows of clip_a starting at frames [i0, i0+rows) against windows of
// clip_b ending at frames [j0, j0+cols). The tile owns the core block [core_i0, core_i0+core_rows)
// x [core_j0, core_j0+core_cols); around it, up to `halo` extra rows and columns (clipped to the
// grid) are included so a visitor can test neighbours without looking at other tiles.
struct GridTile {
    int clip_a = 0, clip_b = 0;
    int i0 = 0, rows = 0, j0 = 0, cols = 0;
    int core_i0 = 0, core_rows = 0, core_j0 = 0, core_cols = 0;
    const float* distance = nullptr;  // rows x cols, row-major
    float at(int i, int j) const { return distance[size_t(i - i0) * size_t(cols) + size_t(j - j0)]; }
    bool contains(int i, int j) const { return i >= i0 && i < i0 + rows && j >= j0 && j < j0 + cols; }
};
using TileVisitor = std::function<void(const GridTile&)>;

// One process's share of the grid in a sharded build (e.g. one MPI rank of `count`): a contiguous
// run of the task list (the upper half's tiles, in order) holding about 1/count of the work,
// measured by tile area (the products' cost), not by rows, because clips differ in length.
// Shards are disjoint and cover the grid, so their minima together are one process's minima.
struct GridShard {
    int index = 0, count = 1;
};

struct GridStats {
    int64_t pairs = 0;        // core window pairs visited
    double gemm_flops = 0;    // floating-point operations done in the GEMMs
    double seconds = 0;       // wall time of for_each_grid_tile (visitor included)
    double gemm_seconds = 0;  // summed over threads
    int threads = 1;
    int tile = 0;             // the tile edge used: the one asked for, grown to fill the GEMM padding
    int gemm_rows = 0;        // rows (= columns) of a full tile's GEMMs
    int64_t tasks = 0;        // tiles computed (the upper half); a lower tile is its transpose
    const char* kernel = "";  // the kernel variant used: "sse2", "avx2", "avx512", "wasm", ...
};

// Visit every tile of the grid of all clips against all clips, calling `visit` on the calling
// thread. Order: tiles of the upper half, i.e. clip pairs a <= b in order, then row tiles, then
// column tiles (from the diagonal tile on when a == b); each is followed by its transposed tile
// of pair (b, a) (which shares the tile bounds, swapped) unless it is a diagonal tile. So every
// tile of the grid comes exactly once. Tiles are computed by `threads` workers (0 = hardware
// concurrency, at most 8; the WASM build without pthreads uses 1; the calling thread is one of
// them); the distances do not depend on the thread count, the tile size or the halo. The tile
// edge is grown so a full tile's product dimension is a multiple of 16. Memory: O(points x frames)
// features plus O(threads x tile^2) per-tile buffers. Validates with check_clips (InputError);
// MOGRAPH_SIMD naming a kernel this CPU does not run is an InputError too.
GridStats for_each_grid_tile(const std::vector<PointClouds>& clips, int window, int tile, const TileVisitor& visit,
                             const Progress& progress = {}, int halo = 0, int threads = 0);

// The same distance for one pair, plainly: gather both windows, align by Eq.1 (double), sum the
// weighted squared residuals. Kept as the reference for tests and to refine chosen transitions.
double window_distance_reference(const PointClouds& a, int i, const PointClouds& b, int j, int window,
                                 PlanarTransform* align_out = nullptr);

}  // namespace mograph
