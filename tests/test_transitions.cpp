// Transition search: the local-minimum rule, selection by ratio and threshold, trivial pairs,
// tile independence, a rigidly moved copy, bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <tuple>

#include "mograph/detmath.hpp"
#include "mograph/error.hpp"
#include "mograph/point_clouds.hpp"
#include "mograph/synthetic.hpp"
#include "mograph/transitions.hpp"
#include "clouds.hpp"

using namespace mograph;

namespace {

using Key = std::tuple<int, int, int, int>;
Key key(const Transition& t) { return {t.clip_a, t.frame_a, t.clip_b, t.frame_b}; }

std::set<std::pair<int, int>> cells(const std::vector<Transition>& v) {
    std::set<std::pair<int, int>> s;
    for (const auto& t : v) s.insert({t.frame_a, t.frame_b});
    return s;
}

// A hand-made grid as one tile (window 1, so columns are frames 0..cols-1):
//        j: 0  1  2  3  4  5
const std::vector<float> kGrid = {5, 4, 5, 6, 7, 8,   // i = 0
                                  6, 5, 6, 7, 1, 8,   // i = 1
                                  7, 6, 7, 8, 7, 9,   // i = 2
                                  3, 7, 8, 8, 8, 9,   // i = 3
                                  4, 7, 2, 2, 9, 0};  // i = 4
// Local minima by eye: 4 at (0,1), 1 at (1,4), 3 at (3,0), 0 at (4,5) (border entries count), and
// of the plateau 2, 2 at (4,2)-(4,3) only the first, (4,2).

GridTile tile_of(const std::vector<float>& g, int rows, int cols, int clip_a, int clip_b, int r0, int r1) {
    // rows [r0, r1) are the core; the stored block has a one-row halo (clipped to the grid)
    GridTile t;
    t.clip_a = clip_a;
    t.clip_b = clip_b;
    t.i0 = std::max(0, r0 - 1);
    t.rows = std::min(rows, r1 + 1) - t.i0;
    t.j0 = 0;
    t.cols = cols;
    t.core_i0 = r0;
    t.core_rows = r1 - r0;
    t.core_j0 = 0;
    t.core_cols = cols;
    t.distance = g.data() + size_t(t.i0) * cols;
    return t;
}

const PointClouds& walker_points() {
    static const PointClouds pc = motion_points(make_walker());
    return pc;
}

using test::moved_copy;

}  // namespace

TEST(LocalMinima, HandMadeGrid) {
    std::vector<Transition> found;
    tile_local_minima(tile_of(kGrid, 5, 6, 0, 1, 0, 5), 5, 6, 1, 1, found);
    const std::set<std::pair<int, int>> expected{{0, 1}, {1, 4}, {3, 0}, {4, 2}, {4, 5}};
    EXPECT_EQ(cells(found), expected);
    for (const auto& t : found) EXPECT_EQ(t.distance, kGrid[size_t(t.frame_a) * 6 + t.frame_b]);

    // The same grid split into tiles of 2 rows with a halo: the same minima, across the borders.
    std::vector<Transition> split;
    for (int r0 = 0; r0 < 5; r0 += 2) tile_local_minima(tile_of(kGrid, 5, 6, 0, 1, r0, std::min(5, r0 + 2)), 5, 6, 1, 1, split);
    EXPECT_EQ(cells(split), expected);

    // Same clip with min_gap 2: pairs with |i - j| < 2 are trivial and dropped, but they still
    // count as neighbours (so (0,2), next to the dropped (0,1), does not become a minimum).
    std::vector<Transition> same;
    tile_local_minima(tile_of(kGrid, 5, 6, 0, 0, 0, 5), 5, 6, 1, 2, same);
    const std::set<std::pair<int, int>> expected_same{{1, 4}, {3, 0}, {4, 2}};
    EXPECT_EQ(cells(same), expected_same);
}

TEST(Transitions, LocalMinimaMatchBruteForce) {
    // Tiles of 50 with a halo against the rule applied to the whole grid at once.
    WalkerOptions o;
    o.seconds = 8;
    o.seed = 2;
    const std::vector<PointClouds> clips{walker_points(), motion_points(make_walker(o))};
    const int k = 10;
    std::map<std::pair<int, int>, std::vector<float>> full;
    for_each_grid_tile(clips, k, 1 << 20, [&](const GridTile& t) {
        auto& g = full[{t.clip_a, t.clip_b}];
        g.assign(t.distance, t.distance + size_t(t.rows) * t.cols);
    });
    std::set<Key> brute;
    for (const auto& [ab, g] : full) {
        const int rows = clips[ab.first].frames - k + 1, cols = clips[ab.second].frames - k + 1;
        auto at = [&](int i, int c) { return g[size_t(i) * cols + c]; };
        for (int i = 0; i < rows; ++i)
            for (int c = 0; c < cols; ++c) {
                const int j = c + k - 1;
                if (ab.first == ab.second && std::abs(i - c) < k) continue;
                bool m = true;
                for (int di = -1; di <= 1; ++di)
                    for (int dc = -1; dc <= 1; ++dc) {
                        const int ii = i + di, cc = c + dc;
                        if ((di == 0 && dc == 0) || ii < 0 || ii >= rows || cc < 0 || cc >= cols) continue;
                        const float n = at(ii, cc), v = at(i, c);
                        if (n < v || (n == v && std::make_pair(ii, cc) < std::make_pair(i, c))) m = false;
                    }
                if (m) brute.insert({ab.first, i, ab.second, j});
            }
    }
    TransitionOptions opt;
    opt.keep_minima = true;
    opt.window = k;
    opt.ratio = 1.0;
    opt.tile = 50;
    const TransitionSearch s = find_transitions(clips, opt);
    std::set<Key> got;
    for (const auto& t : s.local_minima) got.insert(key(t));
    EXPECT_EQ(got, brute);
    EXPECT_GT(got.size(), 50u);
    EXPECT_EQ(s.selected.size(), s.local_minima.size());  // ratio 1 keeps all
    std::printf("  %zu local minima in %lld pairs\n", got.size(), (long long)s.pairs);
}

TEST(Transitions, RatioSelectsTheBestFraction) {
    TransitionOptions opt;
    opt.keep_minima = true;
    const TransitionSearch all = [&] { TransitionOptions o = opt; o.ratio = 1.0; return find_transitions({walker_points()}, o); }();
    const size_t n = all.local_minima.size();
    ASSERT_GT(n, 20u);
    std::map<Key, double> grid_value;
    for (const auto& t : all.local_minima) grid_value[key(t)] = t.distance;
    for (double r : {0.2, 0.25, 0.5}) {
        opt.ratio = r;
        const TransitionSearch s = find_transitions({walker_points()}, opt);
        EXPECT_EQ(size_t(s.minima), n);
        EXPECT_EQ(s.local_minima.size(), n);
        EXPECT_EQ(s.selected.size(), size_t(std::ceil(r * double(n) - 1e-9))) << r;
        // every selected one is at least as good as every one left out
        std::set<Key> chosen;
        double worst_chosen = 0;
        for (const auto& t : s.selected) {
            chosen.insert(key(t));
            worst_chosen = std::max(worst_chosen, grid_value.at(key(t)));
            // the recomputed double distance agrees with the grid's value
            EXPECT_NEAR(t.distance, grid_value.at(key(t)), 1e-4 * std::max(1.0, t.distance));
        }
        for (const auto& t : all.local_minima) {
            if (chosen.count(key(t)) == 0) {
                EXPECT_GE(t.distance, worst_chosen);
            }
        }
        // sorted by indices, no trivial pair
        EXPECT_TRUE(std::is_sorted(s.selected.begin(), s.selected.end(),
                                   [](const Transition& a, const Transition& b) { return key(a) < key(b); }));
        for (const auto& t : s.selected) EXPECT_GE(std::abs(t.frame_a - (t.frame_b - opt.window + 1)), opt.window);
    }
    // Hand count: 10 minima -> 2, 3, 5 (ceil), e.g. r = 0.25 of 10 = 2.5 -> 3.
    EXPECT_EQ(size_t(std::ceil(0.25 * 10 - 1e-9)), 3u);
}

TEST(Transitions, ThresholdAndEmptyResult) {
    TransitionOptions opt;
    opt.keep_minima = true;
    opt.ratio = 1.0;
    const TransitionSearch all = find_transitions({walker_points()}, opt);
    std::vector<double> d;
    for (const auto& t : all.local_minima) d.push_back(t.distance);
    std::sort(d.begin(), d.end());
    opt.threshold = d[d.size() / 3];
    const TransitionSearch some = find_transitions({walker_points()}, opt);
    const size_t below = size_t(std::lower_bound(d.begin(), d.end(), opt.threshold) - d.begin());
    EXPECT_EQ(some.local_minima.size(), below);  // strictly below the threshold
    EXPECT_GT(below, d.size() / 4);
    for (const auto& t : some.local_minima) EXPECT_LT(t.distance, opt.threshold);
    opt.threshold = 1e-12;  // nothing is that close: empty, not an error
    const TransitionSearch none = find_transitions({walker_points()}, opt);
    EXPECT_TRUE(none.local_minima.empty());
    EXPECT_EQ(none.minima, 0);
    EXPECT_TRUE(none.selected.empty());
    EXPECT_GT(none.pairs, 0);
}

TEST(Transitions, RigidlyMovedCopyGivesTheDiagonal) {
    WalkerOptions o;
    o.seconds = 6;
    const PointClouds a = motion_points(make_walker(o));
    const PlanarTransform move{2.2, 5.0, -3.0};
    const PointClouds b = moved_copy(a, move);
    TransitionOptions opt;
    opt.ratio = 0.25;
    const TransitionSearch s = find_transitions({a, b}, opt);
    const int k = opt.window;
    int diagonal = 0;
    for (const auto& t : s.selected) {
        if (t.distance > 1e-4) continue;
        // every near-zero transition joins a frame to its own copy
        EXPECT_NE(t.clip_a, t.clip_b);
        EXPECT_EQ(t.frame_b, t.frame_a + k - 1) << t.frame_a << " -> " << t.frame_b;
        ++diagonal;
        // and its alignment undoes the move: b's window onto a's is move^-1
        // (clip 1 onto clip 0 is move^-1; clip 0 onto clip 1 is the move itself)
        const PlanarTransform expect = t.clip_b == 1 ? move.inverse() : move;
        EXPECT_NEAR(std::remainder(t.align.theta - expect.theta, 2 * det::kPi), 0.0, 1e-4);
        EXPECT_NEAR(t.align.x0, expect.x0, 1e-3);
        EXPECT_NEAR(t.align.z0, expect.z0, 1e-3);
    }
    EXPECT_GE(diagonal, 10);
}

TEST(Transitions, TileSizeAndThreadsDoNotChangeTheResult) {
    WalkerOptions o;
    o.seconds = 9;
    o.seed = 4;
    const std::vector<PointClouds> clips{walker_points(), motion_points(make_walker(o))};
    TransitionOptions opt;
    opt.keep_minima = true;
    opt.tile = 256;
    opt.threads = 1;
    const TransitionSearch big = find_transitions(clips, opt);
    opt.tile = 7;
    opt.threads = 2;
    const TransitionSearch small = find_transitions(clips, opt);
    ASSERT_EQ(big.local_minima.size(), small.local_minima.size());
    ASSERT_EQ(big.selected.size(), small.selected.size());
    for (size_t n = 0; n < big.local_minima.size(); ++n) {
        EXPECT_EQ(key(big.local_minima[n]), key(small.local_minima[n]));
        EXPECT_EQ(big.local_minima[n].distance, small.local_minima[n].distance);
    }
    for (size_t n = 0; n < big.selected.size(); ++n) {
        EXPECT_EQ(key(big.selected[n]), key(small.selected[n]));
        EXPECT_EQ(big.selected[n].distance, small.selected[n].distance);
        EXPECT_EQ(big.selected[n].align.theta, small.selected[n].align.theta);
    }
    EXPECT_EQ(big.pairs, small.pairs);
}

TEST(Transitions, BoundedCandidatesGiveTheSameSelection) {
    // The candidate store keeps only the smallest candidates; with a tiny budget it must prune
    // (one pass) or run a second grid pass, and the selection must not change either way.
    WalkerOptions o;
    o.seconds = 12;
    o.seed = 6;
    const std::vector<PointClouds> clips{walker_points(), motion_points(make_walker(o))};
    TransitionOptions opt;
    opt.ratio = 0.25;
    const TransitionSearch plain = find_transitions(clips, opt);
    ASSERT_GT(plain.selected.size(), 100u);
    EXPECT_EQ(plain.grid_passes, 1);
    const int64_t need = int64_t(plain.selected.size());
    for (int64_t budget : {4 * need, need + need / 2, need / 3, int64_t(2)}) {
        opt.max_candidates = budget;
        const TransitionSearch s = find_transitions(clips, opt);
        EXPECT_EQ(s.minima, plain.minima);
        // pruning keeps budget / 2 (plus later candidates below the cut, which depend on the order
        // tiles finish): enough when budget / 2 covers the selection, never when budget does not
        if (budget / 2 >= need) EXPECT_EQ(s.grid_passes, 1) << budget;
        if (budget < need) EXPECT_EQ(s.grid_passes, 2) << budget;
        ASSERT_EQ(s.selected.size(), plain.selected.size()) << budget;
        for (size_t n = 0; n < s.selected.size(); ++n) {
            EXPECT_EQ(key(s.selected[n]), key(plain.selected[n])) << budget;
            EXPECT_EQ(s.selected[n].distance, plain.selected[n].distance);
        }
    }
}

TEST(Transitions, SelectedAreTheBestByTheDocumentedOrder) {
    // Independent of the store: every local minimum (keep_minima), sorted by (distance, clip_a,
    // frame_a, clip_b, frame_b) with the grid's float values; the first ceil(r n) are the selection.
    WalkerOptions o;
    o.seconds = 8;
    o.seed = 1;
    const std::vector<PointClouds> clips{walker_points(), motion_points(make_walker(o))};
    TransitionOptions opt;
    opt.keep_minima = true;
    opt.ratio = 0.3;
    const TransitionSearch s = find_transitions(clips, opt);
    std::vector<Transition> all = s.local_minima;
    std::sort(all.begin(), all.end(), [](const Transition& a, const Transition& b) {
        return std::make_tuple(a.distance, a.clip_a, a.frame_a, a.clip_b, a.frame_b) <
               std::make_tuple(b.distance, b.clip_a, b.frame_a, b.clip_b, b.frame_b);
    });
    all.resize(size_t(std::ceil(0.3 * double(all.size()) - 1e-9)));
    std::set<Key> expect, got;
    for (const auto& t : all) expect.insert(key(t));
    for (const auto& t : s.selected) {
        got.insert(key(t));
        EXPECT_EQ(t.distance, window_distance_reference(clips[t.clip_a], t.frame_a, clips[t.clip_b], t.frame_b, 10));
    }
    EXPECT_EQ(got, expect);
}

TEST(Transitions, BadInput) {
    const PointClouds& w = walker_points();
    auto expect_error = [](const std::vector<PointClouds>& clips, const TransitionOptions& o, const std::string& part) {
        try {
            find_transitions(clips, o);
            ADD_FAILURE() << "no error for " << part;
        } catch (const InputError& e) {
            EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
        }
    };
    TransitionOptions o;
    expect_error({}, o, "no clips");
    expect_error({w, PointClouds{}}, o, "clip 1 is empty");
    PointClouds one = w;
    one.frames = 1;
    one.xyz.resize(size_t(one.points) * 3);
    expect_error({one}, o, "only one frame");
    TransitionOptions lw = o;
    lw.window = w.frames + 5;
    expect_error({w}, lw, "longer than clip 0");
    TransitionOptions zw = o;
    zw.window = 0;
    expect_error({w}, zw, "at least 1 frame");
    for (double r : {0.0, -0.5, 1.5, std::nan("")}) {
        TransitionOptions br = o;
        br.ratio = r;
        expect_error({w}, br, "ratio must be in (0, 1]");
    }
    TransitionOptions bt = o;
    bt.threshold = -1;
    expect_error({w}, bt, "threshold");
    PointClouds nan = w;
    nan.xyz[size_t(17) * nan.points * 3 + 2] = std::nanf("");
    expect_error({nan}, o, "frame 17 of clip 0 has a non-finite coordinate");
}

// ---- grid image (Fig.1) ----------------------------------------------------------------------
#define STB_IMAGE_IMPLEMENTATION
#include "stb/stb_image.h"

#include "mograph/grid_image.hpp"

TEST(GridImage, ColoursAndMapping) {
    WalkerOptions o;
    o.seconds = 8;
    const std::vector<PointClouds> clips{motion_points(make_walker(o))};
    TransitionOptions opt;
    const GridImage img = render_grid_image(clips, opt);
    // The painter marks minima from the tiles it sees: they must be find_transitions' own.
    TransitionOptions listed = opt;
    listed.keep_minima = true;
    const TransitionSearch search = find_transitions(clips, listed);
    EXPECT_EQ(img.local_minima, int(search.local_minima.size()));
    EXPECT_EQ(img.selected, int(search.selected.size()));
    const int n = clips[0].frames - opt.window + 1;
    EXPECT_EQ(img.width, n);  // small grid: one pixel per entry
    EXPECT_EQ(img.height, n);
    EXPECT_EQ(img.block, 1);
    auto px = [&](int y, int x) { return img.rgb.data() + (size_t(y) * img.width + x) * 3; };
    ASSERT_FALSE(search.selected.empty());
    std::set<Key> selected;
    for (const auto& t : search.selected) {
        selected.insert(key(t));
        const uint8_t* p = px(img.pixel_row(0, t.frame_a), img.pixel_col(0, t.frame_b));
        EXPECT_EQ(p[0], 230);
        EXPECT_EQ(p[1], 0);
    }
    int green = 0;
    for (const auto& t : search.local_minima) {
        if (selected.count(key(t))) continue;
        const uint8_t* p = px(img.pixel_row(0, t.frame_a), img.pixel_col(0, t.frame_b));
        EXPECT_EQ(p[0], 0);
        EXPECT_EQ(p[1], 200);
        ++green;
    }
    EXPECT_GT(green, 0);
    // and no other pixel is marked (the marks come from the search's workers, not the tiles)
    int green_pixels = 0, red_pixels = 0;
    for (int y = 0; y < img.height; ++y)
        for (int x = 0; x < img.width; ++x) {
            const uint8_t* p = px(y, x);
            green_pixels += p[0] == 0 && p[1] == 200 && p[2] == 0;
            red_pixels += p[0] == 230 && p[1] == 0 && p[2] == 0;
        }
    EXPECT_EQ(green_pixels, green);
    EXPECT_EQ(red_pixels, int(selected.size()));
    // the trivial diagonal (a window against itself: frame_b = frame_a + k - 1) is black
    const uint8_t* d = px(100, 100);
    EXPECT_EQ(d[0], 0);
    EXPECT_EQ(d[0], d[1]);
    // an entry far from the diagonal, half a gait cycle off, is light grey
    const uint8_t* f = px(100, 115);
    EXPECT_GT(f[0], 100);
    EXPECT_EQ(f[0], f[2]);
    // mapping back
    EXPECT_EQ(img.row_frame[37], 37);
    EXPECT_EQ(img.col_frame[37], 37 + opt.window - 1);
    EXPECT_EQ(img.pixel_row(0, n), -1);
    EXPECT_EQ(img.pixel_col(0, opt.window - 2), -1);

    // PNG: decodes to the same pixels
    const std::string png = encode_png(img);
    int w = 0, h = 0, ch = 0;
    unsigned char* dec = stbi_load_from_memory(reinterpret_cast<const unsigned char*>(png.data()), int(png.size()), &w, &h, &ch, 3);
    ASSERT_NE(dec, nullptr);
    EXPECT_EQ(w, img.width);
    EXPECT_EQ(h, img.height);
    EXPECT_TRUE(std::equal(img.rgb.begin(), img.rgb.end(), dec));
    stbi_image_free(dec);
}

TEST(GridImage, LargeGridShowsBlockMinima) {
    WalkerOptions o;
    o.seconds = 10;
    const std::vector<PointClouds> clips{motion_points(make_walker(o)), motion_points(make_walker(o))};
    TransitionOptions opt;
    const int max_size = 100;
    const GridImage img = render_grid_image(clips, opt, max_size);
    const int n = 2 * (clips[0].frames - opt.window + 1);  // 584 stacked windows
    EXPECT_EQ(img.block, (n + max_size - 1) / max_size);
    EXPECT_LE(img.width, max_size);
    EXPECT_EQ(img.width, (n + img.block - 1) / img.block);
    // the second clip starts at the right pixel row
    EXPECT_EQ(img.row_clip.back(), 1);
    EXPECT_EQ(img.pixel_row(1, 0), (n / 2) / img.block);
    // a grey pixel equals the minimum over its block of the full grid, through the same grey map
    std::vector<float> full;
    int cols = 0;
    for_each_grid_tile(clips, opt.window, 1 << 20, [&](const GridTile& t) {
        if (t.clip_a == 0 && t.clip_b == 1) {
            full.assign(t.distance, t.distance + size_t(t.rows) * t.cols);
            cols = t.cols;
        }
    });
    int checked = 0;
    for (int y = 0; y < img.pixel_row(1, 0); ++y)
        for (int x = img.pixel_col(1, opt.window - 1) + 1; x < img.width - 1; x += 7) {
            float m = std::numeric_limits<float>::infinity();
            for (int i = y * img.block; i < (y + 1) * img.block; ++i)
                for (int g = x * img.block; g < (x + 1) * img.block; ++g) m = std::min(m, full[size_t(i) * cols + (g - n / 2)]);
            const uint8_t* p = img.rgb.data() + (size_t(y) * img.width + x) * 3;
            if (p[0] != p[1]) continue;  // a minimum's marker
            EXPECT_EQ(int(p[0]), int(std::lround(255.0 * std::sqrt(std::min(1.0, double(m) / img.grey_scale)))));
            ++checked;
        }
    EXPECT_GT(checked, 100);
    EXPECT_THROW(render_grid_image(clips, opt, 0), InputError);
}
