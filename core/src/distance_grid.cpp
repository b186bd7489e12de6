#include "mograph/distance_grid.hpp"

#include <Eigen/Core>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>

#if !defined(__EMSCRIPTEN__) || defined(__EMSCRIPTEN_PTHREADS__)
#include <condition_variable>
#include <exception>
#include <mutex>
#include <thread>
#define MOGRAPH_GRID_THREADS 1
#endif

#include "mograph/error.hpp"
#include "mograph/point_clouds.hpp"

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
#include <immintrin.h>
#endif

namespace mograph {
namespace {

using RowMat = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using Clock = std::chrono::steady_clock;

// Eigen's GEMM sums each entry in the same order wherever it sits in the product as long as both
// dimensions are multiples of its micro-kernel's panel (measured: 8 rows with SSE, 24 with AVX,
// 48 with AVX-512). Padding every tile's frame ranges to a multiple of kPad therefore makes each
// distance bit-identical whatever the tile size, halo or thread count.
#if defined(__AVX512F__)
constexpr int kPad = 48;
#elif defined(__AVX__)
constexpr int kPad = 24;
#else
constexpr int kPad = 16;
#endif
int padded(int n) { return (n + kPad - 1) / kPad * kPad; }

// Centroid sums along a diagonal restart ("anchor") every kAnchor rows, so their rounding is the
// same in every tile.
constexpr int kAnchor = 16;

// Per-frame features of one clip (see the header for the algebra).
struct ClipFeatures {
    int frames = 0, windows = 0;
    RowMat xz;                    // frames x 2P: sqrt(w) x~ | sqrt(w) z~   (centred on the frame's centroid)
    RowMat zmx;                   // frames x 2P: sqrt(w) z~ | -sqrt(w) x~  (so xz_u . zmx_v = H(u, v))
    RowMat y;                     // frames x P:  sqrt(w) (y - mu_p)
    std::vector<double> cx, cz;   // frame centroids on the ground, times sqrt(w1)
    std::vector<double> s;        // per window start: centred squared norm of the window (SA)
    std::vector<double> mx, mz;   // per window start: mean of the frame centroids, times sqrt(k w1)
};

struct Features {
    int k = 0, points = 0;
    double w1 = 0;                // sum of point weights (one frame)
    std::vector<ClipFeatures> clips;
};

Features make_features(const std::vector<PointClouds>& clips, int k) {
    Features F;
    F.k = k;
    const int P = clips[0].points;
    F.points = P;
    std::vector<double> w(P), sw(P);
    for (int p = 0; p < P; ++p) {
        w[p] = clips[0].weight.empty() ? 1.0 : double(clips[0].weight[p]);
        sw[p] = std::sqrt(w[p]);
        F.w1 += w[p];
    }
    // A fixed height per point (its mean over all frames) keeps the y features small; it cancels
    // in y - y', so any constant would give the same distances.
    std::vector<double> mu(P, 0.0);
    double count = 0;
    for (const PointClouds& c : clips) {
        for (int f = 0; f < c.frames; ++f)
            for (int p = 0; p < P; ++p) mu[p] += c.frame(f)[3 * p + 1];
        count += c.frames;
    }
    for (double& m : mu) m /= count;

    for (const PointClouds& c : clips) {
        ClipFeatures cf;
        cf.frames = c.frames;
        cf.windows = c.frames - k + 1;
        // kPad zero rows after the last frame let a padded tile read past the end of the clip.
        cf.xz = RowMat::Zero(c.frames + kPad, 2 * P);
        cf.zmx = RowMat::Zero(c.frames + kPad, 2 * P);
        cf.y = RowMat::Zero(c.frames + kPad, P);
        cf.cx.resize(c.frames);
        cf.cz.resize(c.frames);
        std::vector<double> s_frame(c.frames);
        for (int f = 0; f < c.frames; ++f) {
            const float* x = c.frame(f);
            double sx = 0, sz = 0;
            for (int p = 0; p < P; ++p) {
                sx += w[p] * x[3 * p];
                sz += w[p] * x[3 * p + 2];
            }
            const double cx = sx / F.w1, cz = sz / F.w1;
            cf.cx[f] = cx;
            cf.cz[f] = cz;
            double s = 0;
            for (int p = 0; p < P; ++p) {
                const float fx = float(sw[p] * (x[3 * p] - cx));
                const float fz = float(sw[p] * (x[3 * p + 2] - cz));
                const float fy = float(sw[p] * (x[3 * p + 1] - mu[p]));
                cf.xz(f, p) = fx;
                cf.xz(f, P + p) = fz;
                cf.zmx(f, p) = fz;
                cf.zmx(f, P + p) = -fx;
                cf.y(f, p) = fy;
                s += double(fx) * fx + double(fz) * fz + double(fy) * fy;
            }
            s_frame[f] = s;
        }
        cf.s.resize(cf.windows);
        cf.mx.resize(cf.windows);
        cf.mz.resize(cf.windows);
        for (int i = 0; i < cf.windows; ++i) {
            double mx = 0, mz = 0, s = 0;
            for (int m = 0; m < k; ++m) {
                mx += cf.cx[i + m];
                mz += cf.cz[i + m];
                s += s_frame[i + m];
            }
            mx /= k;
            mz /= k;
            double spread = 0;
            for (int m = 0; m < k; ++m) {
                const double dx = cf.cx[i + m] - mx, dz = cf.cz[i + m] - mz;
                spread += dx * dx + dz * dz;
            }
            cf.s[i] = s + F.w1 * spread;
            // scaled so that mA . mB below is k * w1 * (mean centroid A) . (mean centroid B)
            cf.mx[i] = mx * std::sqrt(k * F.w1);
            cf.mz[i] = mz * std::sqrt(k * F.w1);
        }
        // scaled so that the running sums give w1 * sum_m c_u . c_v directly
        for (int f = 0; f < c.frames; ++f) {
            cf.cx[f] *= std::sqrt(F.w1);
            cf.cz[f] *= std::sqrt(F.w1);
        }
        F.clips.push_back(std::move(cf));
    }
    return F;
}

struct Task {
    int a = 0, b = 0;
    int i0 = 0, rows = 0, j0 = 0, cols = 0;                  // stored block (with halo)
    int ci0 = 0, crows = 0, cj0 = 0, ccols = 0;              // core block
};

std::vector<Task> make_tasks(const std::vector<PointClouds>& clips, int k, int tile, int halo) {
    std::vector<Task> tasks;
    for (int a = 0; a < int(clips.size()); ++a)
        for (int b = 0; b < int(clips.size()); ++b) {
            const int rows = clips[a].frames - k + 1, cols = clips[b].frames - k + 1;
            const int jfirst = k - 1;  // column index j is the window's last frame
            for (int r = 0; r < rows; r += tile)
                for (int c = 0; c < cols; c += tile) {
                    Task t;
                    t.a = a;
                    t.b = b;
                    t.ci0 = r;
                    t.crows = std::min(tile, rows - r);
                    t.cj0 = jfirst + c;
                    t.ccols = std::min(tile, cols - c);
                    t.i0 = std::max(0, t.ci0 - halo);
                    t.rows = std::min(rows, t.ci0 + t.crows + halo) - t.i0;
                    t.j0 = std::max(jfirst, t.cj0 - halo);
                    t.cols = std::min(jfirst + cols, t.cj0 + t.ccols + halo) - t.j0;
                    tasks.push_back(t);
                }
        }
    return tasks;
}

struct Scratch {
    RowMat G, H, Y;                 // per-frame products
    std::vector<float> gw, hw, yw;  // window sums of one row
    std::vector<double> dot, cross;
    std::vector<double> qd, qc, qd_prev, qc_prev;
    double gemm_seconds = 0;
};

// The elementwise loops below are compiled twice on x86-64 GCC (AVX2 and baseline, picked at load
// time). They are plain IEEE adds and multiplies per element, no contraction, no reordering across
// elements, so both versions give the same bits; AVX2 only does more elements per instruction.
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && !defined(__AVX2__)
#define MOGRAPH_SIMD_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define MOGRAPH_SIMD_CLONES
#endif

// x[c] = sqrt(x[c]) (correctly rounded in every version, so the same bits). std::sqrt in a loop
// is not vectorised because of errno; Eigen's packet sqrt and the AVX intrinsic are.
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && !defined(__AVX__)
__attribute__((target("avx"))) void sqrt_avx(double* x, int C) {
    int c = 0;
    for (; c + 4 <= C; c += 4) _mm256_storeu_pd(x + c, _mm256_sqrt_pd(_mm256_loadu_pd(x + c)));
    for (; c < C; ++c) x[c] = std::sqrt(x[c]);
}
void sqrt_in_place(double* x, int C) {
    static const bool avx = __builtin_cpu_supports("avx");
    if (avx) return sqrt_avx(x, C);
    Eigen::Map<Eigen::ArrayXd> n(x, C);
    n = n.sqrt();
}
#else
void sqrt_in_place(double* x, int C) {
    Eigen::Map<Eigen::ArrayXd> n(x, C);
    n = n.sqrt();
}
#endif

// Centroid sums of one anchor row, as `direct` in compute_tile adds them (same order, same bits):
// qd[c] = sum_m a(m) . b(c + m), qc[c] = sum_m a(m) x b(c + m), where a points at the row's
// first frame and b at the first column's first frame.
MOGRAPH_SIMD_CLONES
void centroid_direct_row(int k, const double* __restrict ax, const double* __restrict az, const double* __restrict bx,
                         const double* __restrict bz, int C, double* __restrict qd, double* __restrict qc) {
    for (int c = 0; c < C; ++c) qd[c] = qc[c] = 0.0;
    for (int m = 0; m < k; ++m) {
        const double axm = ax[m], azm = az[m];
        const double* __restrict bxm = bx + m;
        const double* __restrict bzm = bz + m;
        for (int c = 0; c < C; ++c) {
            qd[c] += axm * bxm[c] + azm * bzm[c];
            qc[c] += axm * bzm[c] - bxm[c] * azm;
        }
    }
}

// One step down the diagonals for columns 1..C-1, as `step` does: from the previous row's
// (c - 1), drop the frame pair (first frames) and add the pair k frames on.
MOGRAPH_SIMD_CLONES
void centroid_step_row(int k, const double* __restrict ax, const double* __restrict az, const double* __restrict bx,
                       const double* __restrict bz, int C, const double* __restrict pd, const double* __restrict pc,
                       double* __restrict qd, double* __restrict qc) {
    const double a_ox = ax[-1], a_oz = az[-1], a_nx = ax[k - 1], a_nz = az[k - 1];
    for (int c = 1; c < C; ++c) {
        const int co = c - 1, cn = c + k - 1;
        qd[c] = pd[co] - (a_ox * bx[co] + a_oz * bz[co]) + (a_nx * bx[cn] + a_nz * bz[cn]);
        qc[c] = pc[co] - (a_ox * bz[co] - bx[co] * a_oz) + (a_nx * bz[cn] - bx[cn] * a_nz);
    }
}

// out[c] = sum_{m < k} g[m * stride + m + c], c < C: one row of window sums along the diagonals,
// always added in the same order.
MOGRAPH_SIMD_CLONES
void diagonal_sum(const float* __restrict g, size_t stride, int k, int C, float* __restrict out) {
    // Columns in chunks kept in registers while the k terms are added (same order as a
    // plain loop over m, so the same bits); the tail one column at a time.
    constexpr int kChunk = 64;  // enough independent sums to hide the add latency
    int c = 0;
    for (; c + kChunk <= C; c += kChunk) {
        float acc[kChunk];
        for (int q = 0; q < kChunk; ++q) acc[q] = g[c + q];
        for (int m = 1; m < k; ++m) {
            const float* __restrict gm = g + size_t(m) * stride + size_t(m) + size_t(c);
            for (int q = 0; q < kChunk; ++q) acc[q] += gm[q];
        }
        for (int q = 0; q < kChunk; ++q) out[c + q] = acc[q];
    }
    for (; c < C; ++c) {
        float acc = g[c];
        for (int m = 1; m < k; ++m) acc += g[size_t(m) * stride + size_t(m) + size_t(c)];
        out[c] = acc;
    }
}

// D = SA + SB - 2 Y - 2 sqrt(dot^2 + cross^2) for one row of pairs (plain loops the compiler
// vectorises; the square root through Eigen, whose packet sqrt needs no errno handling).
MOGRAPH_SIMD_CLONES
void residual_row(int C, double sa, double max_, double maz, const double* __restrict sb,
                  const double* __restrict mbx, const double* __restrict mbz, const double* __restrict qd,
                  const double* __restrict qc, const float* __restrict gw, const float* __restrict hw,
                  const float* __restrict yw, double* __restrict base, double* __restrict norm, float* __restrict out) {
    for (int c = 0; c < C; ++c) {
        const double dot = double(gw[c]) + (qd[c] - (max_ * mbx[c] + maz * mbz[c]));
        const double cross = double(hw[c]) + (qc[c] - (max_ * mbz[c] - maz * mbx[c]));
        norm[c] = dot * dot + cross * cross;
        base[c] = sa + sb[c] - 2.0 * double(yw[c]);
    }
    sqrt_in_place(norm, C);
    for (int c = 0; c < C; ++c) {
        const double d = base[c] - 2.0 * norm[c];
        out[c] = float(0.5 * (d + std::fabs(d)));  // max(d, 0) exactly, without a branch
    }
}

// The distances of one stored block into out (rows x cols).
void compute_tile(const Features& F, const Task& t, Scratch& s, float* out) {
    const int k = F.k;
    const ClipFeatures& A = F.clips[t.a];
    const ClipFeatures& B = F.clips[t.b];
    const int R = t.rows, C = t.cols;
    const int nu = padded(R + k - 1), nv = padded(C + k - 1);
    const int u0 = t.i0, v0 = t.j0 - k + 1;  // first frame of the row / column frame ranges

    const auto g0 = Clock::now();
    const auto Axz = A.xz.middleRows(u0, nu);
    s.G.resize(nu, nv);
    s.H.resize(nu, nv);
    s.Y.resize(nu, nv);
    s.G.noalias() = Axz * B.xz.middleRows(v0, nv).transpose();
    s.H.noalias() = Axz * B.zmx.middleRows(v0, nv).transpose();
    s.Y.noalias() = A.y.middleRows(u0, nu) * B.y.middleRows(v0, nv).transpose();
    s.gemm_seconds += std::chrono::duration<double>(Clock::now() - g0).count();

    // Window sums along the diagonals, W(r, c) = sum_m G(r + m, c + m), are taken row by row below.
    s.gw.resize(C);
    s.hw.resize(C);
    s.yw.resize(C);
    s.dot.resize(C);
    s.cross.resize(C);

    // Centroid terms (double): Q(r, c) = sum_m c_a(u0 + r + m) . c_b(v0 + c + m) and the same with
    // the 2-D cross product, by a running sum along each diagonal that restarts at rows that are
    // multiples of kAnchor and at the diagonal's first column (see canonical_q).
    const double* ax = A.cx.data() + u0;
    const double* az = A.cz.data() + u0;
    const double* bx = B.cx.data() + v0;
    const double* bz = B.cz.data() + v0;
    const double* gax = A.cx.data();
    const double* gaz = A.cz.data();
    const double* gbx = B.cx.data();
    const double* gbz = B.cz.data();
    auto direct = [&](int i, int jp, double& d, double& x) {  // global window starts i (a), jp (b)
        d = 0;
        x = 0;
        for (int m = 0; m < k; ++m) {
            d += gax[i + m] * gbx[jp + m] + gaz[i + m] * gbz[jp + m];
            x += gax[i + m] * gbz[jp + m] - gbx[jp + m] * gaz[i + m];
        }
    };
    // one step along the diagonal to (i, jp): drop frame pair (i-1, jp-1), add (i+k-1, jp+k-1)
    auto step = [&](int i, int jp, double& d, double& x) {
        const int io = i - 1, jo = jp - 1, in = i + k - 1, jn = jp + k - 1;
        d = d - (gax[io] * gbx[jo] + gaz[io] * gbz[jo]) + (gax[in] * gbx[jn] + gaz[in] * gbz[jn]);
        x = x - (gax[io] * gbz[jo] - gbx[jo] * gaz[io]) + (gax[in] * gbz[jn] - gbx[jn] * gaz[in]);
    };
    auto canonical_q = [&](int i, int jp, double& d, double& x) {
        int ia = i - i % kAnchor;
        if (jp - (i - ia) < 0) ia = i - jp;  // the diagonal starts at column 0 below the anchor row
        direct(ia, jp - (i - ia), d, x);
        for (int t = ia + 1; t <= i; ++t) step(t, jp - (i - t), d, x);
    };
    s.qd.assign(C, 0.0);
    s.qc.assign(C, 0.0);
    s.qd_prev.assign(C, 0.0);
    s.qc_prev.assign(C, 0.0);
    for (int r = 0; r < R; ++r) {
        double* qd = s.qd.data();
        double* qc = s.qc.data();
        const int i = u0 + r;
        if (r == 0) {
            for (int c = 0; c < C; ++c) canonical_q(i, v0 + c, qd[c], qc[c]);
        } else if (i % kAnchor == 0) {
            centroid_direct_row(k, ax + r, az + r, bx, bz, C, qd, qc);
        } else {
            if (v0 == 0) direct(i, 0, qd[0], qc[0]);
            else canonical_q(i, v0, qd[0], qc[0]);
            centroid_step_row(k, ax + r, az + r, bx, bz, C, s.qd_prev.data(), s.qc_prev.data(), qd, qc);
        }
        diagonal_sum(s.G.data() + size_t(r) * nv, size_t(nv), k, C, s.gw.data());
        diagonal_sum(s.H.data() + size_t(r) * nv, size_t(nv), k, C, s.hw.data());
        diagonal_sum(s.Y.data() + size_t(r) * nv, size_t(nv), k, C, s.yw.data());

        // Eq.1's residual at the optimal rotation, per pair.
        const int wa = t.i0 + r;  // window start in clip a
        residual_row(C, A.s[wa], A.mx[wa], A.mz[wa], B.s.data() + v0, B.mx.data() + v0, B.mz.data() + v0,
                     qd, qc, s.gw.data(), s.hw.data(), s.yw.data(), s.dot.data(), s.cross.data(), out + size_t(r) * C);
        std::swap(s.qd, s.qd_prev);
        std::swap(s.qc, s.qc_prev);
    }
}

}  // namespace

GridStats for_each_grid_tile(const std::vector<PointClouds>& clips, int window, int tile, const TileVisitor& visit,
                             const Progress& progress, int halo, int threads) {
    const auto t0 = Clock::now();
    check_clips(clips, window);
    if (tile < 1) throw InputError("distance grid: the tile size must be at least 1");
    if (halo < 0) throw InputError("distance grid: the halo must not be negative");
    const Features F = make_features(clips, window);
    // A full tile's GEMM has tile + 2 halo + k - 1 rows, padded to kPad: grow the tile to fill
    // the padding instead of wasting it (the result does not depend on the tile size).
    const int gemm_rows = padded(tile + 2 * halo + window - 1);
    tile = gemm_rows - 2 * halo - (window - 1);
    const std::vector<Task> tasks = make_tasks(clips, window, tile, halo);

    int n = threads;
#ifdef MOGRAPH_GRID_THREADS
    if (n <= 0) n = int(std::thread::hardware_concurrency());
    n = std::clamp(n, 1, 8);
#else
    n = 1;
#endif
    GridStats st;
    st.threads = n;
    st.tile = tile;
    st.gemm_rows = gemm_rows;
    std::vector<Scratch> scratch(n);
    const size_t T = tasks.size();
    auto visit_task = [&](size_t q, const std::vector<float>& d) {
        const Task& t = tasks[q];
        GridTile g;
        g.clip_a = t.a;
        g.clip_b = t.b;
        g.i0 = t.i0;
        g.rows = t.rows;
        g.j0 = t.j0;
        g.cols = t.cols;
        g.core_i0 = t.ci0;
        g.core_rows = t.crows;
        g.core_j0 = t.cj0;
        g.core_cols = t.ccols;
        g.distance = d.data();
        if (visit) visit(g);
        st.pairs += int64_t(t.crows) * t.ccols;
        st.gemm_flops += 2.0 * (t.rows + window - 1) * double(t.cols + window - 1) * (5.0 * F.points);
        if (progress && (q + 1 == T || (q + 1) % std::max<size_t>(1, T / 200) == 0))
            progress("grid", double(q + 1) / double(T));
    };
    auto compute = [&](size_t q, Scratch& sc, std::vector<float>& d) {
        const Task& t = tasks[q];
        if (d.size() < size_t(t.rows) * t.cols) d.resize(size_t(t.rows) * t.cols);
        compute_tile(F, t, sc, d.data());
    };

    if (n == 1 || T < 2) {
        std::vector<float> d;
        for (size_t q = 0; q < T; ++q) {
            compute(q, scratch[0], d);
            visit_task(q, d);
        }
    } else {
#ifdef MOGRAPH_GRID_THREADS
        // n workers compute tiles in order into a ring of 2n slots; this thread visits them in
        // order as they complete, so visiting overlaps computing.
        const size_t S = 2 * size_t(n);
        std::vector<std::vector<float>> slot(S);
        std::vector<char> done(T, 0);
        std::mutex mu;
        std::condition_variable cv_done, cv_free;
        size_t next = 0, visited = 0;
        bool stop = false;
        std::exception_ptr failure;
        auto worker = [&](int w) {
            for (;;) {
                size_t q;
                {
                    std::unique_lock<std::mutex> lock(mu);
                    if (stop || next >= T) return;
                    q = next++;
                    cv_free.wait(lock, [&] { return stop || q < visited + S; });
                    if (stop) return;
                }
                try {
                    compute(q, scratch[w], slot[q % S]);
                } catch (...) {
                    std::lock_guard<std::mutex> lock(mu);
                    if (!failure) failure = std::current_exception();
                    stop = true;
                    cv_done.notify_all();
                    cv_free.notify_all();
                    return;
                }
                std::lock_guard<std::mutex> lock(mu);
                done[q] = 1;
                cv_done.notify_all();
            }
        };
        std::vector<std::thread> pool;
        for (int w = 0; w < n; ++w) pool.emplace_back(worker, w);
        try {
            for (size_t q = 0; q < T; ++q) {
                {
                    std::unique_lock<std::mutex> lock(mu);
                    cv_done.wait(lock, [&] { return stop || done[q]; });
                    if (!done[q]) break;  // a worker failed
                }
                visit_task(q, slot[q % S]);
                std::lock_guard<std::mutex> lock(mu);
                visited = q + 1;
                cv_free.notify_all();
            }
        } catch (...) {
            std::lock_guard<std::mutex> lock(mu);
            if (!failure) failure = std::current_exception();
            stop = true;
            cv_free.notify_all();
        }
        {
            std::lock_guard<std::mutex> lock(mu);
            stop = true;
            cv_free.notify_all();
        }
        for (auto& th : pool) th.join();
        if (failure) std::rethrow_exception(failure);
#endif
    }
    for (const Scratch& s : scratch) st.gemm_seconds += s.gemm_seconds;
    st.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    return st;
}

double window_distance_reference(const PointClouds& a, int i, const PointClouds& b, int j, int window,
                                 PlanarTransform* align_out) {
    if (a.points != b.points) throw InputError("distance grid: the two clips have different point counts");
    if (window < 1 || i < 0 || i + window > a.frames || j - window + 1 < 0 || j >= b.frames)
        throw InputError("distance grid: window pair (" + std::to_string(i) + ", " + std::to_string(j) +
                         ") with window " + std::to_string(window) + " lies outside the clips");
    std::vector<double> p, q, w, wq;
    window_cloud(a, i, window, p, w);
    window_cloud(b, j - window + 1, window, q, wq);
    const int n = window * a.points;
    const PlanarTransform t = align(p.data(), q.data(), w.data(), n);
    if (align_out) *align_out = t;
    return aligned_distance(p.data(), q.data(), w.data(), n, t);
}

}  // namespace mograph
