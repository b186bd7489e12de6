#include "mograph/grid_image.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "mograph/error.hpp"
#include "mograph/point_clouds.hpp"

#define STB_IMAGE_WRITE_IMPLEMENTATION
#define STBI_WRITE_NO_STDIO
#include "stb_image_write.h"

namespace mograph {

namespace {
// First grid row (or column) of each clip when all clips' windows are stacked.
std::vector<int> offsets(const std::vector<PointClouds>& clips, int k) {
    std::vector<int> off{0};
    for (const PointClouds& c : clips) off.push_back(off.back() + (c.frames - k + 1));
    return off;
}
}  // namespace

int GridImage::pixel_row(int clip, int frame_a) const {
    if (clip < 0 || clip + 1 >= int(offset.size())) return -1;
    const int g = offset[clip] + frame_a;
    return frame_a < 0 || g >= offset[clip + 1] ? -1 : g / block;
}

int GridImage::pixel_col(int clip, int frame_b) const {
    if (clip < 0 || clip + 1 >= int(offset.size())) return -1;
    const int g = offset[clip] + frame_b - (window - 1);
    return g < offset[clip] || g >= offset[clip + 1] ? -1 : g / block;
}

GridImage render_grid_image(const std::vector<PointClouds>& clips, const TransitionOptions& o, int max_size,
                            const Progress& progress) {
    if (max_size < 1) throw InputError("grid image: the largest size must be at least 1 pixel");
    check_clips(clips, o.window);
    const int k = o.window;
    const std::vector<int> off = offsets(clips, k);
    const int n = off.back();  // rows = columns = all windows
    GridImage img;
    img.window = k;
    img.offset = off;
    img.block = std::max(1, (n + max_size - 1) / max_size);
    img.width = img.height = (n + img.block - 1) / img.block;
    const int W = img.width;

    // Minimum distance per pixel, gathered tile by tile.
    std::vector<float> pix(size_t(W) * img.height, std::numeric_limits<float>::infinity());
    std::vector<int> col_pixel;
    auto draw = [&](const GridTile& t) {
        col_pixel.resize(t.core_cols);
        for (int c = 0; c < t.core_cols; ++c) col_pixel[c] = (off[t.clip_b] + t.core_j0 + c - (k - 1)) / img.block;
        for (int i = t.core_i0; i < t.core_i0 + t.core_rows; ++i) {
            float* row = pix.data() + size_t((off[t.clip_a] + i) / img.block) * W;
            const float* d = t.distance + size_t(i - t.i0) * t.cols + (t.core_j0 - t.j0);
            for (int c = 0; c < t.core_cols; ++c) row[col_pixel[c]] = std::min(row[col_pixel[c]], d[c]);
        }
    };
    TransitionOptions with_minima = o;  // the picture marks every local minimum
    with_minima.keep_minima = true;
    img.search = find_transitions(clips, with_minima, progress, draw);

    // Grey: sqrt of the distance over a robust maximum (the 98th percentile), dark = similar.
    std::vector<float> values(pix);
    const size_t q = size_t(0.98 * double(values.size() - 1));
    std::nth_element(values.begin(), values.begin() + long(q), values.end());
    img.grey_scale = values[q] > 0 ? values[q] : 1.0;
    img.rgb.resize(size_t(W) * img.height * 3);
    for (size_t p = 0; p < pix.size(); ++p) {
        const double g = std::sqrt(std::min(1.0, double(pix[p]) / img.grey_scale));
        const uint8_t v = uint8_t(std::lround(255.0 * g));
        img.rgb[3 * p] = img.rgb[3 * p + 1] = img.rgb[3 * p + 2] = v;
    }
    auto paint = [&](const Transition& t, uint8_t r, uint8_t g, uint8_t b) {
        const int y = img.pixel_row(t.clip_a, t.frame_a), x = img.pixel_col(t.clip_b, t.frame_b);
        uint8_t* px = img.rgb.data() + (size_t(y) * W + x) * 3;
        px[0] = r;
        px[1] = g;
        px[2] = b;
    };
    for (const Transition& t : img.search.local_minima) paint(t, 0, 200, 0);
    for (const Transition& t : img.search.selected) paint(t, 230, 0, 0);

    // Mapping from pixels back to frames.
    auto clip_of = [&](int g) { return int(std::upper_bound(off.begin(), off.end(), g) - off.begin()) - 1; };
    for (int y = 0; y < img.height; ++y) {
        const int g = y * img.block, c = clip_of(g);
        img.row_clip.push_back(c);
        img.row_frame.push_back(g - off[c]);
        img.col_clip.push_back(c);
        img.col_frame.push_back(g - off[c] + k - 1);
    }
    return img;
}

std::string encode_png(const GridImage& image) {
    if (image.width <= 0 || image.height <= 0 || image.rgb.size() != size_t(image.width) * image.height * 3)
        throw InputError("grid image: the image is empty or its pixel buffer has the wrong size");
    std::string out;
    auto append = [](void* ctx, void* data, int size) {
        static_cast<std::string*>(ctx)->append(static_cast<const char*>(data), size_t(size));
    };
    if (!stbi_write_png_to_func(append, &out, image.width, image.height, 3, image.rgb.data(), image.width * 3))
        throw InputError("grid image: PNG encoding failed");
    return out;
}

}  // namespace mograph
