// Scene checks, channel sampling, the choice of joints and of the sampling rate (anim_scene.hpp).
// Turning sampled poses into a Motion is in anim_motion.cpp.
#include "mograph/anim_scene.hpp"

#include <algorithm>
#include <cmath>

#include "mograph/error.hpp"
#include "mograph/kinematics.hpp"
#include "mograph/limits.hpp"

namespace mograph {

namespace {

std::string channel_label(const AnimScene& s, size_t clip, size_t ch) {
    return "clip " + std::to_string(clip) + " ('" + s.clips[clip].name + "') channel " + std::to_string(ch);
}

void validate_channel(const AnimScene& s, size_t clip, size_t ch) {
    const AnimChannel& c = s.clips[clip].channels[ch];
    auto fail = [&](const std::string& why) { throw ParseError(s.name, 0, channel_label(s, clip, ch) + ": " + why); };
    if (c.node < 0 || c.node >= int(s.nodes.size())) fail("targets node " + std::to_string(c.node) + ", which does not exist");
    if (c.times.empty()) fail("has no keys");
    size_t per_key = size_t(c.width()) * (c.interp == AnimInterp::CubicSpline ? 3 : 1);
    if (c.values.size() != c.times.size() * per_key)
        fail("has " + std::to_string(c.values.size()) + " values for " + std::to_string(c.times.size()) +
             " keys (expected " + std::to_string(c.times.size() * per_key) + ")");
    for (size_t k = 0; k < c.times.size(); ++k) {
        if (!std::isfinite(c.times[k])) fail("key " + std::to_string(k) + " has a time that is not a number");
        if (k > 0 && !(c.times[k] > c.times[k - 1])) fail("key times must increase (key " + std::to_string(k) + ")");
    }
    for (double v : c.values)
        if (!std::isfinite(v)) fail("has a value that is not a finite number");
}

}  // namespace

void validate_scene(const AnimScene& s) {
    if (int(s.nodes.size()) > limits().max_joints)
        throw ParseError(s.name, 0, std::to_string(s.nodes.size()) + " nodes exceed the limit of " +
                                        std::to_string(limits().max_joints));
    for (size_t i = 0; i < s.nodes.size(); ++i) {
        int p = s.nodes[i].parent;
        if (p >= int(i)) throw ParseError(s.name, 0, "node " + std::to_string(i) + " comes before its parent");
        const SceneNode& n = s.nodes[i];
        if (!n.translation.allFinite() || !n.rotation.coeffs().allFinite() || !n.scale.allFinite())
            throw ParseError(s.name, 0, "node " + std::to_string(i) + " ('" + n.name + "') has a transform that is not finite");
    }
    for (size_t c = 0; c < s.clips.size(); ++c)
        for (size_t k = 0; k < s.clips[c].channels.size(); ++k) validate_channel(s, c, k);
}

// ---- sampling one channel ----------------------------------------------------------------------

namespace {

// Keys k, k+1 around t and the fraction between them; clamps outside the keys.
struct KeySpan {
    size_t k = 0;
    double u = 0;   // 0 at key k, 1 at key k+1
    double dt = 0;  // time between the two keys
};

KeySpan find_span(const std::vector<double>& times, double t) {
    KeySpan s;
    if (!(t > times.front()) || times.size() == 1) return s;  // also a NaN time: the first key
    if (t >= times.back()) { s.k = times.size() - 1; return s; }
    s.k = size_t(std::upper_bound(times.begin(), times.end(), t) - times.begin()) - 1;
    s.dt = times[s.k + 1] - times[s.k];
    s.u = (t - times[s.k]) / s.dt;
    return s;
}

// Component i of key k's value (skips the in-tangent of CUBICSPLINE keys).
double key_value(const AnimChannel& c, size_t k, int i) {
    int w = c.width();
    return c.interp == AnimInterp::CubicSpline ? c.values[(3 * k + 1) * w + i] : c.values[k * w + i];
}

// glTF's cubic Hermite spline between keys k and k+1 (tangents scaled by the key spacing).
double hermite(const AnimChannel& c, const KeySpan& s, int i) {
    int w = c.width();
    double u = s.u, u2 = u * u, u3 = u2 * u;
    double v0 = c.values[(3 * s.k + 1) * w + i], b0 = c.values[(3 * s.k + 2) * w + i];
    double v1 = c.values[(3 * (s.k + 1) + 1) * w + i], a1 = c.values[(3 * (s.k + 1)) * w + i];
    return (2 * u3 - 3 * u2 + 1) * v0 + (u3 - 2 * u2 + u) * s.dt * b0 + (-2 * u3 + 3 * u2) * v1 +
           (u3 - u2) * s.dt * a1;
}

bool between_keys(const AnimChannel& c, const KeySpan& s) {
    return c.interp != AnimInterp::Step && s.u > 0 && s.k + 1 < c.times.size();
}

Quat key_quat(const AnimChannel& c, size_t k) {
    return Quat(key_value(c, k, 3), key_value(c, k, 0), key_value(c, k, 1), key_value(c, k, 2));
}

Quat unit_or_identity(Quat q) {
    double n = q.norm();
    if (!(n > 1e-12)) return Quat::Identity();
    q.coeffs() /= n;
    return q;
}

}  // namespace

Vec3 sample_vec3(const AnimChannel& c, double t) {
    KeySpan s = find_span(c.times, t);
    Vec3 v;
    for (int i = 0; i < 3; ++i) {
        if (!between_keys(c, s)) v[i] = key_value(c, s.k, i);
        else if (c.interp == AnimInterp::CubicSpline) v[i] = hermite(c, s, i);
        else v[i] = key_value(c, s.k, i) + (key_value(c, s.k + 1, i) - key_value(c, s.k, i)) * s.u;
    }
    return v;
}

Quat sample_quat(const AnimChannel& c, double t) {
    KeySpan s = find_span(c.times, t);
    if (!between_keys(c, s)) return unit_or_identity(key_quat(c, s.k));
    if (c.interp == AnimInterp::Linear)
        return unit_or_identity(slerp(unit_or_identity(key_quat(c, s.k)), unit_or_identity(key_quat(c, s.k + 1)), s.u));
    Quat q(hermite(c, s, 3), hermite(c, s, 0), hermite(c, s, 1), hermite(c, s, 2));
    return unit_or_identity(q);
}

// ---- which nodes are joints ------------------------------------------------------------------

namespace {

bool channel_moves(const AnimChannel& c) {
    int w = c.width();
    for (size_t k = 1; k < c.times.size(); ++k)
        for (int i = 0; i < w; ++i) {
            double a = key_value(c, 0, i), b = key_value(c, k, i);
            if (std::abs(a - b) > 1e-6 * (1 + std::abs(a))) return true;
        }
    return c.interp == AnimInterp::CubicSpline && c.times.size() > 1;  // tangents may move it
}

// Per node: listed by a skin, keyed by a channel, moved by a channel.
struct NodeUse {
    std::vector<char> skin, keyed, moves;
};

NodeUse node_use(const AnimScene& s) {
    NodeUse u;
    size_t n = s.nodes.size();
    u.skin.assign(n, 0);
    u.keyed.assign(n, 0);
    u.moves.assign(n, 0);
    for (size_t i = 0; i < n; ++i) u.skin[i] = s.nodes[i].skin_joint;
    for (const AnimClip& clip : s.clips)
        for (const AnimChannel& c : clip.channels) {
            u.keyed[size_t(c.node)] = 1;
            if (channel_moves(c)) u.moves[size_t(c.node)] = 1;
        }
    return u;
}

// The lowest common ancestor of the marked nodes; when they sit in several trees, of those in
// the tree that holds most of them. Parents come before children, so one pass down gives each
// node's tree and depth and one pass up the marked count below it.
int marked_ancestor(const AnimScene& s, const std::vector<char>& mark) {
    size_t n = s.nodes.size();
    std::vector<int> top(n), dep(n), below(n, 0), per_tree(n, 0);
    for (size_t i = 0; i < n; ++i) {
        int p = s.nodes[i].parent;
        top[i] = p < 0 ? int(i) : top[size_t(p)];
        dep[i] = p < 0 ? 0 : dep[size_t(p)] + 1;
        if (mark[i]) ++per_tree[size_t(top[i])];
    }
    for (size_t i = n; i-- > 0;) {
        below[i] += mark[i] ? 1 : 0;
        if (s.nodes[i].parent >= 0) below[size_t(s.nodes[i].parent)] += below[i];
    }
    int tree = int(std::max_element(per_tree.begin(), per_tree.end()) - per_tree.begin());
    if (n == 0 || per_tree[size_t(tree)] == 0) return -1;
    int lca = -1;
    for (size_t i = 0; i < n; ++i)
        if (top[i] == tree && below[i] == per_tree[size_t(tree)] && (lca < 0 || dep[i] > dep[size_t(lca)])) lca = int(i);
    return lca;
}

// Descends from still nodes with one branch toward the keyed nodes (armature objects, scene
// roots): the ground root is the top-most node that moves.
int ground_root(const AnimScene& s, const NodeUse& u, int root, const std::vector<char>& subtree_keyed) {
    for (;;) {
        if (u.moves[size_t(root)] || u.skin[size_t(root)]) return root;
        int next = -1, branches = 0;
        for (size_t i = size_t(root) + 1; i < s.nodes.size(); ++i)
            if (s.nodes[i].parent == root && subtree_keyed[i] && !s.nodes[i].has_mesh) { next = int(i); ++branches; }
        if (branches != 1) return root;
        root = next;
    }
}

}  // namespace

std::vector<int> choose_joints(const AnimScene& s) {
    NodeUse u = node_use(s);
    bool skinned = std::any_of(u.skin.begin(), u.skin.end(), [](char c) { return c != 0; });
    const std::vector<char>& mark = skinned ? u.skin : u.keyed;
    int root = marked_ancestor(s, mark);
    if (root < 0) throw InputError(s.name + ": no skeleton: no node is animated and no skin lists joints");
    std::vector<char> below(s.nodes.size(), 0);  // node has a marked node at or below it
    for (size_t i = s.nodes.size(); i-- > 0;)
        if (mark[i] || below[i]) { below[i] = 1; if (s.nodes[i].parent >= 0) below[size_t(s.nodes[i].parent)] = 1; }
    root = ground_root(s, u, root, below);
    // Depth first from the root, children in file order, meshes and what hangs below them left out.
    std::vector<std::vector<int>> children(s.nodes.size());
    for (size_t i = 0; i < s.nodes.size(); ++i)
        if (s.nodes[i].parent >= 0) children[size_t(s.nodes[i].parent)].push_back(int(i));
    std::vector<int> joints, stack{root};
    while (!stack.empty()) {
        int n = stack.back();
        stack.pop_back();
        joints.push_back(n);
        const auto& ch = children[size_t(n)];
        for (auto it = ch.rbegin(); it != ch.rend(); ++it)
            if (!s.nodes[size_t(*it)].has_mesh) stack.push_back(*it);
    }
    if (int(joints.size()) > limits().max_joints)
        throw InputError(s.name + ": " + std::to_string(joints.size()) + " joints exceed the limit of " +
                         std::to_string(limits().max_joints));
    return joints;
}

// ---- sampling rate ---------------------------------------------------------------------------

double clip_start(const AnimClip& clip) {
    double t0 = HUGE_VAL;
    for (const AnimChannel& c : clip.channels) t0 = std::min(t0, c.times.front());
    return clip.channels.empty() ? 0.0 : t0;
}

double clip_fps(const AnimClip& clip, const AnimSampleOptions& opt) {
    if (opt.fps > 0) return opt.fps;
    double step = HUGE_VAL;
    for (const AnimChannel& c : clip.channels)
        for (size_t k = 1; k < c.times.size(); ++k) step = std::min(step, c.times[k] - c.times[k - 1]);
    if (!(step < HUGE_VAL)) return 30.0;  // one pose: any rate
    // Keys closer than 1 ms are sampled at 1 kHz; keys farther apart than a second at 1 fps (a rate
    // near zero would round to 0 below and make every sample time 0/0).
    double fps = std::clamp(1.0 / step, 1.0, 1000.0);
    double whole = std::round(fps);
    return std::abs(fps - whole) < 0.01 ? whole : fps;
}

double clip_frames(const AnimClip& clip, double fps) {
    double t1 = -HUGE_VAL;
    for (const AnimChannel& c : clip.channels) t1 = std::max(t1, c.times.back());
    if (clip.channels.empty()) return 1;
    return std::floor((t1 - clip_start(clip)) * fps + 0.01) + 1;  // float32 key times: a hundredth of a frame of slack
}

}  // namespace mograph
