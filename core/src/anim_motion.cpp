// scene_to_motions(): every clip of an AnimScene sampled into a Motion (layout: anim_scene.hpp).
// Poses go through full node matrices (translation, rotation, scale, every ancestor), so armature
// nodes, scaled parents and unit scales end up in world positions exactly as a viewer shows them.
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>

#include "mograph/anim_scene.hpp"
#include "mograph/error.hpp"
#include "mograph/limits.hpp"

namespace mograph {

namespace {

// World positions (metres, Y up) and rotations (scale removed) of the nodes a motion needs.
struct WorldPose {
    std::vector<Vec3> pos;
    std::vector<Quat> rot;
};

// Channel of each node and path in one clip (-1: the node keeps its rest value).
using ChannelIndex = std::vector<std::array<int, 3>>;

ChannelIndex index_channels(const AnimScene& s, const AnimClip* clip) {
    ChannelIndex idx(s.nodes.size(), {-1, -1, -1});
    if (!clip) return idx;
    for (size_t c = 0; c < clip->channels.size(); ++c)
        idx[size_t(clip->channels[c].node)][size_t(clip->channels[c].path)] = int(c);
    return idx;
}

Eigen::Matrix3d rotation_part(const Eigen::Matrix3d& l) {
    Eigen::Matrix3d r = l;
    for (int c = 0; c < 3; ++c) {
        double n = r.col(c).norm();
        if (n > 1e-300) r.col(c) /= n;
        else r.col(c) = Eigen::Vector3d::Unit(c);
    }
    return r;
}

struct PoseEvaluator {
    const AnimScene& s;
    std::vector<char> needed;  // the joints and every ancestor of the root

    PoseEvaluator(const AnimScene& scene, const std::vector<int>& joints) : s(scene), needed(scene.nodes.size(), 0) {
        for (int j : joints) needed[size_t(j)] = 1;
        for (int p = s.nodes[size_t(joints[0])].parent; p >= 0; p = s.nodes[size_t(p)].parent) needed[size_t(p)] = 1;
    }

    Eigen::Affine3d local(size_t i, const AnimClip* clip, const ChannelIndex& idx, double t) const {
        const SceneNode& n = s.nodes[i];
        const auto& ch = idx[i];
        Vec3 tr = ch[0] >= 0 ? sample_vec3(clip->channels[size_t(ch[0])], t) : n.translation;
        Quat q = ch[1] >= 0 ? sample_quat(clip->channels[size_t(ch[1])], t) : n.rotation.normalized();
        Vec3 sc = ch[2] >= 0 ? sample_vec3(clip->channels[size_t(ch[2])], t) : n.scale;
        Eigen::Affine3d m = Eigen::Affine3d::Identity();
        m.translate(tr);
        m.rotate(q.toRotationMatrix());
        m.scale(sc);
        return m;
    }

    // The pose at time t of a clip, or the rest pose for clip = nullptr.
    void eval(const AnimClip* clip, const ChannelIndex& idx, double t, std::vector<Eigen::Affine3d>& world,
              WorldPose& out) const {
        const Eigen::Matrix3d& a = s.axes;
        for (size_t i = 0; i < s.nodes.size(); ++i) {
            if (!needed[i]) continue;
            int p = s.nodes[i].parent;
            world[i] = p >= 0 ? world[size_t(p)] * local(i, clip, idx, t) : local(i, clip, idx, t);
            out.pos[i] = s.unit_scale * (a * world[i].translation());
            Eigen::Matrix3d r = a * rotation_part(world[i].linear()) * a.transpose();
            out.rot[i] = Quat(r).normalized();
        }
    }
};

Skeleton make_skeleton(const AnimScene& s, const std::vector<int>& joints, const std::vector<int>& slot,
                       const WorldPose& rest) {
    std::vector<char> keyed(s.nodes.size(), 0), has_child(s.nodes.size(), 0);
    for (const AnimClip& c : s.clips)
        for (const AnimChannel& ch : c.channels) keyed[size_t(ch.node)] = 1;
    for (int n : joints)
        if (n != joints[0]) has_child[size_t(s.nodes[size_t(n)].parent)] = 1;
    Skeleton sk;
    for (int n : joints) {
        Joint j;
        j.name = s.nodes[size_t(n)].name;
        if (n != joints[0]) {
            int p = s.nodes[size_t(n)].parent;
            j.parent = slot[size_t(p)];
            j.offset = rest.pos[size_t(n)] - rest.pos[size_t(p)];
        }
        j.end_site = !has_child[size_t(n)] && !keyed[size_t(n)];
        sk.joints.push_back(std::move(j));
    }
    return sk;
}

constexpr double kStretch = 1e-6;  // metres: a bone length change smaller than this is float noise

// One frame of the motion from a world pose: W_j = R_j * R_j,rest^-1, locals relative to the parent.
void store_frame(Motion& m, int f, const std::vector<int>& joints, const WorldPose& pose, const WorldPose& rest,
                 std::vector<Quat>& world_rot) {
    const int J = m.joints();
    for (int j = 0; j < J; ++j) {
        size_t n = size_t(joints[size_t(j)]);
        world_rot[size_t(j)] = (pose.rot[n] * rest.rot[n].conjugate()).normalized();
        int p = m.skeleton.joints[size_t(j)].parent;
        if (p < 0) {
            m.root_position[size_t(f)] = pose.pos[n];
            m.rot(f, j) = world_rot[size_t(j)];
            continue;
        }
        const Quat& wp = world_rot[size_t(p)];
        m.rot(f, j) = (wp.conjugate() * world_rot[size_t(j)]).normalized();
        Vec3 local = wp.conjugate() * (pose.pos[n] - pose.pos[size_t(joints[size_t(p)])]);
        Vec3 d = local - m.skeleton.joints[size_t(j)].offset;
        // Only bone lengths that change by more than a micrometre (not float noise) need the array;
        // differences below that in earlier frames stay zero.
        if (m.translation.empty() && d.norm() > kStretch) m.translation.assign(m.rotation.size(), Vec3::Zero());
        if (!m.translation.empty()) m.translation[size_t(f) * size_t(J) + size_t(j)] = d;
    }
}

Motion sample_clip(const AnimScene& s, size_t ci, const std::vector<int>& joints, const AnimSampleOptions& opt) {
    const AnimClip& clip = s.clips[ci];
    double fps = clip_fps(clip, opt), frames = clip_frames(clip, fps);
    std::string label = s.name + ": clip '" + clip.name + "'";
    if (!(frames <= double(limits().max_frames)))
        throw InputError(label + ": " + std::to_string(frames) + " frames at " + std::to_string(fps) +
                         " fps exceed the limit of " + std::to_string(limits().max_frames));
    if (frames * double(joints.size()) > double(limits().max_poses))
        throw InputError(label + ": frames x joints exceed the limit of " + std::to_string(limits().max_poses));
    std::vector<int> slot(s.nodes.size(), -1);
    for (size_t j = 0; j < joints.size(); ++j) slot[size_t(joints[j])] = int(j);

    PoseEvaluator ev(s, joints);
    std::vector<Eigen::Affine3d> world(s.nodes.size());
    WorldPose rest{std::vector<Vec3>(s.nodes.size()), std::vector<Quat>(s.nodes.size())}, pose = rest;
    ev.eval(nullptr, index_channels(s, nullptr), 0, world, rest);

    Motion m;
    m.name = s.name + "#" + (clip.name.empty() ? std::to_string(ci) : clip.name);
    m.format = s.format;
    m.skeleton = make_skeleton(s, joints, slot, rest);
    m.fps = fps;
    m.unit_scale = s.unit_scale;
    m.unit = s.unit;
    const int F = int(frames), J = m.joints();
    m.root_position.resize(size_t(F));
    m.rotation.resize(size_t(F) * size_t(J));
    ChannelIndex idx = index_channels(s, &clip);
    std::vector<Quat> world_rot(static_cast<size_t>(J));
    double t0 = clip_start(clip);
    for (int f = 0; f < F; ++f) {
        ev.eval(&clip, idx, t0 + f / fps, world, pose);
        store_frame(m, f, joints, pose, rest, world_rot);
    }
    return m;
}

}  // namespace

std::vector<Motion> scene_to_motions(const AnimScene& s, const AnimSampleOptions& opt) {
    validate_scene(s);
    // Clips that move no node (morph-target weights only, empty FBX stacks) are no motions.
    std::vector<size_t> clips;
    for (size_t c = 0; c < s.clips.size(); ++c)
        if (!s.clips[c].channels.empty()) clips.push_back(c);
    if (clips.empty()) throw InputError(s.name + ": the file has no animation (no clips to sample)");
    std::vector<int> joints = choose_joints(s);
    std::vector<Motion> out;
    for (size_t c : clips) out.push_back(sample_clip(s, c, joints, opt));
    return out;
}

}  // namespace mograph
