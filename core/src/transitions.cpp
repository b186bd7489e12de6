#include "mograph/transitions.hpp"

#include <algorithm>
#include <cstdint>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <string>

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
bool by_indices(const Transition& x, const Transition& y) {
    if (x.clip_a != y.clip_a) return x.clip_a < y.clip_a;
    if (x.frame_a != y.frame_a) return x.frame_a < y.frame_a;
    if (x.clip_b != y.clip_b) return x.clip_b < y.clip_b;
    return x.frame_b < y.frame_b;
}
bool by_distance(const Transition& x, const Transition& y) {
    if (x.distance != y.distance) return x.distance < y.distance;
    return by_indices(x, y);
}
}  // namespace

TransitionSearch find_transitions(const std::vector<PointClouds>& clips, const TransitionOptions& o,
                                  const Progress& progress, const TileVisitor& also) {
    const auto t0 = std::chrono::steady_clock::now();
    if (!(o.ratio > 0.0 && o.ratio <= 1.0))
        throw InputError("transitions: the selection ratio must be in (0, 1] (got " + std::to_string(o.ratio) + ")");
    if (!std::isfinite(o.threshold) || o.threshold < 0)
        throw InputError("transitions: the threshold must be a finite number >= 0 (0 = no threshold)");
    if (o.min_gap < 0) throw InputError("transitions: min_gap must not be negative");
    check_clips(clips, o.window);
    const int k = o.window;
    const int gap = o.min_gap > 0 ? o.min_gap : k;

    TransitionSearch out;
    // Compact candidates while streaming (a long clip has millions of local minima).
    struct Candidate {
        float distance;
        int clip_a, frame_a, clip_b, frame_b;
    };
    std::vector<Candidate> found;
    std::vector<Transition> tile_minima;
    out.grid = for_each_grid_tile(clips, k, o.tile, [&](const GridTile& t) {
        if (also) also(t);
        tile_minima.clear();
        tile_local_minima(t, clips[t.clip_a].frames - k + 1, clips[t.clip_b].frames - k + 1, k, gap, tile_minima);
        for (const Transition& x : tile_minima)
            if (o.threshold <= 0 || x.distance < o.threshold)
                found.push_back({float(x.distance), x.clip_a, x.frame_a, x.clip_b, x.frame_b});
    }, progress, /*halo=*/1, o.threads);
    out.pairs = out.grid.pairs;

    auto to_transition = [](const Candidate& c) {
        Transition t;
        t.clip_a = c.clip_a;
        t.frame_a = c.frame_a;
        t.clip_b = c.clip_b;
        t.frame_b = c.frame_b;
        t.distance = c.distance;
        return t;
    };
    // The best ceil(ratio * n) by grid distance (indices break ties), then their exact distance
    // and alignment from the double-precision reference.
    const size_t n = found.size();
    const size_t count = std::min(n, size_t(std::ceil(o.ratio * double(n) - 1e-9)));
    std::vector<uint32_t> order(n);
    for (size_t q = 0; q < n; ++q) order[q] = uint32_t(q);
    std::nth_element(order.begin(), order.begin() + long(count), order.end(), [&](uint32_t x, uint32_t y) {
        return by_distance(to_transition(found[x]), to_transition(found[y]));
    });
    std::vector<Transition> best;
    best.reserve(count);
    for (size_t q = 0; q < count; ++q) best.push_back(to_transition(found[order[q]]));
    std::vector<uint32_t>().swap(order);
    for (Transition& t : best)
        t.distance = window_distance_reference(clips[t.clip_a], t.frame_a, clips[t.clip_b], t.frame_b, k, &t.align);
    std::sort(best.begin(), best.end(), by_indices);
    out.local_minima.reserve(n);
    for (const Candidate& c : found) out.local_minima.push_back(to_transition(c));
    std::vector<Candidate>().swap(found);
    std::sort(out.local_minima.begin(), out.local_minima.end(), by_indices);
    out.selected = std::move(best);
    if (progress) progress("transitions", 1.0);
    out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return out;
}

}  // namespace mograph
