// The tiled GEMM distance grid against the plain per-pair reference, on the walker and real data.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <array>
#include <map>
#include <thread>

#include "mograph/asf_amc.hpp"
#include "mograph/bvh.hpp"
#include "mograph/distance_grid.hpp"
#include "mograph/error.hpp"
#include "mograph/kinematics.hpp"
#include "mograph/point_clouds.hpp"
#include "mograph/synthetic.hpp"
#include "test_support.hpp"
#include "clouds.hpp"

using namespace mograph;

namespace {

// The whole grid of clip pair (a, b) gathered from the tiles' core blocks: rows i, columns j - (k-1).
struct FullGrid {
    int rows = 0, cols = 0;
    std::vector<float> d;
    float at(int i, int j, int k) const { return d[size_t(i) * cols + size_t(j - (k - 1))]; }
};

std::map<std::pair<int, int>, FullGrid> full_grids(const std::vector<PointClouds>& clips, int k, int tile,
                                                   int halo = 0, int threads = 0, GridStats* stats = nullptr) {
    std::map<std::pair<int, int>, FullGrid> out;
    for (int a = 0; a < int(clips.size()); ++a)
        for (int b = 0; b < int(clips.size()); ++b) {
            FullGrid& g = out[{a, b}];
            g.rows = clips[a].frames - k + 1;
            g.cols = clips[b].frames - k + 1;
            g.d.assign(size_t(g.rows) * g.cols, -1.0f);
        }
    const GridStats st = for_each_grid_tile(clips, k, tile, [&](const GridTile& t) {
        FullGrid& g = out[{t.clip_a, t.clip_b}];
        for (int i = t.core_i0; i < t.core_i0 + t.core_rows; ++i)
            for (int j = t.core_j0; j < t.core_j0 + t.core_cols; ++j) {
                float& slot = g.d[size_t(i) * g.cols + size_t(j - (k - 1))];
                EXPECT_EQ(slot, -1.0f) << "pair visited twice";
                slot = t.at(i, j);
            }
    }, {}, halo, threads);
    if (stats) *stats = st;
    return out;
}

double median(std::vector<double> v) {
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
}

// Compare a sample of grid entries with the reference. Relative error per entry, for entries
// above 1 % of the median distance; below that (near-zero distances) the error is measured
// against 1 % of the median.
void expect_matches_reference(const std::vector<PointClouds>& clips, int k, int stride, double tol) {
    const auto grids = full_grids(clips, k, 64);
    std::vector<double> ref_all;
    double worst = 0;
    int checked = 0;
    std::vector<std::tuple<int, int, int, int, double, double>> samples;
    long n = 0;
    for (const auto& [ab, g] : grids)
        for (int i = 0; i < g.rows; ++i)
            for (int c = 0; c < g.cols; ++c) {
                if ((n++ % stride) != 0) continue;
                const int j = c + k - 1;
                const double ref = window_distance_reference(clips[ab.first], i, clips[ab.second], j, k);
                samples.emplace_back(ab.first, i, ab.second, j, ref, g.at(i, j, k));
                ref_all.push_back(ref);
            }
    const double floor = 0.01 * median(ref_all);
    ASSERT_GT(floor, 0.0);
    for (const auto& [a, i, b, j, ref, got] : samples) {
        ASSERT_GE(got, 0.0f) << "missing entry " << a << " " << i << " " << b << " " << j;
        const double rel = std::fabs(got - ref) / std::max(ref, floor);
        worst = std::max(worst, rel);
        ++checked;
        EXPECT_LE(rel, tol) << "D(" << a << "," << i << "," << b << "," << j << ") = " << got << ", reference " << ref;
    }
    std::printf("  checked %d entries, worst relative error %.2e (median distance %.4g)\n", checked, worst, 100 * floor);
}

using test::moved_copy;

const PointClouds& walker_points() {
    static const PointClouds pc = motion_points(make_walker());
    return pc;
}

}  // namespace

TEST(DistanceGrid, HandComputedPair) {
    // Two points per frame, window 1. Clip b is clip a turned by 90 degrees, shifted on the ground
    // and lifted by 0.5: the best alignment undoes the turn and shift, the lift stays:
    // D = 2 points * 0.5^2 = 0.5.
    PointClouds a, b;
    a.frames = b.frames = 2;
    a.points = b.points = 2;
    a.weight = b.weight = {1.0f, 1.0f};
    a.xyz = {1, 0, 0, -1, 0, 0, /* frame 1 */ 2, 0, 0, -2, 0, 0};
    b.xyz = {3, 0.5f, -1, 3, 0.5f, 1, /* frame 1 */ 3, 0, -2, 3, 0, 2};
    EXPECT_NEAR(window_distance_reference(a, 0, b, 0, 1), 0.5, 1e-12);
    EXPECT_NEAR(window_distance_reference(a, 1, b, 1, 1), 0.0, 1e-12);
    // frame 1 of a (|x| = 2) against frame 0 of b (|x| = 1): 2 * (1^2 + 0.5^2) = 2.5
    EXPECT_NEAR(window_distance_reference(a, 1, b, 0, 1), 2.5, 1e-12);
    const auto g = full_grids({a, b}, 1, 256);
    EXPECT_NEAR(g.at({0, 1}).at(0, 0, 1), 0.5, 1e-6);
    EXPECT_NEAR(g.at({0, 1}).at(1, 1, 1), 0.0, 1e-6);
    EXPECT_NEAR(g.at({0, 1}).at(1, 0, 1), 2.5, 1e-6);
    EXPECT_NEAR(g.at({0, 0}).at(0, 0, 1), 0.0, 1e-6);
    EXPECT_NEAR(g.at({0, 0}).at(0, 1, 1), 2.0, 1e-6);  // (1 - 2)^2 * 2 points
}

TEST(DistanceGrid, WalkerMatchesReference) {
    expect_matches_reference({walker_points()}, 10, 13, 1e-4);
}

TEST(DistanceGrid, SeveralClipsMatchReference) {
    // Different lengths and a seeded walker: tiles of clip pairs (a, b) with a != b.
    WalkerOptions o;
    o.seconds = 7;
    o.seed = 5;
    const PointClouds b = motion_points(make_walker(o));
    o.seconds = 4;
    o.seed = 9;
    const PointClouds c = motion_points(make_walker(o));
    expect_matches_reference({walker_points(), b, c}, 10, 17, 1e-4);
}

TEST(DistanceGrid, RealDataMatchesReference) {
    MOGRAPH_REQUIRE_MOCAP("cmu/bvh/07_01.bvh");
    MOGRAPH_REQUIRE_MOCAP("cmu/bvh/07_04.bvh");
    MOGRAPH_REQUIRE_MOCAP("cmu/bvh/08_02.bvh");
    const PointClouds a = motion_points(resample(load_bvh(test::mocap("cmu/bvh/07_01.bvh")), 30));
    const PointClouds b = motion_points(resample(load_bvh(test::mocap("cmu/bvh/07_04.bvh")), 30));
    const PointClouds c = motion_points(resample(load_bvh(test::mocap("cmu/bvh/08_02.bvh")), 30));
    ASSERT_GT(a.frames, 60);
    ASSERT_GT(a.points, 30);  // CMU skeletons: 31 joints plus end sites
    expect_matches_reference({a, b, c}, 10, 5, 1e-4);
}

TEST(DistanceGrid, AsfAmcWalksMatchReference) {
    // CMU subject 16 walks (the graph's real data), at 30 fps as the graph uses them.
    MOGRAPH_REQUIRE_MOCAP("cmu/asf_amc/16.asf");
    MOGRAPH_REQUIRE_MOCAP("cmu/asf_amc/16_12.amc");
    MOGRAPH_REQUIRE_MOCAP("cmu/asf_amc/16_13.amc");
    const std::string asf = test::mocap("cmu/asf_amc/16.asf");
    const PointClouds a = motion_points(resample(load_asf_amc(asf, test::mocap("cmu/asf_amc/16_12.amc")), 30));
    const PointClouds b = motion_points(resample(load_asf_amc(asf, test::mocap("cmu/asf_amc/16_13.amc")), 30));
    ASSERT_GT(a.frames, 60);
    expect_matches_reference({a, b}, 10, 5, 1e-4);
}

TEST(DistanceGrid, RigidlyMovedCopyIsAtDistanceZero) {
    const PointClouds& a = walker_points();
    const PointClouds b = moved_copy(a, PlanarTransform{2.2, 5.0, -3.0});
    const int k = 10;
    const auto g = full_grids({a, b}, k, 100);
    const FullGrid& ab = g.at({0, 1});
    // D(0, i, 1, i + k - 1) compares frames [i, i+k-1] of a with the same frames of the copy.
    const double scale = median(std::vector<double>(ab.d.begin(), ab.d.end()));
    for (int i = 0; i < ab.rows; i += 3) EXPECT_LT(ab.at(i, i + k - 1, k), 1e-5 * scale) << i;
    PlanarTransform t;
    EXPECT_LT(window_distance_reference(a, 40, b, 49, k, &t), 1e-6);
    // the reference's alignment maps the copy back: the inverse of the move
    EXPECT_NEAR(t.theta, -2.2, 1e-5);
}

TEST(DistanceGrid, TileSizeHaloAndThreadsDoNotChangeTheGrid) {
    WalkerOptions o;
    o.seconds = 6;
    const PointClouds a = motion_points(make_walker(o));
    o.seed = 3;
    o.seconds = 5;
    const PointClouds b = motion_points(make_walker(o));
    const std::vector<PointClouds> clips{a, b};
    GridStats s1, s2;
    const auto g256 = full_grids(clips, 10, 256, 0, 1, &s1);
    const auto g7 = full_grids(clips, 10, 7, 1, 2, &s2);
    // bit for bit: every tile pads its GEMMs the same way and restarts its running sums at the
    // same rows (distance_grid.cpp)
    for (const auto& [ab, g] : g256)
        EXPECT_EQ(0, std::memcmp(g.d.data(), g7.at(ab).d.data(), g.d.size() * sizeof(float)));
    const int64_t expected = int64_t(a.frames - 9 + b.frames - 9) * (a.frames - 9 + b.frames - 9);
    EXPECT_EQ(s1.pairs, expected);
    EXPECT_EQ(s2.pairs, expected);
    // threads: bit for bit
    const auto g1 = full_grids(clips, 10, 64, 0, 1), g2 = full_grids(clips, 10, 64, 0, 2);
    for (const auto& [ab, g] : g1)
        EXPECT_EQ(0, std::memcmp(g.d.data(), g2.at(ab).d.data(), g.d.size() * sizeof(float)));
}

TEST(DistanceGrid, SymmetricBitForBit) {
    // D(a, i, b, j) = D(b, j - k + 1, a, i + k - 1): the windows swap roles. Only the upper half
    // is computed, but entries inside diagonal tiles are computed directly on both sides, and a
    // different tile size moves entries between the two cases: all must agree bit for bit.
    WalkerOptions o;
    o.seconds = 5;
    o.seed = 8;
    const std::vector<PointClouds> clips{walker_points(), motion_points(make_walker(o))};
    const int k = 10;
    for (int tile : {40, 1000}) {
        const auto g = full_grids(clips, k, tile, 1, 2);
        int wrong = 0;
        long checked = 0;
        for (const auto& [ab, d] : g) {
            const FullGrid& t = g.at({ab.second, ab.first});
            for (int i = 0; i < d.rows; ++i)
                for (int c = 0; c < d.cols; ++c, ++checked)
                    wrong += std::memcmp(&d.d[size_t(i) * d.cols + c], &t.d[size_t(c) * t.cols + i], sizeof(float)) != 0;
        }
        EXPECT_EQ(wrong, 0) << "tile " << tile;
        EXPECT_GT(checked, 400000);
    }
}

TEST(DistanceGrid, VisitsOnTheCallingThreadInTaskOrder) {
    const PointClouds& a = walker_points();
    WalkerOptions o;
    o.seconds = 4;
    o.seed = 2;
    const std::vector<PointClouds> clips{a, motion_points(make_walker(o))};
    auto order = [&](int threads) {
        std::vector<std::array<int, 4>> seen;
        const auto caller = std::this_thread::get_id();
        for_each_grid_tile(clips, 10, 60, [&](const GridTile& t) {
            EXPECT_EQ(std::this_thread::get_id(), caller);
            seen.push_back({t.clip_a, t.clip_b, t.core_i0, t.core_j0});
        }, {}, 1, threads);
        return seen;
    };
    const auto one = order(1), two = order(2);
    EXPECT_EQ(one, two);
    // each upper tile, then its mirror (clip pair swapped, bounds swapped) unless it is diagonal
    ASSERT_GE(one.size(), 4u);
    EXPECT_EQ(one[0], (std::array<int, 4>{0, 0, 0, 9}));
    const int T = one[1][3] - 9;  // the tile edge (grown from 60)
    EXPECT_GE(T, 60);
    EXPECT_EQ(one[1], (std::array<int, 4>{0, 0, 0, 9 + T}));  // after the diagonal tile: row tile 0, column tile 1
    EXPECT_EQ(one[2], (std::array<int, 4>{0, 0, T, 9}));      // ... and its mirror
}

TEST(DistanceGrid, HaloHoldsTheNeighbours) {
    const PointClouds& a = walker_points();
    const auto g = full_grids({a}, 10, 50);
    const FullGrid& full = g.at({0, 0});
    int tiles = 0;
    const GridStats st = for_each_grid_tile({a}, 10, 50, [&](const GridTile& t) {
        ++tiles;
        EXPECT_EQ(t.i0, std::max(0, t.core_i0 - 1));
        EXPECT_EQ(t.j0, std::max(9, t.core_j0 - 1));
        for (int i = t.i0; i < t.i0 + t.rows; ++i)
            for (int j = t.j0; j < t.j0 + t.cols; ++j) ASSERT_FLOAT_EQ(t.at(i, j), full.at(i, j, 10));
    }, {}, 1);
    // 592 windows in tiles of 50, grown to fill the GEMM padding
    EXPECT_GE(st.tile, 50);
    const int per_side = (592 + st.tile - 1) / st.tile;
    EXPECT_EQ(tiles, per_side * per_side);
}

TEST(DistanceGrid, BadInput) {
    const PointClouds& w = walker_points();
    auto expect_error = [](const std::vector<PointClouds>& clips, int k, const std::string& part) {
        try {
            for_each_grid_tile(clips, k, 64, [](const GridTile&) {});
            ADD_FAILURE() << "no error for " << part;
        } catch (const InputError& e) {
            EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
        }
    };
    expect_error({}, 10, "no clips");
    PointClouds empty;
    expect_error({w, empty}, 10, "clip 1 is empty");
    PointClouds one = w;
    one.frames = 1;
    one.xyz.resize(size_t(one.points) * 3);
    expect_error({one}, 1, "only one frame");
    expect_error({w}, w.frames + 1, "longer than clip 0");
    expect_error({w}, 0, "at least 1 frame");
    PointClouds nan = w;
    nan.xyz[size_t(3) * nan.points * 3 + 4] = std::nanf("");
    expect_error({w, nan}, 10, "frame 3 of clip 1 has a non-finite coordinate");
    // infinities too, also when one cancels the other in a sum (+inf + -inf is NaN), and the
    // largest floats, which are finite, are no error
    PointClouds inf = w;
    inf.xyz[size_t(5) * inf.points * 3] = std::numeric_limits<float>::infinity();
    expect_error({inf}, 10, "frame 5 of clip 0 has a non-finite coordinate");
    inf.xyz[size_t(7) * inf.points * 3 + 1] = -std::numeric_limits<float>::infinity();
    expect_error({inf}, 10, "frame 5 of clip 0 has a non-finite coordinate");
    PointClouds big = w;
    for (float& v : big.xyz) v = std::numeric_limits<float>::max();
    EXPECT_NO_THROW(check_clips({big}, 10));
    PointClouds fewer = w;
    fewer.points = 3;
    fewer.weight.resize(3);
    fewer.xyz.resize(size_t(fewer.frames) * 9);
    expect_error({w, fewer}, 10, "all clips need the same points");
    EXPECT_THROW(window_distance_reference(w, 0, w, 3, 10), InputError);  // j - k + 1 < 0
}
