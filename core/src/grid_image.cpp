#include "mograph/grid_image.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <limits>

#include "mograph/error.hpp"
#include "mograph/point_clouds.hpp"

#define STB_IMAGE_WRITE_IMPLEMENTATION
#define STBI_WRITE_NO_STDIO
#include "stb_image_write.h"

namespace mograph {

namespace {
std::atomic<uint64_t> g_grid_passes{0};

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

GridPainter::GridPainter(int max_size) : max_size_(max_size) {
    if (max_size < 1) throw InputError("grid image: the largest size must be at least 1 pixel");
}

void GridPainter::begin(const std::vector<PointClouds>& clips, const TransitionOptions& o) {
    check_clips(clips, o.window);
    img_ = GridImage{};
    img_.window = o.window;
    img_.offset = offsets(clips, o.window);
    const int n = img_.offset.back();  // rows = columns = all windows
    img_.block = std::max(1, (n + max_size_ - 1) / max_size_);
    img_.width = img_.height = (n + img_.block - 1) / img_.block;
    const size_t pixels = size_t(img_.width) * size_t(img_.height);
    img_.distance.assign(pixels, std::numeric_limits<float>::infinity());
    img_.mark.assign(pixels, GridMark::None);
}

// The minimum per pixel.
void GridPainter::visit(const GridTile& t) {
    const std::vector<int>& off = img_.offset;
    const int k = img_.window, W = img_.width;
    col_pixel_.resize(size_t(t.core_cols));
    for (int c = 0; c < t.core_cols; ++c) col_pixel_[c] = (off[t.clip_b] + t.core_j0 + c - (k - 1)) / img_.block;
    for (int i = t.core_i0; i < t.core_i0 + t.core_rows; ++i) {
        float* row = img_.distance.data() + size_t((off[t.clip_a] + i) / img_.block) * W;
        const float* d = t.distance + size_t(i - t.i0) * t.cols + (t.core_j0 - t.j0);
        for (int c = 0; c < t.core_cols; ++c) row[col_pixel_[c]] = std::min(row[col_pixel_[c]], d[c]);
    }
}

// The search's own local minima (find_transitions' workers found them; their positions are the
// picture's stacked ones), so the picture never recomputes them.
void GridPainter::minima(const std::vector<GridMinimum>& found) {
    for (const GridMinimum& m : found) {
        GridMark& at = img_.mark[size_t(m.row / uint32_t(img_.block)) * size_t(img_.width) + m.col / uint32_t(img_.block)];
        at = std::max(at, GridMark::LocalMinimum);
    }
    img_.local_minima += int(found.size());
}

void GridPainter::pool(const ShardExchange& x) {
    const size_t pixels = img_.distance.size();
    const size_t size = sizeof(int64_t) + pixels * (sizeof(float) + sizeof(GridMark));
    std::vector<char> mine(size);
    const int64_t minima = img_.local_minima;
    std::memcpy(mine.data(), &minima, sizeof minima);
    std::memcpy(mine.data() + sizeof minima, img_.distance.data(), pixels * sizeof(float));
    std::memcpy(mine.data() + sizeof minima + pixels * sizeof(float), img_.mark.data(), pixels * sizeof(GridMark));
    const std::vector<char> all = x.gather(mine);
    if (x.shard.index != 0) return;
    if (all.size() % size != 0) throw std::runtime_error("grid image: the shards' pictures differ in size");
    img_.local_minima = 0;
    std::vector<float> d(pixels);
    std::vector<GridMark> m(pixels);
    for (size_t at = 0; at < all.size(); at += size) {
        int64_t n = 0;
        std::memcpy(&n, all.data() + at, sizeof n);
        std::memcpy(d.data(), all.data() + at + sizeof n, pixels * sizeof(float));
        std::memcpy(m.data(), all.data() + at + sizeof n + pixels * sizeof(float), pixels * sizeof(GridMark));
        img_.local_minima += int(n);
        for (size_t p = 0; p < pixels; ++p) {
            img_.distance[p] = at == 0 ? d[p] : std::min(img_.distance[p], d[p]);
            img_.mark[p] = at == 0 ? m[p] : std::max(img_.mark[p], m[p]);
        }
    }
}

void GridPainter::finish(const std::vector<Transition>& selected) {
    for (const Transition& t : selected) mark(t, GridMark::Selected);
    img_.selected = int(selected.size());
    colour();
    map_pixels();
}

void GridPainter::mark(const Transition& t, GridMark m) {
    const int y = img_.pixel_row(t.clip_a, t.frame_a), x = img_.pixel_col(t.clip_b, t.frame_b);
    if (y < 0 || x < 0) return;
    GridMark& at = img_.mark[size_t(y) * size_t(img_.width) + size_t(x)];
    at = std::max(at, m);
}

// Grey: sqrt of the distance over a robust maximum (the 98th percentile), dark = similar; the
// marks over it (a selected transition wins over a plain local minimum in the same pixel).
void GridPainter::colour() {
    std::vector<float> values(img_.distance);
    const size_t q = size_t(0.98 * double(values.size() - 1));
    std::nth_element(values.begin(), values.begin() + long(q), values.end());
    img_.grey_scale = values[q] > 0 ? values[q] : 1.0;
    img_.rgb.resize(img_.distance.size() * 3);
    for (size_t p = 0; p < img_.distance.size(); ++p) {
        uint8_t* px = img_.rgb.data() + 3 * p;
        if (img_.mark[p] == GridMark::Selected) {
            px[0] = 230, px[1] = 0, px[2] = 0;
        } else if (img_.mark[p] == GridMark::LocalMinimum) {
            px[0] = 0, px[1] = 200, px[2] = 0;
        } else {
            // rounded half up, as lround does for these (>= 0) but inline: in the browser
            // lround is a call into libc per pixel (0.7 ms of the walker's first build)
            const double g = std::sqrt(std::min(1.0, double(img_.distance[p]) / img_.grey_scale));
            px[0] = px[1] = px[2] = uint8_t(int(255.0 * g + 0.5));
        }
    }
}

// Mapping from pixels back to frames.
void GridPainter::map_pixels() {
    const std::vector<int>& off = img_.offset;
    auto clip_of = [&](int g) { return int(std::upper_bound(off.begin(), off.end(), g) - off.begin()) - 1; };
    for (int y = 0; y < img_.height; ++y) {
        const int g = y * img_.block, c = clip_of(g);
        img_.row_clip.push_back(c);
        img_.row_frame.push_back(g - off[c]);
        img_.col_clip.push_back(c);
        img_.col_frame.push_back(g - off[c] + img_.window - 1);
    }
}

TransitionSearch grid_pass(const std::vector<PointClouds>& clips, const TransitionOptions& o,
                           const Progress& progress, GridPainter* painter) {
    ++g_grid_passes;
    if (painter) painter->begin(clips, o);
    TileVisitor draw;
    MinimaVisitor mark;
    if (painter) {
        draw = [painter](const GridTile& t) { painter->visit(t); };
        mark = [painter](const std::vector<GridMinimum>& found) { painter->minima(found); };
    }
    TransitionSearch search = find_transitions(clips, o, progress, draw, mark);
    if (painter && o.exchange) painter->pool(*o.exchange);
    if (painter) painter->finish(search.selected);
    return search;
}

uint64_t grid_passes() { return g_grid_passes.load(); }

GridImage render_grid_image(const std::vector<PointClouds>& clips, const TransitionOptions& o, int max_size,
                            const Progress& progress) {
    GridPainter painter(max_size);
    grid_pass(clips, o, progress, &painter);
    return painter.take();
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
