// A picture of the distance grid like the seed's Fig.1: grey distances (dark = similar), local
// minima green, selected transitions red. Large grids are shown at reduced size, each pixel the
// minimum over its block of entries, computed while streaming the tiles (never N x N in memory).
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "mograph/transitions.hpp"

namespace mograph {

struct GridImage {
    int width = 0, height = 0;
    std::vector<uint8_t> rgb;         // height x width x 3, row-major, top row first
    int block = 1;                    // grid entries per pixel along each axis
    // Rows: all clips' windows stacked (clip 0 first); columns likewise. Pixel row y shows grid
    // rows [y * block, (y + 1) * block); its first one is frame row_frame[y] of clip row_clip[y]
    // (a window start), and column x starts at frame col_frame[x] of clip col_clip[x] (a window end).
    std::vector<int> row_clip, row_frame, col_clip, col_frame;
    int window = 0;
    std::vector<int> offset;          // first stacked row/column of each clip, then the total
    double grey_scale = 0;            // distance shown as white (larger ones clip)
    TransitionSearch search;          // the transitions drawn
    int pixel_row(int clip, int frame_a) const;  // -1 when outside
    int pixel_col(int clip, int frame_b) const;
};

// Runs find_transitions(clips, options) and draws it; max_size bounds width and height.
// Throws InputError like find_transitions, and for max_size < 1.
GridImage render_grid_image(const std::vector<PointClouds>& clips, const TransitionOptions& options,
                            int max_size = 1024, const Progress& progress = {});

// PNG bytes of the image (stb_image_write).
std::string encode_png(const GridImage& image);

}  // namespace mograph
