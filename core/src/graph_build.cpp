#include "mograph/graph_build.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>

#include "mograph/blend.hpp"
#include "mograph/detmath.hpp"
#include "mograph/error.hpp"
#include "mograph/kinematics.hpp"
#include "mograph/params_json.hpp"
#include "mograph/point_clouds.hpp"
#include "mograph/scc.hpp"
#include "grid_engine.hpp"

namespace mograph {

// The stages below are noinline so that build_motion_graph stays a short function that calls
// them: a WASM engine optimizes a function once its loops have run long enough, and one body
// holding every stage's loops was optimized, at great cost, after its only call (wasm/CMakeLists.txt).
namespace {
double seconds_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::string clip_label(const Motion& m, size_t c) {
    return "clip " + std::to_string(c) + " ('" + m.name + "')";
}

void check_clip(const Motion& m, size_t c, const Motion& first) {
    const std::string who = clip_label(m, c);
    if (m.joints() == 0) throw InputError(who + " has no joints");
    if (m.frames() == 0) throw InputError(who + " is empty (no frames)");
    if (m.frames() < 2) throw InputError(who + " has only one frame; a motion graph needs motion");
    if (m.rotation.size() != size_t(m.frames()) * m.joints())
        throw InputError(who + " has " + std::to_string(m.rotation.size()) + " rotations, expected frames x joints");
    if (!m.translation.empty() && m.translation.size() != m.rotation.size())
        throw InputError(who + " has a translation table of the wrong size");
    if (!std::isfinite(m.fps) || m.fps <= 0) throw InputError(who + " has no valid frame rate");
    if (m.joints() != first.joints())
        throw InputError(who + " has " + std::to_string(m.joints()) + " joints but clip 0 ('" + first.name +
                         "') has " + std::to_string(first.joints()) + ": all clips need the same skeleton");
    for (int j = 0; j < m.joints(); ++j)
        if (m.skeleton.joints[j].name != first.skeleton.joints[j].name)
            throw InputError(who + ": joint " + std::to_string(j) + " is '" + m.skeleton.joints[j].name +
                             "' but clip 0 ('" + first.name + "') has '" + first.skeleton.joints[j].name +
                             "': all clips need the same skeleton");
    for (int f = 0; f < m.frames(); ++f) {
        if (!m.root_position[f].allFinite())
            throw InputError(who + ": frame " + std::to_string(f) + ": root position is not a finite number");
        for (int j = 0; j < m.joints(); ++j) {
            if (!m.rot(f, j).coeffs().allFinite())
                throw InputError(who + ": frame " + std::to_string(f) + ": rotation of joint '" +
                                 m.skeleton.joints[j].name + "' is not a finite number");
            if (!m.translation.empty() && !m.translation[size_t(f) * m.joints() + j].allFinite())
                throw InputError(who + ": frame " + std::to_string(f) + ": translation of joint '" +
                                 m.skeleton.joints[j].name + "' is not a finite number");
        }
    }
    for (auto& jt : m.skeleton.joints)
        if (!jt.offset.allFinite()) throw InputError(who + ": offset of joint '" + jt.name + "' is not a finite number");
}
[[gnu::noinline]] void check_inputs(const std::vector<Motion>& input, const GraphParams& params) {
    check_params(params);
    if (input.empty()) throw InputError("graph: no clips given");
    for (size_t c = 0; c < input.size(); ++c) check_clip(input[c], c, input[0]);
}

void check_frame_lengths(int k_window, int k_blend, double fps) {
    if (k_window < 2) throw InputError("graph: the window is shorter than two frames at " + std::to_string(fps) + " fps");
    if (k_blend < 2) throw InputError("graph: the blend is shorter than two frames at " + std::to_string(fps) + " fps");
}

// Stage timings for the report, and a progress tick at each stage's end.
struct StageClock {
    GraphBuildReport& report;
    const Progress& progress;
    std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();
    void end(const char* name) {
        report.stage_seconds.push_back({name, seconds_since(start)});
        if (progress) progress(name, 1.0);
        start = std::chrono::steady_clock::now();
    }
};

// 1. Resample every clip to params.fps (clips already at that rate move in, uncopied); each must
// hold a whole window and blend.
[[gnu::noinline]] std::vector<Motion> resample_clips(std::vector<Motion>& input, double fps, int need, const Progress& progress) {
    std::vector<Motion> out;
    out.reserve(input.size());
    for (size_t c = 0; c < input.size(); ++c) {
        const std::string label = clip_label(input[c], c);
        out.push_back(input[c].fps == fps ? std::move(input[c]) : resample(input[c], fps));
        if (out.back().frames() < need)
            throw InputError(label + " has " + std::to_string(out.back().frames()) + " frames at " +
                             std::to_string(int(fps)) + " fps, fewer than the " + std::to_string(need) +
                             "-frame transition window/blend");
        if (progress) progress("resample", double(c + 1) / double(input.size()));
    }
    return out;
}

// 2. Point clouds (all joints and end sites, weight 1).
[[gnu::noinline]] std::vector<PointClouds> clip_points(const std::vector<Motion>& clips, const Progress& progress) {
    std::vector<PointClouds> clouds;
    for (size_t c = 0; c < clips.size(); ++c) {
        clouds.push_back(motion_points(clips[c]));
        if (progress) progress("points", double(c + 1) / double(clips.size()));
    }
    return clouds;
}

// Selected transitions whose blend fits inside both clips: a[i, i+k-1] into b[j-k+1, j].
[[gnu::noinline]] std::vector<Transition> usable_transitions(const std::vector<Transition>& selected, const std::vector<Motion>& clips,
                                           int k_blend, GraphBuildReport& report) {
    std::vector<Transition> usable;
    usable.reserve(selected.size());
    for (const Transition& t : selected) {
        const int na = clips[t.clip_a].frames(), nb = clips[t.clip_b].frames();
        if (t.frame_a < 0 || t.frame_a + k_blend > na || t.frame_b - k_blend + 1 < 0 || t.frame_b >= nb)
            ++report.transitions_skipped;
        else
            usable.push_back(t);
    }
    return usable;
}

std::string no_transition_reason(const GraphBuildReport& report, const GraphParams& params) {
    if (report.local_minima > 0)
        return "no transition fits: " + std::to_string(report.selected) + " selected, none usable";
    if (params.threshold > 0)
        return "no local minimum of the distance grid is below the threshold " + std::to_string(params.threshold);
    return "the distance grid has no local minimum away from the diagonal";
}

// Nodes: each clip's first and last frame and every transition endpoint, sorted per clip.
struct NodeIndex {
    std::vector<std::vector<int>> frames;  // per clip
    std::vector<int> first;                // per clip: index of its first node
    int of(int clip, int frame) const {
        const auto& v = frames[clip];
        return first[clip] + int(std::lower_bound(v.begin(), v.end(), frame) - v.begin());
    }
};

[[gnu::noinline]] NodeIndex place_nodes(MotionGraph& g, const std::vector<Transition>& usable) {
    NodeIndex ix;
    ix.frames.resize(g.clips.size());
    ix.first.assign(g.clips.size(), 0);
    for (size_t c = 0; c < g.clips.size(); ++c) ix.frames[c] = {0, g.clips[c].frames() - 1};
    for (const Transition& t : usable) {
        ix.frames[t.clip_a].push_back(t.frame_a);
        ix.frames[t.clip_b].push_back(t.frame_b);
    }
    for (size_t c = 0; c < g.clips.size(); ++c) {
        auto& v = ix.frames[c];
        std::sort(v.begin(), v.end());
        v.erase(std::unique(v.begin(), v.end()), v.end());
        ix.first[c] = g.node_count();
        for (int f : v) g.nodes.push_back({int(c), f});
    }
    return ix;
}

// Original pieces: between consecutive nodes of each clip.
[[gnu::noinline]] void add_original_edges(MotionGraph& g, const NodeIndex& ix) {
    const double fps = g.params.fps;
    for (size_t c = 0; c < g.clips.size(); ++c) {
        const Motion& m = g.clips[c];
        const auto& v = ix.frames[c];
        for (size_t n = 0; n + 1 < v.size(); ++n) {
            GraphEdge e;
            e.from = ix.first[c] + int(n);
            e.to = ix.first[c] + int(n) + 1;
            e.kind = EdgeKind::Original;
            e.clip_a = int(c);
            e.a_first = v[n];
            e.a_last = v[n + 1];
            e.frames = e.a_last - e.a_first + 1;
            e.duration = (e.frames - 1) / fps;
            edge_motion(ground_position(m, e.a_first), ground_rotation(m, e.a_first), ground_position(m, e.a_last),
                        ground_rotation(m, e.a_last), e.dx, e.dz, e.dyaw);  // the joint carrying the body
            g.edges.push_back(e);
        }
    }
}

// Transition clips: a[i, i+k-1] blended into the aligned b[j-k+1, j]. Each edge depends on its
// transition only, so workers fill disjoint slots (the same bytes on any number of threads).
[[gnu::noinline]] void add_transition_edges(MotionGraph& g, const NodeIndex& ix, const std::vector<Transition>& usable, int k_blend,
                          int threads, const Progress& progress) {
    const double fps = g.params.fps;
    const size_t first = g.edges.size();
    g.edges.resize(first + usable.size());
    const int workers = std::min(detail::grid_workers(threads), int(std::max<size_t>(1, usable.size() / 4096)));
    detail::run_workers(workers, [&](int w) {
        const size_t lo = usable.size() * size_t(w) / size_t(workers), hi = usable.size() * size_t(w + 1) / size_t(workers);
        for (size_t n = lo; n < hi; ++n) {
            const Transition& t = usable[n];
            const Motion& a = g.clips[t.clip_a];
            const Motion& b = g.clips[t.clip_b];
            GraphEdge& e = g.edges[first + n];
            e.from = ix.of(t.clip_a, t.frame_a);
            e.to = ix.of(t.clip_b, t.frame_b);
            e.kind = EdgeKind::Transition;
            e.clip_a = t.clip_a;
            e.a_first = t.frame_a;
            e.a_last = t.frame_a + k_blend - 1;
            e.clip_b = t.clip_b;
            e.b_first = t.frame_b - k_blend + 1;
            e.b_last = t.frame_b;
            e.frames = k_blend;
            e.duration = (k_blend - 1) / fps;
            e.distance = t.distance;
            e.align = t.align;
            // The played frames start at a[i] exactly (alpha = 1) and end at T b[j] exactly (alpha = 0).
            edge_motion(ground_position(a, e.a_first), ground_rotation(a, e.a_first),
                        t.align.apply(ground_position(b, e.b_last)), t.align.apply(ground_rotation(b, e.b_last)), e.dx,
                        e.dz, e.dyaw);
            if (w == 0 && progress && ((n - lo) % 4096 == 0 || n + 1 == hi)) progress("edges", double(n + 1 - lo) / double(hi - lo));
        }
    });
    if (progress) progress("edges", 1.0);
}

// 4. Nodes at clip ends and transition endpoints, then the edges between them.
void add_edges(MotionGraph& g, const std::vector<Transition>& usable, int k_blend, int threads,
               GraphBuildReport& report, const Progress& progress) {
    const NodeIndex nodes = place_nodes(g, usable);
    g.edges.reserve(size_t(g.node_count()) + usable.size());  // originals: fewer than the nodes
    add_original_edges(g, nodes);
    add_transition_edges(g, nodes, usable, k_blend, threads, progress);
    g.rebuild_adjacency();
    report.nodes_before = g.node_count();
    report.edges_before = g.edge_count();
    report.transition_edges_before = int(usable.size());
}

// 5. Keep the largest strongly connected component (no dead ends) and count what survives.
[[gnu::noinline]] void prune(MotionGraph& g, GraphBuildReport& report) {
    keep_largest_component(g);
    report.nodes_after = g.node_count();
    report.edges_after = g.edge_count();
    std::vector<std::vector<char>> kept(g.clips.size());
    for (size_t c = 0; c < g.clips.size(); ++c) kept[c].assign(g.clips[c].frames(), 0);
    for (const GraphEdge& e : g.edges) {
        if (e.kind == EdgeKind::Transition) { ++report.transition_edges_after; continue; }
        for (int f = e.a_first; f <= e.a_last; ++f) kept[e.clip_a][f] = 1;
    }
    for (auto& v : kept) report.frames_kept += int(std::count(v.begin(), v.end(), 1));
    report.frames_kept_share = report.frames ? double(report.frames_kept) / report.frames : 0;
    if (g.edge_count() == 0) {
        g.nodes.clear();
        g.rebuild_adjacency();
        report.nodes_after = 0;
        report.message = "no cycle: the " + std::to_string(report.transition_edges_before) +
                         " transitions form no strongly connected component with an edge";
    }
}
}  // namespace

TransitionOptions transition_options(const GraphParams& p) {
    TransitionOptions o;
    o.window = frames_at(p.window_seconds, p.fps);
    o.ratio = p.ratio;
    o.threshold = p.threshold;
    o.min_gap = p.min_clip_gap_frames;
    return o;
}


void edge_motion(const Vec3& from_pos, const Quat& from_rot, const Vec3& to_pos, const Quat& to_rot,
                 double& dx, double& dz, double& dyaw) {
    const double h0 = yaw_of(from_rot), h1 = yaw_of(to_rot);
    const double c = det::cos(h0), s = det::sin(h0);
    const double wx = to_pos.x() - from_pos.x(), wz = to_pos.z() - from_pos.z();
    // (dx, dz) = yaw_rotation(h0)^-1 (wx, wz); yaw_rotation(h) maps (x, z) to (c x + s z, -s x + c z).
    dx = c * wx - s * wz;
    dz = s * wx + c * wz;
    dyaw = det::wrap_pi(h1 - h0);
}

MotionGraph build_motion_graph(std::vector<Motion> input, const GraphParams& params,
                               const Progress& progress, GraphBuildReport* report_out, GridPainter* grid,
                               const ShardExchange* shard) {
    const auto t0 = std::chrono::steady_clock::now();
    check_inputs(input, params);
    GraphBuildReport report;
    StageClock clock{report, progress};
    MotionGraph g;
    g.params = params;
    TransitionOptions search_options = transition_options(params);
    search_options.exchange = shard;
    if (shard) search_options.threads = shard->threads;
    report.window_frames = search_options.window;
    report.blend_frames = g.blend_frames();
    check_frame_lengths(report.window_frames, report.blend_frames, params.fps);

    g.clips = resample_clips(input, params.fps, std::max(report.window_frames, report.blend_frames), progress);
    report.clips = int(g.clips.size());
    for (const Motion& m : g.clips) report.frames += m.frames();
    clock.end("resample");
    const std::vector<PointClouds> clouds = clip_points(g.clips, progress);
    clock.end("points");
    // 3. The Eq.1 distance grid, local minima, threshold and ratio: the one grid pass.
    const TransitionSearch search = grid_pass(clouds, search_options, progress, grid);
    report.pairs = search.pairs;
    report.shard_pairs = search.grid.pairs;
    report.sent_bytes = search.sent_bytes;
    report.local_minima = int(search.minima);
    report.selected = int(search.selected.size());
    clock.end("grid");
    // 4. Nodes and edges, 5. the largest strongly connected component.
    const std::vector<Transition> usable = usable_transitions(search.selected, g.clips, report.blend_frames, report);
    if (usable.empty()) {
        report.message = shard && shard->shard.index != 0 ? "shard " + std::to_string(shard->shard.index) +
                                                                 " of a sharded build: rank 0 holds the graph"
                                                           : no_transition_reason(report, params);
        report.stage_seconds.push_back({"edges", 0.0});
        report.stage_seconds.push_back({"scc", 0.0});
    } else {
        // Sharded, the other ranks are done once they have sent: rank 0 uses every core here.
        const int threads = shard && shard->shard.count > 1 ? 0 : search_options.threads;
        add_edges(g, usable, report.blend_frames, threads, report, progress);
        clock.end("edges");
        prune(g, report);
        clock.end("scc");
    }
    report.seconds = seconds_since(t0);
    if (report_out) *report_out = report;
    return g;
}

}  // namespace mograph
