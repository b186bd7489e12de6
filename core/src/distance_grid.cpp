#include "mograph/distance_grid.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <string>

#include "grid_engine.hpp"
#include "grid_kernel.hpp"
#include "mograph/error.hpp"
#include "mograph/point_clouds.hpp"

namespace mograph {
namespace {

using Clock = std::chrono::steady_clock;
using gridk::kPanel;

// A full tile's product dimension (tile + 2 halo + k - 1 frames) is grown to a multiple of kPad,
// the same on every target, so tiles have the same bounds everywhere (the distances would not
// change, but the tiles a visitor sees would).
constexpr int kPad = 16;
int padded(int n) { return (n + kPad - 1) / kPad * kPad; }

// Per-frame features of one clip (see distance_grid.hpp for the algebra).
struct ClipFeatures {
    int frames = 0, windows = 0;
    std::vector<float> fx, fz, fy;  // frames x P: sqrt(w) x~, sqrt(w) z~ (centred on the frame's
                                    // ground centroid), sqrt(w) (y - mu_p)
    std::vector<double> cx, cz;     // frame centroids on the ground, times sqrt(w1)
    std::vector<double> s;          // per window start: centred squared norm of the window (SA)
    std::vector<double> mx, mz;     // per window start: mean of the frame centroids, times sqrt(k w1)
};

struct Features {
    int k = 0, points = 0;
    double w1 = 0;  // sum of point weights (one frame)
    std::vector<ClipFeatures> clips;
};

// Per point: weight, its square root; and a fixed height per point (its mean over all frames),
// which keeps the y features small and cancels in y - y'.
void point_constants(const std::vector<PointClouds>& clips, std::vector<double>& w, std::vector<double>& sw,
                     std::vector<double>& mu) {
    const int P = clips[0].points;
    w.assign(P, 1.0);
    sw.assign(P, 1.0);
    mu.assign(P, 0.0);
    for (int p = 0; p < P; ++p) {
        if (!clips[0].weight.empty()) w[p] = double(clips[0].weight[p]);
        sw[p] = std::sqrt(w[p]);
    }
    double count = 0;
    for (const PointClouds& c : clips) {
        for (int f = 0; f < c.frames; ++f)
            for (int p = 0; p < P; ++p) mu[p] += c.frame(f)[3 * p + 1];
        count += c.frames;
    }
    for (double& m : mu) m /= count;
}

// Per window start: SA (centred squared norm) and the scaled mean centroid.
void window_terms(ClipFeatures& cf, const std::vector<double>& s_frame, int k, double w1) {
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
        cf.s[i] = s + w1 * spread;
        // scaled so that mA . mB below is k * w1 * (mean centroid A) . (mean centroid B)
        cf.mx[i] = mx * std::sqrt(k * w1);
        cf.mz[i] = mz * std::sqrt(k * w1);
    }
    // scaled so that the window sums give w1 * sum_m c_u . c_v directly
    for (int f = 0; f < cf.frames; ++f) {
        cf.cx[f] *= std::sqrt(w1);
        cf.cz[f] *= std::sqrt(w1);
    }
}

ClipFeatures clip_features(const PointClouds& c, int k, double w1, const std::vector<double>& w,
                           const std::vector<double>& sw, const std::vector<double>& mu) {
    const int P = c.points;
    ClipFeatures cf;
    cf.frames = c.frames;
    cf.windows = c.frames - k + 1;
    cf.fx.resize(size_t(c.frames) * P);
    cf.fz.resize(size_t(c.frames) * P);
    cf.fy.resize(size_t(c.frames) * P);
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
        const double cx = sx / w1, cz = sz / w1;
        cf.cx[f] = cx;
        cf.cz[f] = cz;
        double s = 0;
        for (int p = 0; p < P; ++p) {
            const size_t q = size_t(f) * P + p;
            cf.fx[q] = float(sw[p] * (x[3 * p] - cx));
            cf.fz[q] = float(sw[p] * (x[3 * p + 2] - cz));
            cf.fy[q] = float(sw[p] * (x[3 * p + 1] - mu[p]));
            s += double(cf.fx[q]) * cf.fx[q] + double(cf.fz[q]) * cf.fz[q] + double(cf.fy[q]) * cf.fy[q];
        }
        s_frame[f] = s;
    }
    window_terms(cf, s_frame, k, w1);
    return cf;
}

Features make_features(const std::vector<PointClouds>& clips, int k) {
    Features F;
    F.k = k;
    F.points = clips[0].points;
    std::vector<double> w, sw, mu;
    point_constants(clips, w, sw, mu);
    for (double x : w) F.w1 += x;
    for (const PointClouds& c : clips) F.clips.push_back(clip_features(c, k, F.w1, w, sw, mu));
    return F;
}

struct Task {
    int a = 0, b = 0;
    int i0 = 0, rows = 0, j0 = 0, cols = 0;      // stored block (with halo)
    int ci0 = 0, crows = 0, cj0 = 0, ccols = 0;  // core block
    bool mirror = false;                         // also stands for the transposed tile
};

// The tiles of the upper half, in task order (grid_engine.hpp).
std::vector<Task> make_tasks(const std::vector<PointClouds>& clips, int k, int tile, int halo) {
    std::vector<Task> tasks;
    const int n = int(clips.size());
    for (int a = 0; a < n; ++a)
        for (int b = a; b < n; ++b) {
            const int rows = clips[a].frames - k + 1, cols = clips[b].frames - k + 1;
            const int jfirst = k - 1;  // column index j is the window's last frame
            for (int r = 0; r < rows; r += tile)
                for (int c = (a == b ? r : 0); c < cols; c += tile) {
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
                    t.mirror = !(a == b && r == c);
                    tasks.push_back(t);
                }
        }
    return tasks;
}

// Buffers of one worker. The products are made for a strip of rows at a time (plus the k - 1
// rows the window sums reach below it), so they stay in cache.
struct Scratch {
    std::vector<float> arows, bpanels;   // packed operands
    std::vector<float> G, H, Y;          // strip x ld frame products
    std::vector<double> Qd, Qc;          // strip x cols centroid sums, and the row above the strip
    std::vector<double> qd_above, qc_above;
    std::vector<double> first_d, first_c, next_d, next_c;  // the first row's chains
    std::vector<float> gw, hw, yw;       // window sums of one row chunk
    std::vector<float> tile, mirror;     // the distances of the tile and of its transpose
    double gemm_seconds = 0;
};

int strip_rows(int k) { return std::max(32, k); }
constexpr int kChunk = 64;   // columns of distances made together
constexpr int kAnchor = 16;  // the centroid running sums restart every kAnchor steps

// Centroid sums of window pair (i, c) (window starts in clips a and b): Q = sum_m of the frame
// pair terms (A.c[i+m], B.c[c+m]). Along each diagonal they run as (q - old) + new and restart
// with a direct sum where min(i, c) is a multiple of kAnchor, so every value is one function of
// (i, c) whatever the tile, and Q(c, i) = Q(i, c) bit for bit (the cross sum flips sign exactly)
// for a clip against itself. The expressions are the kernel's (centroid_*_row), term for term.
struct CentroidSums {
    const ClipFeatures& A;
    const ClipFeatures& B;
    int k;
    void direct(int i, int c, double& d, double& x) const {
        d = x = 0.0;
        for (int m = 0; m < k; ++m) {
            const double ax = A.cx[i + m], az = A.cz[i + m], bx = B.cx[c + m], bz = B.cz[c + m];
            d += ax * bx + az * bz;
            x += ax * bz - bx * az;
        }
    }
    void step(int i, int c, double& d, double& x) const {  // from (i - 1, c - 1) to (i, c)
        const double ox = A.cx[i - 1], oz = A.cz[i - 1], nx = A.cx[i + k - 1], nz = A.cz[i + k - 1];
        const double box = B.cx[c - 1], boz = B.cz[c - 1], bnx = B.cx[c + k - 1], bnz = B.cz[c + k - 1];
        d = (d - (ox * box + oz * boz)) + (nx * bnx + nz * bnz);
        x = (x - (ox * boz - box * oz)) + (nx * bnz - bnx * nz);
    }
    void canonical(int i, int c, double& d, double& x) const {
        const int back = std::min(i, c) % kAnchor;
        direct(i - back, c - back, d, x);
        for (int t = back - 1; t >= 0; --t) step(i - t, c - t, d, x);
    }
};

// The tile's first row i (columns v0 .. v0+C-1): the sums Q.canonical gives, but for all columns
// c >= i at once: their chains start together at the anchor row, shifted left by i % kAnchor, and
// step down together (the kernel's rows, with the pointers shifted so the column stays fixed).
void first_row_centroids(const gridk::Kernel& K, const CentroidSums& Q, Scratch& s, int i, int v0, int C, double* qd,
                         double* qc) {
    const int k = Q.k, x0 = std::clamp(i - v0, 0, C), n = C - x0, back = i % kAnchor, ia = i - back;
    for (int x = 0; x < x0; ++x) Q.canonical(i, v0 + x, qd[x], qc[x]);  // columns c < i (rare)
    if (n == 0) return;
    for (auto* v : {&s.first_d, &s.first_c, &s.next_d, &s.next_c}) v->resize(size_t(n) + 1);
    double *od = s.first_d.data() + 1, *oc = s.first_c.data() + 1;  // one slot before each row
    const int b0 = v0 + x0 - back;  // the chains' first columns, at the anchor row
    K.centroid_direct_row(k, Q.A.cx.data() + ia, Q.A.cz.data() + ia, Q.B.cx.data() + b0, Q.B.cz.data() + b0, n, od, oc);
    for (int t = 1; t <= back; ++t) {
        K.centroid_step_row(k, Q.A.cx.data() + ia + t, Q.A.cz.data() + ia + t, Q.B.cx.data() + b0 + t - 1,
                            Q.B.cz.data() + b0 + t - 1, n + 1, od, oc, s.next_d.data(), s.next_c.data());
        s.first_d.swap(s.next_d);
        s.first_c.swap(s.next_c);
        od = s.first_d.data() + 1;
        oc = s.first_c.data() + 1;
    }
    std::copy(od, od + n, qd + x0);
    std::copy(oc, oc + n, qc + x0);
}

// The tile's passes below are noinline: inlined, they made run_grid's task one 6.5 KB function
// whose loops spent V8's tier-up budget, and optimizing it took 40-75 ms of a background core
// during the first build in the browser. Apart, each hot loop is a small function to optimize.

// Centroid sums of the strip's rows (tile rows r0 .. r0+rs-1) into s.Qd, s.Qc (rs x C): each row
// steps from the row above where it can (kernel, vectorised) and is fixed up where a sum restarts.
[[gnu::noinline]] void strip_centroids(const gridk::Kernel& K, const CentroidSums& Q, const Task& t, Scratch& s, int r0, int rs) {
    const int k = Q.k, C = t.cols, v0 = t.j0 - k + 1;
    for (int r = r0; r < r0 + rs; ++r) {
        const int i = t.i0 + r;
        double* qd = s.Qd.data() + size_t(r - r0) * C;
        double* qc = s.Qc.data() + size_t(r - r0) * C;
        if (r == 0) {
            first_row_centroids(K, Q, s, i, v0, C, qd, qc);
            continue;
        }
        const double* pd = r == r0 ? s.qd_above.data() : qd - C;
        const double* pc = r == r0 ? s.qc_above.data() : qc - C;
        K.centroid_step_row(k, Q.A.cx.data() + i, Q.A.cz.data() + i, Q.B.cx.data() + v0, Q.B.cz.data() + v0, C, pd, pc,
                            qd, qc);
        Q.canonical(i, v0, qd[0], qc[0]);
        if (i % kAnchor == 0 && i < v0 + C) {  // columns c >= i restart at this row
            const int from = std::max(0, i - v0);
            K.centroid_direct_row(k, Q.A.cx.data() + i, Q.A.cz.data() + i, Q.B.cx.data() + v0 + from,
                                  Q.B.cz.data() + v0 + from, C - from, qd + from, qc + from);
        }
        for (int c = ((v0 + kAnchor - 1) / kAnchor) * kAnchor; c < std::min(i, v0 + C); c += kAnchor)
            Q.direct(i, c, qd[c - v0], qc[c - v0]);  // columns c < i restart where c is an anchor
    }
    s.qd_above.assign(s.Qd.begin() + long(rs - 1) * C, s.Qd.begin() + long(rs) * C);
    s.qc_above.assign(s.Qc.begin() + long(rs - 1) * C, s.Qc.begin() + long(rs) * C);
}

// Frame products of strip buffer rows [from, to), i.e. frame rows u + from .. u + to - 1.
[[gnu::noinline]] void strip_products(const gridk::Kernel& K, const Features& F, const Task& t, Scratch& s, int u, int from, int to,
                    size_t ld) {
    const int P = F.points;
    const size_t o = size_t(from) * ld;
    const auto g0 = Clock::now();
    K.products(s.arows.data() + size_t(u - t.i0 + from) * 3 * P, to - from, s.bpanels.data(), int(ld / kPanel), P,
               s.G.data() + o, s.H.data() + o, s.Y.data() + o, ld);
    s.gemm_seconds += std::chrono::duration<double>(Clock::now() - g0).count();
}

// Moves the last `n` of `used` strip rows to the top (they are the next strip's first rows).
void keep_rows(Scratch& s, int used, int n, size_t ld) {
    const size_t from = size_t(used - n) * ld, len = size_t(n) * ld;
    for (auto* v : {&s.G, &s.H, &s.Y}) std::memmove(v->data(), v->data() + from, len * sizeof(float));
}

void prepare_scratch(const Features& F, const Task& t, Scratch& s, int nu, int nv, size_t ld) {
    const int P = F.points, k = F.k;
    const ClipFeatures& A = F.clips[t.a];
    const ClipFeatures& B = F.clips[t.b];
    const size_t S = size_t(strip_rows(k));
    s.arows.resize(size_t(nu) * 3 * P);
    s.bpanels.resize(ld * 3 * P);
    gridk::pack_rows(A.fx.data(), A.fz.data(), A.fy.data(), P, t.i0, nu, s.arows.data());
    gridk::pack_columns(B.fx.data(), B.fz.data(), B.fy.data(), P, t.j0 - k + 1, nv, s.bpanels.data());
    for (auto* v : {&s.G, &s.H, &s.Y}) v->resize((S + size_t(k) - 1) * ld);
    for (auto* v : {&s.Qd, &s.Qc}) v->resize(S * size_t(t.cols));
    for (auto* v : {&s.gw, &s.hw, &s.yw}) v->resize(size_t(kChunk));
}

// Window sums and residuals of the strip's rows, column chunk by column chunk (rows inner, so
// the k rows a window sum reads stay in L1 from one row to the next).
[[gnu::noinline]] void strip_distances(const gridk::Kernel& K, const Features& F, const Task& t, Scratch& s, int r0, int rs,
                     size_t ld, float* out) {
    const int k = F.k, C = t.cols, v0 = t.j0 - k + 1;
    const ClipFeatures& A = F.clips[t.a];
    const ClipFeatures& B = F.clips[t.b];
    for (int c0 = 0; c0 < C; c0 += kChunk) {
        const int cn = std::min(kChunk, C - c0), vc = v0 + c0;
        for (int r = 0; r < rs; ++r) {
            const size_t o = size_t(r) * ld + size_t(c0), oq = size_t(r) * C + size_t(c0);
            K.diagonal_sum(s.G.data() + o, ld, k, cn, s.gw.data());
            K.diagonal_sum(s.H.data() + o, ld, k, cn, s.hw.data());
            K.diagonal_sum(s.Y.data() + o, ld, k, cn, s.yw.data());
            const int wa = t.i0 + r0 + r;  // window start in clip a
            K.residual_row(cn, A.s[wa], A.mx[wa], A.mz[wa], B.s.data() + vc, B.mx.data() + vc, B.mz.data() + vc,
                           s.Qd.data() + oq, s.Qc.data() + oq, s.gw.data(), s.hw.data(), s.yw.data(),
                           out + size_t(r0 + r) * C + c0);
        }
    }
}

// The distances of one stored block into out (rows x cols, row-major).
[[gnu::noinline]] void compute_tile(const gridk::Kernel& K, const Features& F, const Task& t, Scratch& s, float* out) {
    const int k = F.k, R = t.rows;
    const int nu = R + k - 1, nv = t.cols + k - 1;
    const size_t ld = size_t((nv + kPanel - 1) / kPanel) * kPanel;
    prepare_scratch(F, t, s, nu, nv, ld);
    const CentroidSums Q{F.clips[t.a], F.clips[t.b], k};
    const int S = strip_rows(k);
    for (int r0 = 0; r0 < R; r0 += S) {
        const int rs = std::min(S, R - r0), need = rs + k - 1;
        int have = 0;
        if (r0 > 0) {  // the previous strip filled S + k - 1 rows; its last k - 1 start this one
            keep_rows(s, S + k - 1, k - 1, ld);
            have = k - 1;
        }
        strip_products(K, F, t, s, t.i0 + r0, have, need, ld);
        strip_centroids(K, Q, t, s, r0, rs);
        strip_distances(K, F, t, s, r0, rs, ld, out);
    }
}

GridTile tile_view(const Task& t, const float* d) {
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
    g.distance = d;
    return g;
}

// The transposed tile: clip b's windows (rows, by start frame) against clip a's (columns, by end frame).
GridTile mirror_view(const Task& t, int k, const float* d) {
    GridTile g;
    g.clip_a = t.b;
    g.clip_b = t.a;
    g.i0 = t.j0 - (k - 1);
    g.rows = t.cols;
    g.j0 = t.i0 + (k - 1);
    g.cols = t.rows;
    g.core_i0 = t.cj0 - (k - 1);
    g.core_rows = t.ccols;
    g.core_j0 = t.ci0 + (k - 1);
    g.core_cols = t.crows;
    g.distance = d;
    return g;
}

// The tasks of one shard: task q goes to the shard its cost's midpoint falls in, so each shard
// gets a contiguous run of about total / count of the work.
std::vector<Task> shard_tasks(std::vector<Task> tasks, const GridShard& shard) {
    if (shard.count < 1 || shard.index < 0 || shard.index >= shard.count)
        throw InputError("distance grid: shard " + std::to_string(shard.index) + " of " + std::to_string(shard.count) +
                         " does not exist");
    if (shard.count == 1) return tasks;
    double total = 0;
    for (const Task& t : tasks) total += double(t.rows) * double(t.cols);
    std::vector<Task> mine;
    double before = 0;
    for (const Task& t : tasks) {
        const double cost = double(t.rows) * double(t.cols);
        const int owner = std::min(shard.count - 1, int((before + cost / 2) / total * shard.count));
        if (owner == shard.index) mine.push_back(t);
        before += cost;
    }
    return mine;
}

[[gnu::noinline]] void transpose(const float* in, int rows, int cols, float* out) {
    constexpr int B = 16;
    for (int r0 = 0; r0 < rows; r0 += B)
        for (int c0 = 0; c0 < cols; c0 += B)
            for (int r = r0; r < std::min(rows, r0 + B); ++r)
                for (int c = c0; c < std::min(cols, c0 + B); ++c) out[size_t(c) * rows + r] = in[size_t(r) * cols + c];
}

}  // namespace

namespace detail {

GridStats run_grid(const std::vector<PointClouds>& clips, int window, int tile, int halo, int threads,
                   const WorkerVisit& work, const TileVisitor& ordered, const Progress& progress,
                   const GridShard& shard) {
    const auto t0 = Clock::now();
    check_clips(clips, window);
    if (tile < 1) throw InputError("distance grid: the tile size must be at least 1");
    if (halo < 0) throw InputError("distance grid: the halo must not be negative");
    const gridk::Kernel& K = gridk::select_kernel();
    const Features F = make_features(clips, window);
    // A full tile's products have tile + 2 halo + k - 1 rows, padded to kPad: grow the tile to
    // fill the padding instead of wasting it.
    const int gemm_rows = padded(tile + 2 * halo + window - 1);
    tile = gemm_rows - 2 * halo - (window - 1);
    const std::vector<Task> tasks = shard_tasks(make_tasks(clips, window, tile, halo), shard);
    const int n = std::min<int>(grid_workers(threads), int(std::max<size_t>(1, tasks.size())));

    std::vector<Scratch> scratch(n);
    // With an ordered visitor, finished tiles wait in a ring of slots until their turn.
    const size_t S = ordered ? 2 * size_t(n) : 0;
    std::vector<Scratch> slots(S);
    auto compute = [&](size_t q, int w) {
        const Task& t = tasks[q];
        Scratch& s = scratch[w];
        Scratch& dst = ordered ? slots[q % S] : s;
        dst.tile.resize(size_t(t.rows) * t.cols);
        compute_tile(K, F, t, s, dst.tile.data());
        if (work) work(tile_view(t, dst.tile.data()), t.mirror, w);
        if (ordered && t.mirror) {
            dst.mirror.resize(dst.tile.size());
            transpose(dst.tile.data(), t.rows, t.cols, dst.mirror.data());
        }
    };
    auto visit = [&](size_t q) {
        const Task& t = tasks[q];
        ordered(tile_view(t, slots[q % S].tile.data()));
        if (t.mirror) ordered(mirror_view(t, window, slots[q % S].mirror.data()));
    };
    run_tasks(tasks.size(), n, S, compute, ordered ? std::function<void(size_t)>(visit) : nullptr, progress);
    GridStats st;
    for (const Task& t : tasks) {
        const int64_t pairs = int64_t(t.crows) * t.ccols;
        st.pairs += t.mirror ? 2 * pairs : pairs;
        const double cols = double((t.cols + window - 1 + kPanel - 1) / kPanel * kPanel);
        st.gemm_flops += 2.0 * (t.rows + window - 1) * cols * (5.0 * F.points);
    }
    for (const Scratch& s : scratch) st.gemm_seconds += s.gemm_seconds;
    st.threads = n;
    st.tile = tile;
    st.gemm_rows = gemm_rows;
    st.tasks = int64_t(tasks.size());
    st.kernel = K.name;
    st.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    return st;
}

}  // namespace detail

GridStats for_each_grid_tile(const std::vector<PointClouds>& clips, int window, int tile, const TileVisitor& visit,
                             const Progress& progress, int halo, int threads) {
    return detail::run_grid(clips, window, tile, halo, threads, {}, visit, progress);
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
