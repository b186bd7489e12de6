#include "mograph/rollout.hpp"

#include <cmath>
#include <map>

#include "mograph/detmath.hpp"
#include "mograph/error.hpp"
#include "mograph/kinematics.hpp"
#include "mograph/rng.hpp"
#include "mograph/synthesis.hpp"

namespace mograph {

double angle_difference(double a, double b) { return det::wrap_pi(b - a); }

namespace {

const double kCourseAnchorCos = 0.8660254037844386;  // cos 30 deg

void check_rollout(const Environment& env, const Policy& pol, const Schedule& replay, const RolloutOptions& opt) {
    const MotionGraph& g = env.graph();
    check_policy_matches(pol, g);
    if (pol.mode != env.options().mode)
        throw InputError(std::string("the policy is a ") + mode_name(pol.mode) + "-mode policy but the environment is in " +
                         mode_name(env.options().mode) + " mode");
    if (pol.mode == StateMode::Relative && pol.bins != env.bins())
        throw InputError("the policy has " + std::to_string(pol.bins) + " bins, the environment " + std::to_string(env.bins()));
    if (replay.segments.empty()) throw InputError("the replay schedule has no segments");
    for (const auto& s : replay.segments)
        if (s.unit == SegmentUnit::Episodes) throw InputError("a replay schedule counts steps or seconds, not episodes");
    if (opt.start_node < 0 || opt.start_node >= g.node_count())
        throw InputError("start node " + std::to_string(opt.start_node) + " is outside the graph (0.." +
                         std::to_string(g.node_count() - 1) + ")");
    if (!(opt.epsilon >= 0 && opt.epsilon <= 1)) throw InputError("epsilon must be in [0, 1]");
    if (!(opt.course_lookahead >= 0) || !std::isfinite(opt.course_lookahead))
        throw InputError("course lookahead must be a distance >= 0 (metres)");
}

// Paper mode: the direction index of each segment among the policy's directions.
std::vector<int> paper_contexts(const Policy& pol, const Schedule& replay) {
    std::vector<int> seg_ctx(replay.segments.size(), 0);
    if (pol.mode != StateMode::Paper) return seg_ctx;
    Schedule trained;
    for (double a : pol.directions) trained.segments.push_back({1, SegmentUnit::Episodes, a, direction_label(a)});
    for (size_t i = 0; i < replay.segments.size(); ++i) {
        int k = trained.direction_index(replay.segments[i].angle);
        if (k < 0) {
            std::string list;
            for (double a : pol.directions) list += (list.empty() ? "" : ", ") + direction_label(a);
            throw InputError("direction " + replay.segments[i].label +
                             " is not one this paper-mode policy was trained for (" + list +
                             "); train with it, or use a relative-mode policy for any direction");
        }
        seg_ctx[i] = k;
    }
    return seg_ctx;
}

// The greedy edge out of `node` for world target theta. Relative mode: from the course's origin
// (x0, z0) the direction toward the point `lookahead` metres ahead on the course.
int greedy_choice(const Environment& env, const Policy& pol, const RolloutOptions& opt, int node, const Pose& pose,
                  int paper_ctx, double theta, double x0, double z0) {
    const MotionGraph& g = env.graph();
    if (pol.mode == StateMode::Paper) return pol.greedy_edge(g, node, paper_ctx);
    double aim = theta;
    if (opt.course_lookahead > 0) {
        const double left = -det::sin(theta) * (pose.x - x0) + det::cos(theta) * (pose.z - z0);  // + = left of the course
        aim = theta + det::atan2(-left, opt.course_lookahead);
    }
    const double rho = relative_angle(aim, pose.yaw);
    if (opt.steering == Steering::Bins) return pol.greedy_edge(g, node, env.bin_of(rho));
    return steer_edge(env, pol, node, rho);
}

}  // namespace

RolloutOptions replay_options(const Environment& env, const Policy& p) {
    RolloutOptions opt;
    const StartSpec spec = parse_start(p.start);
    if (spec.fixed()) {
        const StartState st = env.fixed_start(spec);
        opt.start_node = st.node;
        opt.start = st.pose;
    }
    return opt;
}

RolloutResult rollout(const Environment& env, const Policy& pol, const Schedule& replay, const RolloutOptions& opt) {
    check_rollout(env, pol, replay, opt);
    const MotionGraph& g = env.graph();
    const std::vector<int> seg_ctx = paper_contexts(pol, replay);
    Rng rng(opt.seed);
    RolloutResult r;
    int node = opt.start_node;
    Pose pose = opt.start ? *opt.start : env.start_pose(node);
    r.poses.push_back(pose);
    double time = 0, seg_end = 0;
    for (size_t seg = 0; seg < replay.segments.size(); ++seg) {
        const ScheduleSegment& s = replay.segments[seg];
        const double theta = s.angle;
        double x0 = pose.x, z0 = pose.z;  // the course's origin
        bool anchored = false;
        seg_end += s.amount;
        long seg_steps = 0;
        while (s.unit == SegmentUnit::Steps ? seg_steps < long(s.amount) : time < seg_end) {
            if (long(r.edges.size()) >= opt.max_steps)
                throw InputError("the replay did not end within " + std::to_string(opt.max_steps) +
                                 " steps (a seconds schedule over edges of zero duration?)");
            const auto& out = g.out[node];
            if (out.empty())
                throw InputError("node " + std::to_string(node) + " (clip " + std::to_string(g.nodes[node].clip) +
                                 ", frame " + std::to_string(g.nodes[node].frame) +
                                 ") is a dead end: no edge leaves it, so the walk cannot continue");
            int e;
            if (opt.epsilon > 0 && rng.uniform() < opt.epsilon) e = out[rng.below(out.size())];
            else e = greedy_choice(env, pol, opt, node, pose, seg_ctx[seg], theta, x0, z0);
            r.rewards.push_back(env.reward(e, pose.yaw, theta));
            pose = env.step(pose, e);
            // The course begins where the character first walks within 30 deg of the target: a
            // turn onto a new direction cannot happen on the spot, and a course through the
            // corner would make it weave back to a line it was never on.
            if (!anchored) {
                x0 = pose.x;
                z0 = pose.z;
                anchored = r.rewards.back() >= kCourseAnchorCos;
            }
            r.edges.push_back(e);
            r.poses.push_back(pose);
            r.segment.push_back(int(seg));
            r.target.push_back(theta);
            time += g.edges[e].duration;
            node = g.edges[e].to;
            ++seg_steps;
        }
    }
    r.duration = time;
    return r;
}

std::vector<SegmentStats> segment_stats(const RolloutResult& r, const Schedule& replay) {
    std::vector<SegmentStats> out(replay.segments.size());
    for (size_t s = 0; s < out.size(); ++s) out[s].target = replay.segments[s].angle;
    std::vector<int> first(out.size(), -1), last(out.size(), -1);
    for (int i = 0; i < r.steps(); ++i) {
        int s = r.segment[i];
        if (s < 0 || s >= int(out.size())) continue;
        if (first[s] < 0) first[s] = i;
        last[s] = i;
        out[s].steps++;
        out[s].mean_reward += r.rewards[i];
        out[s].length += det::hypot(r.poses[i + 1].x - r.poses[i].x, r.poses[i + 1].z - r.poses[i].z);
    }
    for (size_t s = 0; s < out.size(); ++s) {
        if (out[s].steps == 0) continue;
        out[s].mean_reward /= out[s].steps;
        int a = first[s] + (last[s] + 1 - first[s]) / 2, b = last[s] + 1;  // pose indices: second half
        if (b - a < 1) a = first[s];
        out[s].walked_angle = det::atan2(r.poses[b].z - r.poses[a].z, r.poses[b].x - r.poses[a].x);
    }
    return out;
}

double path_length(const RolloutResult& r) {
    double l = 0;
    for (size_t i = 1; i < r.poses.size(); ++i) l += det::hypot(r.poses[i].x - r.poses[i - 1].x, r.poses[i].z - r.poses[i - 1].z);
    return l;
}

double heading_error(const RolloutResult& r, double target, int from) {
    if (r.poses.empty() || from < 0 || from >= int(r.poses.size())) return 0.0;
    const double dx = r.poses.back().x - r.poses[from].x, dz = r.poses.back().z - r.poses[from].z;
    if (dx == 0 && dz == 0) return 0.0;
    return angle_difference(target, det::atan2(dz, dx));
}

double mean_reward(const RolloutResult& r) {
    double s = 0;
    for (double x : r.rewards) s += x;
    return r.rewards.empty() ? 0.0 : s / double(r.rewards.size());
}

Motion rollout_motion(const Environment& env, const RolloutResult& r, int start_node, SynthesisTrace* trace) {
    const MotionGraph& g = env.graph();
    if (g.clips.empty()) throw InputError("the graph has no clips, so there is no motion to synthesize");
    if (r.edges.empty()) throw InputError("the rollout has no steps");
    // The first clip plays in its own coordinates, where the start node stands at
    // env.start_pose(start_node); move that pose onto the rollout's start pose.
    Pose c = env.start_pose(start_node), p = r.poses.front();
    PlanarTransform t;
    t.theta = p.yaw - c.yaw;
    double cs = det::cos(t.theta), sn = det::sin(t.theta);
    t.x0 = p.x - (c.x * cs + c.z * sn);
    t.z0 = p.z - (-c.x * sn + c.z * cs);
    return synthesize(g, r.edges, t, trace);
}

std::vector<Pose> dense_path(const Environment& env, const Pose& start, const std::vector<int>& edges,
                             std::vector<int>* step_of_point) {
    const MotionGraph& g = env.graph();
    std::vector<Pose> out{start};
    if (step_of_point) step_of_point->assign(1, 0);
    std::map<int, std::vector<std::pair<double, double>>> local;  // edge -> root path in its start heading frame
    Pose p = start;
    for (size_t i = 0; i < edges.size(); ++i) {
        const int e = edges[i];
        if (!g.clips.empty()) {
            auto it = local.find(e);
            if (it == local.end()) {
                Motion c = edge_clip(g, e);
                std::vector<std::pair<double, double>> path;
                const double y0 = ground_heading(c, 0), cs = det::cos(y0), sn = det::sin(y0);
                const Vec3 g0 = ground_position(c, 0);
                for (int f = 1; f + 1 < c.frames(); ++f) {
                    const Vec3 gp = ground_position(c, f);  // the ground joint's path (the root for most files)
                    double wx = gp.x() - g0.x();
                    double wz = gp.z() - g0.z();
                    path.emplace_back(cs * wx - sn * wz, sn * wx + cs * wz);  // R_y(-yaw0)
                }
                it = local.emplace(e, std::move(path)).first;
            }
            const double cs = det::cos(p.yaw), sn = det::sin(p.yaw);
            for (const auto& [lx, lz] : it->second) {
                out.push_back({p.x + cs * lx + sn * lz, p.z - sn * lx + cs * lz, p.yaw});
                if (step_of_point) step_of_point->push_back(int(i));
            }
        }
        p = env.step(p, e);
        out.push_back(p);
        if (step_of_point) step_of_point->push_back(int(i));
    }
    return out;
}

nlohmann::json rollout_to_json(const RolloutResult& r) {
    nlohmann::json j;
    std::vector<double> x, z, yaw;
    for (const auto& p : r.poses) { x.push_back(p.x); z.push_back(p.z); yaw.push_back(p.yaw); }
    j["edges"] = r.edges;
    j["x"] = x;
    j["z"] = z;
    j["yaw"] = yaw;
    j["rewards"] = r.rewards;
    j["segment"] = r.segment;
    j["target"] = r.target;
    j["duration"] = r.duration;
    j["mean_reward"] = mean_reward(r);
    j["path_length"] = path_length(r);
    return j;
}

}  // namespace mograph
