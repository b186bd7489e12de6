#include "mograph/synthesis.hpp"

#include <string>

#include "mograph/blend.hpp"
#include "mograph/detmath.hpp"
#include "mograph/error.hpp"
#include "mograph/kinematics.hpp"
#include "mograph/rng.hpp"

namespace mograph {

namespace {
void check_edge(const MotionGraph& g, int e) {
    if (e < 0 || e >= g.edge_count())
        throw InputError("edge " + std::to_string(e) + " does not exist (the graph has " +
                         std::to_string(g.edge_count()) + " edges)");
}
}  // namespace

Motion edge_clip(const MotionGraph& g, int edge) {
    check_edge(g, edge);
    const GraphEdge& e = g.edges[edge];
    const Motion& a = g.clips.at(e.clip_a);
    if (e.kind == EdgeKind::Transition)
        return blend_transition(a, e.a_first, g.clips.at(e.clip_b), e.b_first, e.frames, e.align);
    if (e.a_first < 0 || e.a_last >= a.frames() || e.a_last < e.a_first)
        throw InputError("edge " + std::to_string(edge) + ": frames outside its clip");
    Motion out;
    out.name = a.name;
    out.format = a.format;
    out.skeleton = a.skeleton;
    out.fps = a.fps;
    out.unit_scale = a.unit_scale;
    out.unit = a.unit;
    const size_t J = size_t(a.joints());
    out.root_position.assign(a.root_position.begin() + e.a_first, a.root_position.begin() + e.a_last + 1);
    out.rotation.assign(a.rotation.begin() + e.a_first * J, a.rotation.begin() + (e.a_last + 1) * J);
    if (!a.translation.empty())
        out.translation.assign(a.translation.begin() + e.a_first * J, a.translation.begin() + (e.a_last + 1) * J);
    return out;
}

PlanarTransform join_transform(const Motion& current, const Motion& next) {
    auto p = forward_kinematics(current, current.frames() - 1);
    auto q = forward_kinematics(next, 0);
    // Work around the ground centroid c of p: T(x) = R (x - c) + t' + c.
    Vec3 c = Vec3::Zero();
    for (auto& v : p) c += v;
    c /= double(p.size());
    c.y() = 0;
    std::vector<double> pd(3 * p.size()), qd(3 * q.size());
    for (size_t i = 0; i < p.size(); ++i)
        for (int k = 0; k < 3; ++k) {
            pd[3 * i + k] = p[i][k] - c[k];
            qd[3 * i + k] = q[i][k] - c[k];
        }
    PlanarTransform local = align(pd.data(), qd.data(), nullptr, int(p.size()));
    PlanarTransform shift_in, shift_out;  // x - c, then + c
    shift_in.x0 = -c.x(); shift_in.z0 = -c.z();
    shift_out.x0 = c.x(); shift_out.z0 = c.z();
    return shift_out.compose(local.compose(shift_in));
}

Motion synthesize(const MotionGraph& g, const std::vector<int>& edge_path, const PlanarTransform& start,
                  SynthesisTrace* trace) {
    if (edge_path.empty()) throw InputError("synthesize: the path has no edges");
    for (size_t n = 0; n < edge_path.size(); ++n) {
        check_edge(g, edge_path[n]);
        if (n > 0 && g.edges[edge_path[n - 1]].to != g.edges[edge_path[n]].from)
            throw InputError("synthesize: path step " + std::to_string(n) + ": edge " +
                             std::to_string(edge_path[n]) + " does not leave the node where edge " +
                             std::to_string(edge_path[n - 1]) + " ends");
    }
    if (trace) *trace = SynthesisTrace{};

    Motion current = edge_clip(g, edge_path[0]);
    Motion out;
    out.name = "synthesized";
    out.format = "synthesized";
    out.skeleton = current.skeleton;
    out.fps = g.params.fps;
    out.unit_scale = current.unit_scale;
    out.unit = current.unit;
    const bool translated = !current.translation.empty();
    const size_t J = size_t(current.joints());

    PlanarTransform world = start;  // current clip's coordinates -> world
    for (size_t n = 0; n < edge_path.size(); ++n) {
        if (n > 0) {
            Motion next = edge_clip(g, edge_path[n]);
            PlanarTransform t = join_transform(current, next);
            if (trace) {  // how far the two poses of the shared frame are apart after aligning
                auto p = forward_kinematics(current, current.frames() - 1);
                auto q = forward_kinematics(next, 0);
                for (size_t j = 0; j < p.size(); ++j)
                    trace->max_join_error = std::max(trace->max_join_error, (t.apply(q[j]) - p[j]).norm());
            }
            world = world.compose(t);
            current = std::move(next);
        }
        if (trace) {
            trace->edge_first_frame.push_back(out.frames() - (n > 0 ? 1 : 0));
            trace->edge_transform.push_back(world);
        }
        for (int f = (n > 0 ? 1 : 0); f < current.frames(); ++f) {  // the shared frame once
            out.root_position.push_back(world.apply(current.root_position[f]));
            out.rotation.push_back(world.apply(current.rot(f, 0)));
            for (size_t j = 1; j < J; ++j) out.rotation.push_back(current.rot(f, int(j)));
            if (translated)
                for (size_t j = 0; j < J; ++j) out.translation.push_back(current.translation[f * J + j]);
        }
    }
    return out;
}

std::vector<int> random_walk(const MotionGraph& g, int steps, uint64_t seed, int start_node) {
    if (steps < 0) throw InputError("random_walk: the number of steps must not be negative");
    if (g.node_count() == 0) throw InputError("random_walk: the graph has no nodes");
    if (start_node < -1 || start_node >= g.node_count())
        throw InputError("random_walk: start node " + std::to_string(start_node) + " does not exist (the graph has " +
                         std::to_string(g.node_count()) + " nodes)");
    std::vector<std::vector<int>> out_local;
    const std::vector<std::vector<int>>* out = &g.out;
    if (int(g.out.size()) != g.node_count()) {  // adjacency not built: build a local one
        out_local.assign(g.nodes.size(), {});
        for (int e = 0; e < g.edge_count(); ++e) out_local[g.edges[e].from].push_back(e);
        out = &out_local;
    }
    Rng rng(seed);
    int node = start_node >= 0 ? start_node : int(rng.below(uint64_t(g.node_count())));
    std::vector<int> path;
    path.reserve(size_t(steps));
    for (int s = 0; s < steps; ++s) {
        const auto& choices = (*out)[node];
        if (choices.empty()) break;
        int e = choices[rng.below(choices.size())];
        path.push_back(e);
        node = g.edges[e].to;
    }
    return path;
}

}  // namespace mograph
