#include "mograph/graph_build.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>

#include "mograph/blend.hpp"
#include "mograph/detmath.hpp"
#include "mograph/error.hpp"
#include "mograph/kinematics.hpp"
#include "mograph/point_clouds.hpp"
#include "mograph/scc.hpp"
#include "mograph/transitions.hpp"

namespace mograph {

namespace {
double seconds_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::string clip_label(const Motion& m, size_t c) {
    return "clip " + std::to_string(c) + " ('" + m.name + "')";
}

void check_params(const GraphParams& p) {
    auto positive = [](double v) { return std::isfinite(v) && v > 0; };
    if (!positive(p.fps)) throw InputError("graph: fps must be a positive number");
    if (!positive(p.window_seconds)) throw InputError("graph: the window must be a positive number of seconds");
    if (!std::isfinite(p.blend_seconds) || p.blend_seconds < 0)
        throw InputError("graph: the blend length must be 0 (= the window) or a positive number of seconds");
    if (!std::isfinite(p.ratio) || p.ratio <= 0 || p.ratio > 1)
        throw InputError("graph: the selection ratio must be in (0, 1]");
    if (!std::isfinite(p.threshold) || p.threshold < 0)
        throw InputError("graph: the threshold must be 0 (none) or a positive distance");
    if (p.min_clip_gap_frames < 0) throw InputError("graph: the minimum same-clip gap must not be negative");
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
}  // namespace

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

MotionGraph build_motion_graph(const std::vector<Motion>& input, const GraphParams& params,
                               const Progress& progress, GraphBuildReport* report_out) {
    GraphBuildReport report;
    auto stage_start = std::chrono::steady_clock::now();
    auto end_stage = [&](const char* name) {
        report.stage_seconds.push_back({name, seconds_since(stage_start)});
        if (progress) progress(name, 1.0);
        stage_start = std::chrono::steady_clock::now();
    };

    check_params(params);
    if (input.empty()) throw InputError("graph: no clips given");
    for (size_t c = 0; c < input.size(); ++c) check_clip(input[c], c, input[0]);

    MotionGraph g;
    g.params = params;
    const int k_window = g.window_frames(), k_blend = g.blend_frames();
    if (k_window < 2) throw InputError("graph: the window is shorter than two frames at " + std::to_string(params.fps) + " fps");
    if (k_blend < 2) throw InputError("graph: the blend is shorter than two frames at " + std::to_string(params.fps) + " fps");
    report.window_frames = k_window;
    report.blend_frames = k_blend;

    // 1. Resample.
    for (size_t c = 0; c < input.size(); ++c) {
        g.clips.push_back(input[c].fps == params.fps ? input[c] : resample(input[c], params.fps));
        const Motion& m = g.clips.back();
        const int need = std::max(k_window, k_blend);
        if (m.frames() < need)
            throw InputError(clip_label(input[c], c) + " has " + std::to_string(m.frames()) + " frames at " +
                             std::to_string(int(params.fps)) + " fps, fewer than the " + std::to_string(need) +
                             "-frame transition window/blend");
        report.frames += m.frames();
        if (progress) progress("resample", double(c + 1) / double(input.size()));
    }
    report.clips = int(g.clips.size());
    end_stage("resample");

    // 2. Point clouds (all joints and end sites, weight 1).
    std::vector<PointClouds> clouds;
    for (size_t c = 0; c < g.clips.size(); ++c) {
        clouds.push_back(motion_points(g.clips[c]));
        if (progress) progress("points", double(c + 1) / double(g.clips.size()));
    }
    end_stage("points");

    // 3. The Eq.1 distance grid, local minima, threshold and ratio.
    TransitionOptions topt;
    topt.window = k_window;
    topt.ratio = params.ratio;
    topt.threshold = params.threshold;
    topt.min_gap = params.min_clip_gap_frames;
    TransitionSearch search = find_transitions(clouds, topt, progress);
    report.pairs = search.pairs;
    report.local_minima = int(search.minima);
    report.selected = int(search.selected.size());
    end_stage("grid");

    // 4. Nodes and edges. A transition (a, i) -> (b, j) blends a[i, i+k-1] into b[j-k+1, j].
    std::vector<Transition> usable;
    for (const Transition& t : search.selected) {
        const int na = g.clips[t.clip_a].frames(), nb = g.clips[t.clip_b].frames();
        if (t.frame_a < 0 || t.frame_a + k_blend > na || t.frame_b - k_blend + 1 < 0 || t.frame_b >= nb) {
            ++report.transitions_skipped;
            continue;
        }
        usable.push_back(t);
    }
    if (usable.empty()) {
        report.message = search.minima == 0
            ? (params.threshold > 0 ? "no local minimum of the distance grid is below the threshold " +
                                          std::to_string(params.threshold)
                                    : std::string("the distance grid has no local minimum away from the diagonal"))
            : "no transition fits: " + std::to_string(report.selected) + " selected, none usable";
        report.stage_seconds.push_back({"edges", 0.0});
        report.stage_seconds.push_back({"scc", 0.0});
        if (report_out) *report_out = report;
        return g;
    }

    std::vector<std::vector<int>> node_frames(g.clips.size());
    for (size_t c = 0; c < g.clips.size(); ++c) node_frames[c] = {0, g.clips[c].frames() - 1};
    for (const Transition& t : usable) {
        node_frames[t.clip_a].push_back(t.frame_a);
        node_frames[t.clip_b].push_back(t.frame_b);
    }
    std::vector<int> first_node(g.clips.size() + 1, 0);
    for (size_t c = 0; c < g.clips.size(); ++c) {
        auto& v = node_frames[c];
        std::sort(v.begin(), v.end());
        v.erase(std::unique(v.begin(), v.end()), v.end());
        first_node[c] = g.node_count();
        for (int f : v) g.nodes.push_back({int(c), f});
    }
    auto node_of = [&](int clip, int frame) {
        const auto& v = node_frames[clip];
        return first_node[clip] + int(std::lower_bound(v.begin(), v.end(), frame) - v.begin());
    };

    const double fps = params.fps;
    for (size_t c = 0; c < g.clips.size(); ++c) {
        const Motion& m = g.clips[c];
        const auto& v = node_frames[c];
        for (size_t n = 0; n + 1 < v.size(); ++n) {
            GraphEdge e;
            e.from = first_node[c] + int(n);
            e.to = first_node[c] + int(n) + 1;
            e.kind = EdgeKind::Original;
            e.clip_a = int(c);
            e.a_first = v[n];
            e.a_last = v[n + 1];
            e.frames = e.a_last - e.a_first + 1;
            e.duration = (e.frames - 1) / fps;
            edge_motion(m.root_position[e.a_first], m.rot(e.a_first, 0), m.root_position[e.a_last],
                        m.rot(e.a_last, 0), e.dx, e.dz, e.dyaw);
            g.edges.push_back(e);
        }
    }
    for (size_t n = 0; n < usable.size(); ++n) {
        const Transition& t = usable[n];
        const Motion& a = g.clips[t.clip_a];
        const Motion& b = g.clips[t.clip_b];
        GraphEdge e;
        e.from = node_of(t.clip_a, t.frame_a);
        e.to = node_of(t.clip_b, t.frame_b);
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
        edge_motion(a.root_position[e.a_first], a.rot(e.a_first, 0), t.align.apply(b.root_position[e.b_last]),
                    t.align.apply(b.rot(e.b_last, 0)), e.dx, e.dz, e.dyaw);
        g.edges.push_back(e);
        if (progress && (n % 256 == 0 || n + 1 == usable.size())) progress("edges", double(n + 1) / usable.size());
    }
    g.rebuild_adjacency();
    report.nodes_before = g.node_count();
    report.edges_before = g.edge_count();
    report.transition_edges_before = int(usable.size());
    end_stage("edges");

    // 5. Keep the largest strongly connected component: no dead ends.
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
    end_stage("scc");
    if (report_out) *report_out = report;
    return g;
}

}  // namespace mograph
