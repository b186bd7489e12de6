#include "mograph/environment.hpp"

#include <cmath>

#include "mograph/detmath.hpp"
#include "mograph/error.hpp"
#include "mograph/kinematics.hpp"

namespace mograph {

namespace {
constexpr double kTwoPi = 2.0 * det::kPi;

// Joint j's ground offset from the ground joint in frame f, in that frame's heading frame
// (ground_heading: the root for most files).
void local_joint_offset(const Motion& m, int f, int j, double& ox, double& oz) {
    std::vector<Vec3> p = forward_kinematics(m, f);
    const Vec3 g = ground_position(m, f);
    double yaw = ground_heading(m, f);
    double wx = p[j].x() - g.x(), wz = p[j].z() - g.z();
    // R_y(-yaw) applied to (wx, wz).
    double c = det::cos(yaw), s = det::sin(yaw);
    ox = c * wx - s * wz;
    oz = s * wx + c * wz;
}
}  // namespace

const char* mode_name(StateMode m) { return m == StateMode::Paper ? "paper" : "relative"; }

StateMode parse_mode(const std::string& s) {
    if (s == "paper") return StateMode::Paper;
    if (s == "relative") return StateMode::Relative;
    throw InputError("unknown mode '" + s + "': use paper or relative");
}

StartSpec parse_start(const std::string& text) {
    StartSpec s;
    if (text == "random") return s;
    s.kind = StartSpec::Kind::Fixed;
    if (text == "fixed") return s;
    const std::string head = "fixed:";
    const std::string num = text.compare(0, head.size(), head) == 0 ? text.substr(head.size()) : std::string();
    bool digits = !num.empty() && num.size() <= 9;
    for (char c : num) digits = digits && c >= '0' && c <= '9';
    if (!digits) throw InputError("unknown start '" + text + "': use random, fixed or fixed:NODE (a node number)");
    s.node = std::stoi(num);
    return s;
}

std::string start_text(const StartSpec& s) {
    if (!s.fixed()) return "random";
    return s.node < 0 ? "fixed" : "fixed:" + std::to_string(s.node);
}

double reward_eq4(double ax, double az, double ox, double oz) {
    double na = std::sqrt(ax * ax + az * az), no = std::sqrt(ox * ox + oz * oz);
    if (na == 0 || no == 0) return 0.0;
    return (ax * ox + az * oz) / (na * no);
}

Pose step_pose(const Pose& p, const GraphEdge& e) {
    double c = det::cos(p.yaw), s = det::sin(p.yaw);
    Pose q;
    q.x = p.x + c * e.dx + s * e.dz;   // R_y(yaw) (dx, 0, dz)
    q.z = p.z - s * e.dx + c * e.dz;
    q.yaw = p.yaw + e.dyaw;
    return q;
}

double relative_angle(double target_angle, double yaw) { return det::wrap_two_pi(target_angle + yaw); }

Environment::Environment(const MotionGraph& g, const EnvOptions& opt) : g_(&g), opt_(opt) {
    if (g.node_count() == 0 || g.edge_count() == 0)
        throw InputError("the motion graph is empty (" + std::to_string(g.node_count()) + " nodes, " +
                         std::to_string(g.edge_count()) + " edges): nothing to learn");
    if (int(g.out.size()) != g.node_count())
        throw InputError("the motion graph's adjacency is missing (call rebuild_adjacency)");
    for (int e = 0; e < g.edge_count(); ++e) {
        const auto& ed = g.edges[e];
        if (ed.from < 0 || ed.from >= g.node_count() || ed.to < 0 || ed.to >= g.node_count())
            throw InputError("edge " + std::to_string(e) + " joins nodes outside the graph");
        if (!std::isfinite(ed.dx) || !std::isfinite(ed.dz) || !std::isfinite(ed.dyaw) || !std::isfinite(ed.duration))
            throw InputError("edge " + std::to_string(e) + " has a non-finite displacement, turn or duration");
    }
    for (int n = 0; n < g.node_count(); ++n)
        if (g.out[n].empty()) {
            const auto& nd = g.nodes[n];
            throw InputError("node " + std::to_string(n) + " (clip " + std::to_string(nd.clip) + ", frame " +
                             std::to_string(nd.frame) +
                             ") is a dead end: no edge leaves it, so a walk cannot continue (prune the graph "
                             "to its strongly connected core first)");
        }
    if (opt_.bins < 2 || opt_.bins > 4096)
        throw InputError("bins must be in [2, 4096], got " + std::to_string(opt_.bins));

    const bool have_clips = !g.clips.empty();
    int joint = 0;
    if (!opt_.reward_joint.empty()) {
        if (!have_clips) throw InputError("reward joint '" + opt_.reward_joint + "' needs a graph with clips");
        joint = g.clips[0].skeleton.find(opt_.reward_joint);
        if (joint < 0) throw InputError("reward joint '" + opt_.reward_joint + "' is not a joint of the clips");
        for (const auto& c : g.clips)
            if (c.skeleton.find(opt_.reward_joint) != joint)
                throw InputError("reward joint '" + opt_.reward_joint + "' is not the same joint in every clip");
    }

    const int E = g.edge_count();
    ux_.resize(E); uz_.resize(E); len_.resize(E); cd_.resize(E); sd_.resize(E);
    for (int e = 0; e < E; ++e) {
        const auto& ed = g.edges[e];
        double vx = ed.dx, vz = ed.dz;
        if (joint != 0) {
            // Joint displacement = root displacement + (joint offset at the end, turned by dyaw)
            // - (joint offset at the start); offsets in their own frame's heading frame. Exact for
            // shared-endpoint edges: the first frame is clip_a[a_first], the last is clip_b[b_last]
            // (or clip_a[a_last] for original pieces) up to the planar alignment.
            double sx, sz, ex, ez;
            local_joint_offset(g.clips[ed.clip_a], ed.a_first, joint, sx, sz);
            if (ed.kind == EdgeKind::Transition && ed.clip_b >= 0)
                local_joint_offset(g.clips[ed.clip_b], ed.b_last, joint, ex, ez);
            else
                local_joint_offset(g.clips[ed.clip_a], ed.a_last, joint, ex, ez);
            double c = det::cos(ed.dyaw), s = det::sin(ed.dyaw);
            vx += c * ex + s * ez - sx;
            vz += -s * ex + c * ez - sz;
        }
        cd_[e] = det::cos(ed.dyaw);
        sd_[e] = det::sin(ed.dyaw);
        double l = std::sqrt(vx * vx + vz * vz);
        len_[e] = l;
        ux_[e] = l > 0 ? vx / l : 0.0;
        uz_[e] = l > 0 ? vz / l : 0.0;
    }

    start_.resize(g.node_count());
    for (int n = 0; n < g.node_count(); ++n) {
        const auto& nd = g.nodes[n];
        Pose p;
        if (have_clips && nd.clip >= 0 && nd.clip < int(g.clips.size()) && nd.frame >= 0 &&
            nd.frame < g.clips[nd.clip].frames()) {
            const Motion& m = g.clips[nd.clip];
            const Vec3 g = ground_position(m, nd.frame);  // the joint carrying the body
            p.x = g.x();
            p.z = g.z();
            p.yaw = ground_heading(m, nd.frame);
        }
        start_[n] = p;
    }

    // Paper mode has no bins: the tables would cost bins x edges for nothing.
    if (opt_.mode == StateMode::Relative) fill_bin_tables();
}

// Its own function: in the constructor, this bins x edges loop made V8 optimize the whole
// constructor (7.8 KB) in the background while training began in the browser.
[[gnu::noinline]] void Environment::fill_bin_tables() {
    const int B = opt_.bins, E = g_->edge_count();
    next_bin_.resize(size_t(B) * E);
    bin_reward_.resize(size_t(B) * E);
    for (int b = 0; b < B; ++b) {
        // reward_local(e, rho) with its cos and sin taken once per bin: the same bits
        const double rho = bin_centre(b), c = det::cos(rho), s = det::sin(rho);
        double* reward = bin_reward_.data() + size_t(b) * E;
        int* next = next_bin_.data() + size_t(b) * E;
        for (int e = 0; e < E; ++e) {
            reward[e] = ux_[e] * c + uz_[e] * s;
            next[e] = bin_of(rho + g_->edges[e].dyaw);
        }
    }
}

Pose Environment::start_pose(int node) const { return start_[node]; }

int Environment::first_clip_node() const {
    const auto& nodes = g_->nodes;
    int best = 0;
    for (int n = 1; n < int(nodes.size()); ++n)
        if (nodes[n].clip < nodes[best].clip || (nodes[n].clip == nodes[best].clip && nodes[n].frame < nodes[best].frame))
            best = n;
    return best;
}

StartState Environment::fixed_start(const StartSpec& s) const {
    StartState st;
    st.node = s.fixed() && s.node >= 0 ? s.node : first_clip_node();
    if (st.node >= nodes())
        throw InputError("start node " + std::to_string(st.node) + " is outside the graph (0.." + std::to_string(nodes() - 1) + ")");
    st.pose = start_pose(st.node);
    st.pose.x = 0;
    st.pose.z = 0;
    return st;
}

double Environment::reward_local(int e, double rho) const {
    // The unit target (cos rho, sin rho) in the heading frame, dotted with the unit displacement.
    return ux_[e] * det::cos(rho) + uz_[e] * det::sin(rho);
}

double Environment::reward(int e, double yaw, double target_angle) const {
    return reward_local(e, target_angle + yaw);
}

int Environment::bin_of(double rho) const {
    const double w = kTwoPi / opt_.bins;
    long k = long(std::floor(det::wrap_two_pi(rho) / w + 0.5));
    return int(k % opt_.bins);
}

double Environment::bin_centre(int b) const { return b * (kTwoPi / opt_.bins); }

}  // namespace mograph
