#include "mograph/point_clouds.hpp"

#include <cmath>

#include "mograph/error.hpp"
#include "mograph/kinematics.hpp"

namespace mograph {

PointClouds motion_points(const Motion& m, const std::vector<int>& joints_in, const std::vector<float>& weights) {
    std::vector<int> joints = joints_in;
    if (joints.empty()) {  // the body: every joint but the ground joint's ancestors (a ROOT that stands still)
        std::vector<char> above(size_t(m.joints()), 0);
        const int g = m.skeleton.ground_joint;
        if (g > 0 && g < m.joints())
            for (int k = m.skeleton.joints[size_t(g)].parent; k >= 0; k = m.skeleton.joints[size_t(k)].parent) above[size_t(k)] = 1;
        for (int j = 0; j < m.joints(); ++j)
            if (!above[size_t(j)]) joints.push_back(j);
    }
    for (int j : joints)
        if (j < 0 || j >= m.joints())
            throw InputError("point clouds: joint index " + std::to_string(j) + " is out of range (the skeleton has " +
                             std::to_string(m.joints()) + " joints)");
    if (!weights.empty() && weights.size() != joints.size())
        throw InputError("point clouds: " + std::to_string(weights.size()) + " weights for " +
                         std::to_string(joints.size()) + " joints");
    for (float w : weights)
        if (!std::isfinite(w) || w < 0) throw InputError("point clouds: weights must be finite and not negative");

    PointClouds pc;
    pc.frames = m.frames();
    pc.points = int(joints.size());
    pc.weight = weights.empty() ? std::vector<float>(joints.size(), 1.0f) : weights;
    pc.xyz.resize(size_t(pc.frames) * pc.points * 3);
    std::vector<Vec3> pos;
    std::vector<Quat> rot;
    for (int f = 0; f < pc.frames; ++f) {
        forward_kinematics(m, f, pos, rot);
        float* out = pc.xyz.data() + size_t(f) * pc.points * 3;
        for (int p = 0; p < pc.points; ++p)
            for (int k = 0; k < 3; ++k) out[3 * p + k] = float(pos[joints[p]][k]);
    }
    return pc;
}

std::vector<int> joint_indices(const Motion& m, const std::vector<std::string>& names) {
    std::vector<int> out;
    for (const auto& n : names) {
        const int j = m.skeleton.find(n);
        if (j < 0) throw InputError("point clouds: the skeleton has no joint named '" + n + "'");
        out.push_back(j);
    }
    return out;
}

int default_window(double fps) {
    const long k = std::lround(fps / 3.0);
    return int(k < 1 ? 1 : k);
}

void window_cloud(const PointClouds& c, int first, int k, std::vector<double>& xyz, std::vector<double>& w) {
    const size_t n = size_t(k) * c.points;
    xyz.resize(3 * n);
    w.resize(n);
    const float* src = c.frame(first);
    for (size_t i = 0; i < 3 * n; ++i) xyz[i] = src[i];
    for (int f = 0; f < k; ++f)
        for (int p = 0; p < c.points; ++p) w[size_t(f) * c.points + p] = c.weight.empty() ? 1.0 : c.weight[p];
}

void check_clips(const std::vector<PointClouds>& clips, int window) {
    if (clips.empty()) throw InputError("distance grid: no clips were given");
    if (window < 1) throw InputError("distance grid: the window must be at least 1 frame (got " + std::to_string(window) + ")");
    const PointClouds& first = clips[0];
    for (size_t c = 0; c < clips.size(); ++c) {
        const PointClouds& pc = clips[c];
        const std::string name = "clip " + std::to_string(c);
        if (pc.frames <= 0 || pc.points <= 0) throw InputError("distance grid: " + name + " is empty (no frames or no points)");
        if (pc.xyz.size() != size_t(pc.frames) * pc.points * 3)
            throw InputError("distance grid: " + name + " has " + std::to_string(pc.xyz.size()) +
                             " coordinates, expected frames x points x 3");
        if (pc.frames == 1) throw InputError("distance grid: " + name + " has only one frame; it needs at least 2");
        if (window > pc.frames)
            throw InputError("distance grid: the window (" + std::to_string(window) + " frames) is longer than " + name +
                             " (" + std::to_string(pc.frames) + " frames)");
        if (pc.points != first.points)
            throw InputError("distance grid: " + name + " has " + std::to_string(pc.points) + " points but clip 0 has " +
                             std::to_string(first.points) + "; all clips need the same points");
        if (!pc.weight.empty() && pc.weight.size() != size_t(pc.points))
            throw InputError("distance grid: " + name + " has " + std::to_string(pc.weight.size()) + " weights for " +
                             std::to_string(pc.points) + " points");
        double sum = 0;
        for (size_t p = 0; p < size_t(pc.points); ++p) {
            const float w = pc.weight.empty() ? 1.0f : pc.weight[p];
            const float w0 = first.weight.empty() ? 1.0f : first.weight[p];
            if (!std::isfinite(w) || w < 0) throw InputError("distance grid: " + name + " has a negative or non-finite weight");
            if (w != w0) throw InputError("distance grid: " + name + " weighs its points differently from clip 0");
            sum += w;
        }
        if (!(sum > 0)) throw InputError("distance grid: all point weights are zero");
        // One sum first: NaN or an infinity anywhere makes it non-finite, and floats summed in a
        // double cannot overflow. Only then look for the frame to name. (A short loop: in the
        // browser the per-value test made V8 optimize this whole function on every build.)
        double sum_xyz = 0;
        for (float v : pc.xyz) sum_xyz += v;
        if (!std::isfinite(sum_xyz))
            for (int f = 0; f < pc.frames; ++f) {
                const float* x = pc.frame(f);
                for (int i = 0; i < 3 * pc.points; ++i)
                    if (!std::isfinite(x[i]))
                        throw InputError("distance grid: frame " + std::to_string(f) + " of clip " + std::to_string(c) +
                                         " has a non-finite coordinate");
            }
    }
}

}  // namespace mograph
