// The in-memory motion every loader produces: metres, seconds, radians, Y up, right-handed.
#pragma once
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

namespace mograph {

using Vec3 = Eigen::Vector3d;
using Quat = Eigen::Quaterniond;

enum class Channel : uint8_t { Xposition, Yposition, Zposition, Xrotation, Yrotation, Zrotation };

// One node of the hierarchy. Joint 0 is the root. An end site is a joint with no channels and
// end_site = true; it is kept so its point takes part in point clouds.
struct Joint {
    std::string name;
    int parent = -1;                 // index into Skeleton::joints, -1 for the root
    Vec3 offset = Vec3::Zero();      // from the parent joint, in the parent's rest frame (metres)
    std::vector<Channel> channels;   // as the source listed them (BVH CHANNELS order); informative
    bool end_site = false;
};

struct Skeleton {
    std::vector<Joint> joints;       // parents always come before their children
    // The joint that carries the body's translation over the ground (the hips or pelvis): the
    // trajectory, heading, distance, graph-edge displacement and reward follow it. Usually the
    // root (0); a file whose ROOT stands still and whose child carries the motion sets its index
    // (detect_ground_joint in kinematics.hpp, or --root-joint). Kept with the skeleton so every
    // copy of a clip (resampled, blended, synthesized) keeps it.
    int ground_joint = 0;
    int size() const { return int(joints.size()); }
    int find(const std::string& name) const {
        for (int i = 0; i < size(); ++i)
            if (joints[i].name == name) return i;
        return -1;
    }
};

// A skeletal motion: per frame, the root's world position and every joint's local rotation.
// World rotation of joint j = world(parent) * rotation(f, j); world position of j (j > 0) =
// world position(parent) + world rotation(parent) * local_offset(f, j); root = root_position[f].
struct Motion {
    std::string name;                // file name or "walker"
    std::string format;              // "bvh", "asf/amc", "synthetic", ...
    Skeleton skeleton;
    double fps = 30.0;
    std::vector<Vec3> root_position; // frames
    std::vector<Quat> rotation;      // frames × joints, row-major (frame f starts at f*joints())
    // Optional per-frame local translation added to a non-root joint's offset (BVH position
    // channels on a non-root joint; markers stored as joints). frames × joints, or empty = none.
    std::vector<Vec3> translation;
    double unit_scale = 1.0;         // source units × unit_scale = metres (what the loader applied)
    std::string unit;                // the unit the loader detected or was told ("cm", "inch/0.45", ...)

    int frames() const { return int(root_position.size()); }
    int joints() const { return skeleton.size(); }
    double duration() const { return frames() > 1 ? (frames() - 1) / fps : 0.0; }
    Quat& rot(int f, int j) { return rotation[size_t(f) * size_t(joints()) + size_t(j)]; }
    const Quat& rot(int f, int j) const { return rotation[size_t(f) * size_t(joints()) + size_t(j)]; }
    // Local offset of joint j in frame f (offset plus the optional translation).
    Vec3 local_offset(int f, int j) const {
        const Vec3& o = skeleton.joints[j].offset;
        return translation.empty() ? o : Vec3(o + translation[size_t(f) * size_t(joints()) + size_t(j)]);
    }
};

// A gap: marker m was missing in frames [first, last] (inclusive) and was filled.
struct MarkerGap {
    int marker = 0;
    int first = 0;
    int last = 0;
};

// Marker data (C3D): world positions per frame, metres, Y up.
struct MarkerMotion {
    std::string name;
    std::string format = "c3d";
    std::vector<std::string> labels;
    double fps = 120.0;
    std::vector<Vec3> position;      // frames × markers, row-major
    std::vector<uint8_t> filled;     // frames × markers: 1 where the loader interpolated a gap
    std::vector<MarkerGap> gaps;     // every gap that was filled
    double unit_scale = 1.0;
    std::string unit;

    int markers() const { return int(labels.size()); }
    int frames() const { return markers() ? int(position.size() / size_t(markers())) : 0; }
    double duration() const { return frames() > 1 ? (frames() - 1) / fps : 0.0; }
    Vec3& at(int f, int m) { return position[size_t(f) * size_t(markers()) + size_t(m)]; }
    const Vec3& at(int f, int m) const { return position[size_t(f) * size_t(markers()) + size_t(m)]; }
};

// Frames × points × 3 floats: what the distance grid consumes (float for GEMM speed).
struct PointClouds {
    int frames = 0;
    int points = 0;
    std::vector<float> xyz;          // frames × points × 3
    std::vector<float> weight;       // points (all 1 unless chosen otherwise)
    const float* frame(int f) const { return xyz.data() + size_t(f) * size_t(points) * 3; }
};

}  // namespace mograph
