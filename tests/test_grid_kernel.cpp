// The grid kernel variants (SSE2, AVX2, AVX-512 where the CPU runs them): each inner loop against
// the scalar formula it documents, bit for bit, and whole grids and transition searches on the
// walker and on CMU data giving identical bits whichever variant runs (MOGRAPH_SIMD forces one).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "../core/src/grid_kernel.hpp"
#include "mograph/error.hpp"
#include "mograph/kinematics.hpp"
#include "mograph/motion_io.hpp"
#include "mograph/point_clouds.hpp"
#include "mograph/synthetic.hpp"
#include "mograph/transitions.hpp"
#include "test_support.hpp"

using namespace mograph;
using gridk::Kernel;
using gridk::kPanel;

namespace {

std::vector<const Kernel*> runnable() {
    int n = 0;
    const Kernel* const* all = gridk::compiled_kernels(&n);
    std::vector<const Kernel*> out;
    for (int i = 0; i < n; ++i)
        if (gridk::cpu_runs(*all[i])) out.push_back(all[i]);
    return out;
}

uint32_t bits(float f) {
    uint32_t u;
    std::memcpy(&u, &f, sizeof u);
    return u;
}
uint64_t bits(double f) {
    uint64_t u;
    std::memcpy(&u, &f, sizeof u);
    return u;
}

// Features of mixed signs and magnitudes (the products must not depend on luck).
std::vector<float> random_features(size_t n, uint32_t seed) {
    std::mt19937 g(seed);
    std::vector<float> v(n);
    for (float& x : v) x = float(std::ldexp(double(g()) / 4294967296.0 - 0.5, int(g() % 12) - 6));
    return v;
}

// RAII for MOGRAPH_SIMD.
struct ForceKernel {
    explicit ForceKernel(const char* name) { setenv("MOGRAPH_SIMD", name, 1); }
    ~ForceKernel() { unsetenv("MOGRAPH_SIMD"); }
};

// FNV-1a over 32-bit words.
struct Hash {
    uint64_t h = 1469598103934665603ull;
    void add(uint32_t w) { h = (h ^ w) * 1099511628211ull; }
    void add(uint64_t w) {
        add(uint32_t(w));
        add(uint32_t(w >> 32));
    }
};

// Every tile's core distances (in visiting order) and the transition search's results.
struct GridPrint {
    uint64_t tiles = 0, selected = 0;
    int64_t minima = 0, pairs = 0;
    std::string kernel;
};

GridPrint grid_print(const std::vector<PointClouds>& clips, int threads) {
    Hash h;
    TransitionOptions o;
    o.threads = threads;
    o.tile = 100;  // several tiles per clip pair, so tile borders, halos and mirrors all occur
    const TransitionSearch s = find_transitions(clips, o, {}, [&](const GridTile& t) {
        h.add(uint32_t(t.clip_a));
        h.add(uint32_t(t.clip_b));
        for (int i = t.core_i0; i < t.core_i0 + t.core_rows; ++i)
            for (int j = t.core_j0; j < t.core_j0 + t.core_cols; ++j) h.add(bits(t.at(i, j)));
    });
    Hash sel;
    for (const Transition& t : s.selected) {
        for (int x : {t.clip_a, t.frame_a, t.clip_b, t.frame_b}) sel.add(uint32_t(x));
        for (double x : {t.distance, t.align.theta, t.align.x0, t.align.z0}) sel.add(bits(x));
    }
    return {h.h, sel.h, s.minima, s.pairs, s.grid.kernel};
}

void expect_same_bits_on_every_variant(const std::vector<PointClouds>& clips) {
    const auto kernels = runnable();
    ASSERT_GE(kernels.size(), 1u);
    GridPrint first;
    for (const Kernel* k : kernels) {
        ForceKernel force(k->name);
        for (int threads : {1, 2}) {
            const GridPrint p = grid_print(clips, threads);
            EXPECT_EQ(p.kernel, k->name);
            std::printf("  %-7s %d thread(s): tiles %016llx, selected %016llx, %lld minima in %lld pairs\n", k->name,
                        threads, (unsigned long long)p.tiles, (unsigned long long)p.selected, (long long)p.minima,
                        (long long)p.pairs);
            if (first.kernel.empty()) {
                first = p;
                EXPECT_GT(p.minima, 10);
                continue;
            }
            EXPECT_EQ(p.tiles, first.tiles) << k->name << " vs " << first.kernel;
            EXPECT_EQ(p.selected, first.selected) << k->name << " vs " << first.kernel;
            EXPECT_EQ(p.minima, first.minima);
            EXPECT_EQ(p.pairs, first.pairs);
        }
    }
}

std::vector<PointClouds> clouds_of(const std::vector<Motion>& motions) {
    std::vector<PointClouds> out;
    for (const Motion& m : motions) out.push_back(motion_points(m.fps == 30.0 ? m : resample(m, 30.0)));
    return out;
}

}  // namespace

TEST(GridKernel, ThisMachineRunsTheVariantsItHas) {
    const auto kernels = runnable();
    std::string names;
    for (const Kernel* k : kernels) names += std::string(" ") + k->name;
    std::printf("  variants this CPU runs:%s\n", names.c_str());
#if defined(__x86_64__)
    EXPECT_STREQ(kernels.front()->name, "sse2");
    if (__builtin_cpu_supports("avx512f")) {
        EXPECT_EQ(kernels.size(), 3u);
    }
#endif
    EXPECT_STREQ(gridk::select_kernel().name, kernels.back()->name);  // the best, unless forced
}

TEST(GridKernel, ProductsAreTheScalarFormula) {
    // rows not a multiple of any register block; columns not a multiple of the panel
    for (int P : {1, 5, 26}) {
        const int rows = 37, cols = 41, panels = (cols + kPanel - 1) / kPanel, ld = panels * kPanel;
        const std::vector<float> fx = random_features(size_t(rows + cols) * P, 1 + P),
                                 fz = random_features(fx.size(), 2 + P), fy = random_features(fx.size(), 3 + P);
        std::vector<float> a(size_t(rows) * 3 * P), b(size_t(panels) * 3 * P * kPanel);
        gridk::pack_rows(fx.data(), fz.data(), fy.data(), P, 0, rows, a.data());
        gridk::pack_columns(fx.data(), fz.data(), fy.data(), P, rows, cols, b.data());
        for (const Kernel* k : runnable()) {
            std::vector<float> G(size_t(rows) * ld), H(G.size()), Y(G.size());
            k->products(a.data(), rows, b.data(), panels, P, G.data(), H.data(), Y.data(), size_t(ld));
            int wrong = 0;
            for (int u = 0; u < rows; ++u)
                for (int c = 0; c < cols; ++c) {
                    const int v = rows + c;
                    float g = 0, h = 0, y = 0;  // the documented order: p = 0 .. P-1, multiply then add
                    for (int p = 0; p < P; ++p) {
                        const size_t iu = size_t(u) * P + p, iv = size_t(v) * P + p;
                        const float gx = fx[iu] * fx[iv], gz = fz[iu] * fz[iv];
                        g = g + (gx + gz);
                        const float hx = fx[iu] * fz[iv], hz = fz[iu] * fx[iv];
                        h = h + (hx - hz);
                        y = y + fy[iu] * fy[iv];
                    }
                    const size_t o = size_t(u) * ld + c;
                    wrong += bits(G[o]) != bits(g) || bits(H[o]) != bits(h) || bits(Y[o]) != bits(y);
                }
            EXPECT_EQ(wrong, 0) << k->name << " P=" << P;
        }
    }
}

TEST(GridKernel, HIsAntisymmetricBitForBit) {
    const int P = 26, n = 40, panels = (n + kPanel - 1) / kPanel, ld = panels * kPanel;
    const std::vector<float> fx = random_features(size_t(n) * P, 7), fz = random_features(fx.size(), 8),
                             fy = random_features(fx.size(), 9);
    std::vector<float> a(size_t(n) * 3 * P), b(size_t(panels) * 3 * P * kPanel);
    gridk::pack_rows(fx.data(), fz.data(), fy.data(), P, 0, n, a.data());
    gridk::pack_columns(fx.data(), fz.data(), fy.data(), P, 0, n, b.data());
    for (const Kernel* k : runnable()) {
        std::vector<float> G(size_t(n) * ld), H(G.size()), Y(G.size());
        k->products(a.data(), n, b.data(), panels, P, G.data(), H.data(), Y.data(), size_t(ld));
        int wrong = 0;
        for (int u = 0; u < n; ++u)
            for (int v = 0; v < n; ++v) {
                const size_t uv = size_t(u) * ld + v, vu = size_t(v) * ld + u;
                // (H(u, u) sums +0 terms to +0, so compare H as values: equal floats are equal bits but for the sign of 0)
                wrong += bits(G[uv]) != bits(G[vu]) || bits(Y[uv]) != bits(Y[vu]) || H[uv] != -H[vu];
            }
        EXPECT_EQ(wrong, 0) << k->name;
    }
}

TEST(GridKernel, RowLoopsAreTheScalarFormulas) {
    const int k = 10, C = 75, ld = 96;
    const std::vector<float> g = random_features(size_t(ld) * (k + 1), 11);
    std::vector<double> ax(k + 1), az(k + 1), bx(C + k), bz(C + k), pd(C), pc(C), sb(C), mbx(C), mbz(C);
    std::mt19937 r(5);
    auto u = [&] { return double(r()) / 4294967296.0 * 8 - 4; };
    for (auto* v : {&ax, &az, &bx, &bz, &pd, &pc, &mbx, &mbz}) for (double& x : *v) x = u();
    for (double& x : sb) x = 40 + u();
    const std::vector<float> gw = random_features(C, 12), hw = random_features(C, 13), yw = random_features(C, 14);
    for (const Kernel* kern : runnable()) {
        std::vector<float> sum(C), out(C);
        kern->diagonal_sum(g.data(), ld, k, C, sum.data());
        std::vector<double> qd(C), qc(C), sd(C), sc(C);
        kern->centroid_direct_row(k, ax.data() + 1, az.data() + 1, bx.data(), bz.data(), C, qd.data(), qc.data());
        kern->centroid_step_row(k, ax.data() + 1, az.data() + 1, bx.data(), bz.data(), C, pd.data(), pc.data(), sd.data(),
                                sc.data());
        kern->residual_row(C, 41.5, 0.7, -1.2, sb.data(), mbx.data(), mbz.data(), qd.data(), qc.data(), gw.data(),
                           hw.data(), yw.data(), out.data());
        int wrong = 0;
        for (int c = 0; c < C; ++c) {
            float s = g[c];
            for (int m = 1; m < k; ++m) s += g[size_t(m) * ld + m + c];
            double d = 0, x = 0;
            for (int m = 0; m < k; ++m) {
                d += ax[1 + m] * bx[c + m] + az[1 + m] * bz[c + m];
                x += ax[1 + m] * bz[c + m] - bx[c + m] * az[1 + m];
            }
            wrong += bits(s) != bits(sum[c]) || bits(d) != bits(qd[c]) || bits(x) != bits(qc[c]);
            if (c > 0) {
                const double od = ax[0] * bx[c - 1] + az[0] * bz[c - 1], nd = ax[k] * bx[c + k - 1] + az[k] * bz[c + k - 1];
                const double ox = ax[0] * bz[c - 1] - bx[c - 1] * az[0], nx = ax[k] * bz[c + k - 1] - bx[c + k - 1] * az[k];
                wrong += bits((pd[c - 1] - od) + nd) != bits(sd[c]) || bits((pc[c - 1] - ox) + nx) != bits(sc[c]);
            }
            const double dot = double(gw[c]) + (qd[c] - (0.7 * mbx[c] + -1.2 * mbz[c]));
            const double cross = double(hw[c]) + (qc[c] - (0.7 * mbz[c] - -1.2 * mbx[c]));
            const double dd = ((41.5 + sb[c]) - 2.0 * double(yw[c])) - 2.0 * std::sqrt(dot * dot + cross * cross);
            wrong += bits(float(dd > 0 ? dd : 0.0)) != bits(out[c]);
        }
        EXPECT_EQ(wrong, 0) << kern->name;
    }
}

TEST(GridKernel, MinimaMasksFollowTheTieRules) {
    // A row with plateaus and equal neighbours; the masks against the rule written out.
    const std::vector<float> up = {5, 2, 3, 3, 1, 9, 4, 4, 7, 2, 2, 8}, mid = {5, 2, 2, 3, 1, 4, 4, 4, 7, 2, 1, 8},
                             dn = {5, 2, 3, 3, 1, 9, 4, 5, 3, 1, 2, 8};
    const int C = int(mid.size()) - 2;
    for (const Kernel* k : runnable()) {
        std::vector<uint8_t> mask(C);
        k->minima_row(up.data() + 1, mid.data() + 1, dn.data() + 1, C, mask.data());
        for (int c = 1; c <= C; ++c) {
            const float v = mid[c];
            bool by_row = true, by_col = true;
            for (int di = -1; di <= 1; ++di)
                for (int dj = -1; dj <= 1; ++dj) {
                    if (di == 0 && dj == 0) continue;
                    const float n = (di < 0 ? up : di > 0 ? dn : mid)[c + dj];
                    const bool row_earlier = di < 0 || (di == 0 && dj < 0), col_earlier = dj < 0 || (dj == 0 && di < 0);
                    by_row = by_row && (row_earlier ? n > v : n >= v);
                    by_col = by_col && (col_earlier ? n > v : n >= v);
                }
            EXPECT_EQ(mask[c - 1], uint8_t(by_row) | uint8_t(by_col) << 1) << k->name << " column " << c;
        }
    }
}

TEST(GridKernel, UnknownVariantIsAClearError) {
    ForceKernel force("avx9000");
    try {
        gridk::select_kernel();
        ADD_FAILURE() << "no error";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("MOGRAPH_SIMD=avx9000 is not a grid kernel of this build"), std::string::npos)
            << e.what();
    }
}

TEST(GridKernel, VariantsGiveTheSameBitsOnTheWalker) {
    WalkerOptions o;
    o.seconds = 9;
    o.seed = 4;
    expect_same_bits_on_every_variant({motion_points(make_walker()), motion_points(make_walker(o))});
}

TEST(GridKernel, VariantsGiveTheSameBitsOnCmuData) {
    MOGRAPH_REQUIRE_MOCAP("cmu/asf_amc/16.asf");
    MOGRAPH_REQUIRE_MOCAP("cmu/bvh/07_01.bvh");
    std::vector<std::string> amc = {"cmu/asf_amc/16.asf"};
    for (const char* f : {"16_12", "16_13", "16_15", "16_16"}) amc.push_back(std::string("cmu/asf_amc/") + f + ".amc");
    for (std::string& p : amc) p = test::mocap(p);
    std::printf("  CMU 16 (ASF + 4 AMC):\n");
    expect_same_bits_on_every_variant(clouds_of(load_motions(amc)));
    std::printf("  CMU BVH 07_01 + 07_04:\n");
    expect_same_bits_on_every_variant(
        clouds_of(load_motions({test::mocap("cmu/bvh/07_01.bvh"), test::mocap("cmu/bvh/07_04.bvh")})));
}
