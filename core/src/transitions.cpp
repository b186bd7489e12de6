#include "mograph/transitions.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <mutex>
#include <string>

#include "grid_engine.hpp"
#include "grid_kernel.hpp"
#include "mograph/error.hpp"
#include "mograph/point_clouds.hpp"

namespace mograph {

void tile_local_minima(const GridTile& t, int rows_a, int cols_b, int k, int gap, std::vector<Transition>& out) {
    const int jlo = k - 1, jhi = k - 1 + cols_b;  // columns are window end frames
    const bool same = t.clip_a == t.clip_b;
    for (int i = t.core_i0; i < t.core_i0 + t.core_rows; ++i) {
        const int ilo = std::max(0, i - 1), ihi = std::min(rows_a - 1, i + 1);
        for (int j = t.core_j0; j < t.core_j0 + t.core_cols; ++j) {
            if (same && std::abs(i - (j - k + 1)) < gap) continue;  // trivial: nearly the same frames
            const float v = t.at(i, j);
            bool minimum = true;
            for (int ii = ilo; ii <= ihi && minimum; ++ii)
                for (int jj = std::max(jlo, j - 1); jj <= std::min(jhi - 1, j + 1); ++jj) {
                    if (ii == i && jj == j) continue;
                    const float n = t.at(ii, jj);
                    // total order (distance, i, j): a plateau yields its first entry only
                    if (n < v || (n == v && (ii < i || (ii == i && jj < j)))) {
                        minimum = false;
                        break;
                    }
                }
            if (minimum) {
                Transition tr;
                tr.clip_a = t.clip_a;
                tr.frame_a = i;
                tr.clip_b = t.clip_b;
                tr.frame_b = j;
                tr.distance = v;
                out.push_back(tr);
            }
        }
    }
}

namespace {

// A local minimum by stacked grid position (transitions.hpp). Ordering candidates by
// (distance, row, col) is ordering transitions by (distance, clip_a, frame_a, clip_b, frame_b).
using Candidate = GridMinimum;
bool by_value(const Candidate& x, const Candidate& y) {
    if (x.distance != y.distance) return x.distance < y.distance;
    if (x.row != y.row) return x.row < y.row;
    return x.col < y.col;
}
bool by_position(const Candidate& x, const Candidate& y) { return x.row != y.row ? x.row < y.row : x.col < y.col; }

// Histogram bucket of a distance: its float bits (monotone for d >= 0), coarsened to 7 mantissa
// bits (a bucket spans 0.8 % of its values: beyond what it needs, a second pass keeps only the
// rest of the cut's bucket). The histogram grows (doubling) as larger buckets appear, to 261 KB
// when it holds every finite one. The table of 13-bit buckets was 2 MB zeroed per build: 5 ms of
// the walker's first build in the browser, where that memory is new and memset runs unoptimized.
constexpr int kBucketShift = 16;
constexpr size_t kFiniteBuckets = (size_t(0x7F800000u) >> kBucketShift) + 1;
uint32_t bucket(float d) {
    uint32_t bits;
    std::memcpy(&bits, &d, sizeof bits);
    return bits >> kBucketShift;
}

// The grid's shape: stacked offsets, window, trivial gap, threshold.
struct GridShape {
    std::vector<int> off;  // first stacked row (= column) of each clip; off.back() = all windows
    int k = 0, gap = 0;
    double threshold = 0;
    int clip_of(uint32_t g) const { return int(std::upper_bound(off.begin(), off.end(), int(g)) - off.begin()) - 1; }
    Transition transition(const Candidate& c) const {
        Transition t;
        t.clip_a = clip_of(c.row);
        t.frame_a = int(c.row) - off[t.clip_a];
        t.clip_b = clip_of(c.col);
        t.frame_b = int(c.col) - off[t.clip_b] + k - 1;
        t.distance = c.distance;
        return t;
    }
};

// The rule of tile_local_minima at one entry with possibly missing neighbours (grid borders),
// in both orders: bit 0 by (value, row, column), bit 1 by (value, column, row).
uint8_t border_mask(const GridTile& t, int i, int j, int rows_a, int jlo, int jhi) {
    const float v = t.at(i, j);
    bool by_row = true, by_col = true;
    for (int di = -1; di <= 1; ++di)
        for (int dj = -1; dj <= 1; ++dj) {
            const int ii = i + di, jj = j + dj;
            if ((di == 0 && dj == 0) || ii < 0 || ii >= rows_a || jj < jlo || jj >= jhi) continue;
            const float n = t.at(ii, jj);
            const bool row_earlier = di < 0 || (di == 0 && dj < 0), col_earlier = dj < 0 || (dj == 0 && di < 0);
            by_row = by_row && (row_earlier ? n > v : n >= v);
            by_col = by_col && (col_earlier ? n > v : n >= v);
        }
    return uint8_t(by_row) | uint8_t(uint8_t(by_col) << 1);
}

// Per-worker buffers of the minimum search.
struct MinimaScratch {
    std::vector<uint8_t> mask;
    std::vector<float> inf;  // a row of +infinity standing for the rows outside the grid
    std::vector<Candidate> found;
};

// The local minima of the tile's core (and, with `mirror`, of its transposed tile, from the same
// values by the column-major rule), not trivial, below the threshold, appended to s.found.
[[gnu::noinline]] void tile_candidates(const gridk::Kernel& K, const GridShape& g, const GridTile& t, bool mirror, int rows_a,
                     int cols_b, MinimaScratch& s) {
    const int k = g.k, jlo = k - 1, jhi = k - 1 + cols_b;
    const bool same = t.clip_a == t.clip_b;
    // columns whose both neighbours lie in the grid (and so in the tile, thanks to the halo)
    const int c0 = std::max(t.core_j0, jlo + 1), c1 = std::min(t.core_j0 + t.core_cols, jhi - 1);
    s.inf.assign(size_t(t.cols) + 2, std::numeric_limits<float>::infinity());
    s.mask.resize(size_t(t.core_cols));
    const uint8_t want = mirror ? 3 : 1;
    const int dj = t.core_j0 - t.j0;  // core columns start this far into the stored rows
    for (int i = t.core_i0; i < t.core_i0 + t.core_rows; ++i) {
        // rows of the stored block from the first core column on: mid[x] = D(i, core_j0 + x)
        const float* mid = t.distance + size_t(i - t.i0) * t.cols + dj;
        const float* up = i > 0 ? mid - t.cols : s.inf.data() + 1 + dj;
        const float* dn = i + 1 < rows_a ? mid + t.cols : s.inf.data() + 1 + dj;
        uint8_t* m = s.mask.data();
        const int x0 = c0 - t.core_j0, x1 = c1 - t.core_j0;
        if (x1 > x0) K.minima_row(up + x0, mid + x0, dn + x0, x1 - x0, m + x0);
        for (int x = 0; x < t.core_cols; ++x)
            if (x < x0 || x >= x1) m[x] = border_mask(t, i, t.core_j0 + x, rows_a, jlo, jhi);
        for (int x = 0; x < t.core_cols; ++x) {
            if ((x & 7) == 0 && x + 8 <= t.core_cols) {  // minima are rare: skip 8 empty masks at once
                uint64_t word;
                std::memcpy(&word, m + x, sizeof word);
                if (word == 0) {
                    x += 7;
                    continue;
                }
            }
            const uint8_t bits = m[x] & want;
            if (!bits) continue;
            const int c = t.core_j0 + x - (k - 1);  // window start of the column
            if (same && std::abs(i - c) < g.gap) continue;
            const float d = mid[x];
            if (g.threshold > 0 && !(d < g.threshold)) continue;
            const uint32_t ra = uint32_t(g.off[t.clip_a] + i), cb = uint32_t(g.off[t.clip_b] + c);
            if (bits & 1) s.found.push_back({d, ra, cb});
            if (bits & 2) s.found.push_back({d, uint32_t(g.off[t.clip_b] + c), uint32_t(g.off[t.clip_a] + i)});
        }
    }
}

// The candidates of the selection while the grid streams. Keeps every candidate smaller (by
// value, then position) than `cut`; when more than the budget are kept, it drops the larger half
// and lowers `cut`. Every candidate not kept is larger than every kept one, so the selection is
// exact as long as at least as many are kept as it needs. The histogram over the distance bits
// finds the cut-off for a second pass if not.
class CandidateStore {
public:
    // fixed_budget 0 = automatic; only candidates in buckets <= max_bucket are kept; `seen`, if
    // given, is shown every tile's candidates (under the store's lock).
    CandidateStore(int64_t fixed_budget, double ratio, bool keep_all, uint32_t max_bucket = UINT32_MAX,
                   MinimaVisitor seen = {})
        : fixed_(fixed_budget), ratio_(ratio), keep_all_(keep_all), max_bucket_(max_bucket), seen_(std::move(seen)) {}

    [[gnu::noinline]] void add(std::vector<Candidate>& found) {
        std::lock_guard<std::mutex> lock(mu_);
        if (seen_ && !found.empty()) seen_(found);
        count_ += int64_t(found.size());
        for (const Candidate& c : found) {
            const uint32_t b = bucket(c.distance);
            if (b >= hist_.size()) hist_.resize(std::max(size_t(b) + 1, std::min(kFiniteBuckets, 2 * hist_.size())), 0);
            ++hist_[b];
        }
        if (keep_all_) all_.insert(all_.end(), found.begin(), found.end());
        for (const Candidate& c : found)
            if (bucket(c.distance) <= max_bucket_ && (!cut_set_ || by_value(c, cut_))) kept_.push_back(c);
        found.clear();
        if (int64_t(kept_.size()) > budget()) prune();
    }
    int64_t count() const { return count_; }
    std::vector<Candidate>& kept() { return kept_; }
    std::vector<Candidate>& all() { return all_; }
    // The bucket of the n-th smallest candidate (n >= 1), from the histogram.
    uint32_t bucket_of(int64_t n) const {
        int64_t seen = 0;
        for (size_t b = 0; b < hist_.size(); ++b)
            if ((seen += hist_[b]) >= n) return uint32_t(b);
        return uint32_t(hist_.size() - 1);
    }

private:
    int64_t budget() const {
        if (fixed_ > 0) return fixed_;
        return std::max<int64_t>(int64_t(1) << 20, int64_t(4.0 * ratio_ * double(count_)));
    }
    void prune() {
        const size_t keep = size_t(std::max<int64_t>(1, budget() / 2));
        std::nth_element(kept_.begin(), kept_.begin() + long(keep), kept_.end(), by_value);
        cut_ = kept_[keep];
        cut_set_ = true;
        kept_.resize(keep);
        std::vector<Candidate>(kept_).swap(kept_);  // give the memory back
    }

    const int64_t fixed_;
    const double ratio_;
    const bool keep_all_;
    const uint32_t max_bucket_;
    const MinimaVisitor seen_;
    std::mutex mu_;
    std::vector<int64_t> hist_;
    std::vector<Candidate> kept_, all_;
    Candidate cut_{0, 0, 0};
    bool cut_set_ = false;
    int64_t count_ = 0;
};

// One pass over the grid: every tile's minima into the store, on the workers.
GridStats stream_grid(const std::vector<PointClouds>& clips, const TransitionOptions& o, const GridShape& g,
                      CandidateStore& store, const TileVisitor& also, const Progress& progress) {
    const GridShard shard = o.exchange ? o.exchange->shard : GridShard{};
    const gridk::Kernel& K = gridk::select_kernel();
    std::vector<MinimaScratch> scratch(size_t(detail::grid_workers(o.threads)));
    auto work = [&](const GridTile& t, bool mirror, int w) {
        MinimaScratch& s = scratch[size_t(w)];
        const int rows_a = g.off[t.clip_a + 1] - g.off[t.clip_a], cols_b = g.off[t.clip_b + 1] - g.off[t.clip_b];
        tile_candidates(K, g, t, mirror, rows_a, cols_b, s);
        store.add(s.found);
    };
    return detail::run_grid(clips, g.k, o.tile, /*halo=*/1, o.threads, work, also, progress, shard);
}

// The `count` smallest of the candidates, by position.
std::vector<Candidate> smallest(std::vector<Candidate>& c, size_t count) {
    count = std::min(count, c.size());
    std::nth_element(c.begin(), c.begin() + long(count), c.end(), by_value);
    std::vector<Candidate> best(c.begin(), c.begin() + long(count));
    std::vector<Candidate>().swap(c);
    std::sort(best.begin(), best.end(), by_position);
    return best;
}

// The chosen transitions with their distance and alignment recomputed in double, exactly as
// window_distance_reference does: the same align / aligned_distance template, fed the clips'
// floats directly (it converts each to double exactly as window_cloud does) and the per-point
// weights repeated per frame, so the same bits without gathering. Spread over the workers.
std::vector<Transition> refine(const std::vector<PointClouds>& clips, const GridShape& g,
                               const std::vector<Candidate>& best, int threads) {
    std::vector<Transition> out(best.size());
    const int k = g.k, P = clips[0].points;
    std::vector<float> w(size_t(k) * P, 1.0f);
    for (int f = 0; f < k; ++f)
        for (int p = 0; p < P && !clips[0].weight.empty(); ++p) w[size_t(f) * P + p] = clips[0].weight[p];
    const int workers = int(std::min<size_t>(size_t(detail::grid_workers(threads)), std::max<size_t>(1, best.size() / 256)));
    detail::run_workers(workers, [&](int wk) {
        const size_t lo = best.size() * size_t(wk) / size_t(workers), hi = best.size() * size_t(wk + 1) / size_t(workers);
        for (size_t n = lo; n < hi; ++n) {
            Transition t = g.transition(best[n]);
            const float* p = clips[t.clip_a].frame(t.frame_a);
            const float* q = clips[t.clip_b].frame(t.frame_b - k + 1);
            t.align = align(p, q, w.data(), k * P);
            t.distance = aligned_distance(p, q, w.data(), k * P, t.align);
            out[n] = t;
        }
    });
    return out;
}

// The smallest `count` candidates of the store, with a second grid pass (over the same shard)
// when the store did not keep that many.
std::vector<Candidate> smallest_of_grid(const std::vector<PointClouds>& clips, const TransitionOptions& o,
                                        const GridShape& g, CandidateStore& store, size_t count, int& passes) {
    if (store.kept().size() >= count) return smallest(store.kept(), count);
    CandidateStore again(std::numeric_limits<int64_t>::max(), o.ratio, false, store.bucket_of(int64_t(count)));
    stream_grid(clips, o, g, again, {}, {});
    passes = 2;
    return smallest(again.kept(), count);
}

size_t selection_size(double ratio, int64_t minima) {
    const size_t n = size_t(minima);
    return std::min(n, size_t(std::ceil(ratio * double(n) - 1e-9)));
}

// A sharded build's selection: the `count` smallest of all shards' candidates are among each
// shard's own `count` smallest, so every shard sends those and rank 0 takes the smallest of what
// it gathers: the selection of one process. Candidates travel as raw bytes (12 each): the
// processes of one job share a byte order.
std::vector<Candidate> pooled_selection(const std::vector<PointClouds>& clips, const TransitionOptions& o,
                                        const GridShape& g, CandidateStore& store, TransitionSearch& out) {
    const ShardExchange& x = *o.exchange;
    out.minima = x.sum(store.count());
    out.pairs = x.sum(out.pairs);
    const size_t count = selection_size(o.ratio, out.minima);
    const std::vector<Candidate> mine =
        smallest_of_grid(clips, o, g, store, std::min(count, size_t(store.count())), out.grid_passes);
    std::vector<char> bytes(mine.size() * sizeof(Candidate));
    if (!mine.empty()) std::memcpy(bytes.data(), mine.data(), bytes.size());
    out.sent_bytes = int64_t(bytes.size());
    const std::vector<char> all = x.gather(bytes);
    if (x.shard.index != 0) return {};
    std::vector<Candidate> pooled(all.size() / sizeof(Candidate));
    if (!pooled.empty()) std::memcpy(pooled.data(), all.data(), pooled.size() * sizeof(Candidate));
    return smallest(pooled, count);
}

void check_options(const std::vector<PointClouds>& clips, const TransitionOptions& o) {
    if (!(o.ratio > 0.0 && o.ratio <= 1.0))
        throw InputError("transitions: the selection ratio must be in (0, 1] (got " + std::to_string(o.ratio) + ")");
    if (!std::isfinite(o.threshold) || o.threshold < 0)
        throw InputError("transitions: the threshold must be a finite number >= 0 (0 = no threshold)");
    if (o.min_gap < 0) throw InputError("transitions: min_gap must not be negative");
    if (o.max_candidates < 0) throw InputError("transitions: max_candidates must not be negative");
    if (o.exchange && o.keep_minima)
        throw InputError("transitions: a sharded build cannot list every local minimum (keep_minima)");
    if (o.exchange && (!o.exchange->sum || !o.exchange->gather))
        throw InputError("transitions: a sharded build needs both exchange functions");
    check_clips(clips, o.window);
    int64_t windows = 0;
    for (const PointClouds& c : clips) windows += c.frames - o.window + 1;
    if (windows >= int64_t(1) << 31) throw InputError("transitions: more than 2^31 windows in all clips together");
}

}  // namespace

TransitionSearch find_transitions(const std::vector<PointClouds>& clips, const TransitionOptions& o,
                                  const Progress& progress, const TileVisitor& also, const MinimaVisitor& minima) {
    const auto t0 = std::chrono::steady_clock::now();
    check_options(clips, o);
    GridShape g;
    g.k = o.window;
    g.gap = o.min_gap > 0 ? o.min_gap : o.window;
    g.threshold = o.threshold;
    g.off = {0};
    for (const PointClouds& c : clips) g.off.push_back(g.off.back() + (c.frames - o.window + 1));

    TransitionSearch out;
    CandidateStore store(o.max_candidates, o.ratio, o.keep_minima, UINT32_MAX, minima);
    out.grid = stream_grid(clips, o, g, store, also, progress);
    out.pairs = out.grid.pairs;
    std::vector<Candidate> best;
    if (o.exchange) {
        best = pooled_selection(clips, o, g, store, out);
    } else {
        out.minima = store.count();
        best = smallest_of_grid(clips, o, g, store, selection_size(o.ratio, out.minima), out.grid_passes);
    }
    // Sharded: the other ranks are done once they have sent, so rank 0 refines on every core.
    out.selected = refine(clips, g, best, o.exchange && o.exchange->shard.count > 1 ? 0 : o.threads);
    if (o.keep_minima) {
        std::vector<Candidate>& all = store.all();
        std::sort(all.begin(), all.end(), by_position);
        out.local_minima.reserve(all.size());
        for (const Candidate& c : all) out.local_minima.push_back(g.transition(c));
    }
    if (progress) progress("transitions", 1.0);
    out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return out;
}

}  // namespace mograph
