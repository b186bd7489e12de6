// A picture of the distance grid like the seed's Fig.1: grey distances (dark = similar), local
// minima green, selected transitions red. Large grids are shown at reduced size, each pixel the
// minimum over its block of entries. The picture is painted from the tiles of the grid pass that
// finds the transitions (GridPainter as find_transitions' tile visitor), so drawing it never
// computes the grid a second time and never holds N x N entries in memory.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "mograph/progress.hpp"
#include "mograph/transitions.hpp"

namespace mograph {

enum class GridMark : uint8_t { None = 0, LocalMinimum = 1, Selected = 2 };

struct GridImage {
    int width = 0, height = 0;
    std::vector<uint8_t> rgb;         // height x width x 3, row-major, top row first
    std::vector<float> distance;      // height x width: the minimum grid entry of each pixel's block
    std::vector<GridMark> mark;       // height x width: the strongest mark in the block
    int block = 1;                    // grid entries per pixel along each axis
    // Rows: all clips' windows stacked (clip 0 first); columns likewise. Pixel row y shows grid
    // rows [y * block, (y + 1) * block); its first one is frame row_frame[y] of clip row_clip[y]
    // (a window start), and column x starts at frame col_frame[x] of clip col_clip[x] (a window end).
    std::vector<int> row_clip, row_frame, col_clip, col_frame;
    int window = 0;
    std::vector<int> offset;          // first stacked row/column of each clip, then the total
    double grey_scale = 0;            // distance shown as white (larger ones clip)
    int local_minima = 0;             // local minima drawn (below the threshold, if any)
    int selected = 0;                 // selected transitions drawn
    int pixel_row(int clip, int frame_a) const;  // -1 when outside
    int pixel_col(int clip, int frame_b) const;
};

// The sink of one grid pass: visit() sees every tile (with its one-entry halo) and keeps the
// minimum per pixel, minima() marks the local minima the search found (find_transitions'
// `minima`: from its workers, one call at a time, while visit() runs on the calling thread; the
// two write different arrays); finish() adds the selected transitions and turns it all into
// colours.
class GridPainter {
public:
    explicit GridPainter(int max_size = 1024);  // bounds width and height; InputError when < 1
    // Sizes the picture for these clips and options; called before the pass.
    void begin(const std::vector<PointClouds>& clips, const TransitionOptions& options);
    void visit(const GridTile& tile);
    void minima(const std::vector<GridMinimum>& found);
    // A sharded build (collective: every process calls it): each process painted its shard's
    // tiles; rank 0 ends with the picture of the whole grid (minimum per pixel, strongest mark,
    // summed minima), the others keep their part.
    void pool(const ShardExchange& exchange);
    void finish(const std::vector<Transition>& selected);
    const GridImage& image() const { return img_; }
    GridImage take() { return std::move(img_); }

private:
    void mark(const Transition& t, GridMark m);
    void colour();
    void map_pixels();

    int max_size_;
    GridImage img_;
    std::vector<int> col_pixel_;
};

// The one pass over the grid of a build: find_transitions(clips, options), with `painter` (if
// any) drawing the tiles as they stream by (sharded: each process its own, pooled to rank 0). Every such pass is counted in grid_passes().
TransitionSearch grid_pass(const std::vector<PointClouds>& clips, const TransitionOptions& options,
                           const Progress& progress = {}, GridPainter* painter = nullptr);

// Grid passes made in this process (the server's /api/health and the page's appStatus show it:
// one per graph build).
uint64_t grid_passes();

// A grid pass that only draws (the CLI's `graph grid-image`): max_size bounds width and height.
// Throws InputError like find_transitions, and for max_size < 1.
GridImage render_grid_image(const std::vector<PointClouds>& clips, const TransitionOptions& options,
                            int max_size = 1024, const Progress& progress = {});

// PNG bytes of the image (stb_image_write).
std::string encode_png(const GridImage& image);

}  // namespace mograph
