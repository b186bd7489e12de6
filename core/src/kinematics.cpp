#include "mograph/kinematics.hpp"

#include <algorithm>
#include <cmath>

#include "mograph/detmath.hpp"
#include "mograph/error.hpp"

namespace mograph {

Quat axis_rotation(int axis, double angle) {
    double h = 0.5 * angle;
    double s = det::sin(h), c = det::cos(h);
    switch (axis) {
        case 0: return Quat(c, s, 0, 0);
        case 1: return Quat(c, 0, s, 0);
        default: return Quat(c, 0, 0, s);
    }
}

Quat euler_rotation(const int axes[3], const double angles[3]) {
    return axis_rotation(axes[0], angles[0]) * axis_rotation(axes[1], angles[1]) *
           axis_rotation(axes[2], angles[2]);
}

Quat yaw_rotation(double theta) { return axis_rotation(1, theta); }

double yaw_of(const Quat& q) {
    Vec3 f = q * Vec3(0, 0, 1);
    return det::atan2(f.x(), f.z());
}

void forward_kinematics(const Motion& m, int f, std::vector<Vec3>& pos, std::vector<Quat>& rot) {
    const int J = m.joints();
    pos.resize(J);
    rot.resize(J);
    for (int j = 0; j < J; ++j) {
        const Joint& jt = m.skeleton.joints[j];
        const Quat& local = m.rot(f, j);
        if (jt.parent < 0) {
            pos[j] = m.root_position[f];
            rot[j] = local;
        } else {
            pos[j] = pos[jt.parent] + rot[jt.parent] * m.local_offset(f, j);
            rot[j] = rot[jt.parent] * local;
        }
    }
}

std::vector<Vec3> forward_kinematics(const Motion& m, int f) {
    std::vector<Vec3> pos;
    std::vector<Quat> rot;
    forward_kinematics(m, f, pos, rot);
    return pos;
}

Quat slerp(const Quat& a, const Quat& b0, double t) {
    Quat b = b0;
    double d = a.dot(b);
    if (d < 0) { b.coeffs() = -b.coeffs(); d = -d; }
    if (d > 0.9995) {  // nearly equal: normalized lerp avoids dividing by sin(~0)
        Quat r;
        r.coeffs() = a.coeffs() * (1 - t) + b.coeffs() * t;
        return r.normalized();
    }
    double theta = det::acos(std::min(1.0, d));
    double s = det::sin(theta);
    double wa = det::sin((1 - t) * theta) / s, wb = det::sin(t * theta) / s;
    Quat r;
    r.coeffs() = a.coeffs() * wa + b.coeffs() * wb;
    return r;
}

namespace {
// Sample times for resampling: 0, 1/fps, ... up to the source duration.
int resampled_count(int frames, double src_fps, double fps) {
    if (!(fps > 0) || !std::isfinite(fps)) throw InputError("resample: target fps must be a positive number");
    if (frames <= 0) throw InputError("resample: the motion has no frames");
    double duration = (frames - 1) / src_fps;
    return int(std::floor(duration * fps + 1e-9)) + 1;
}
}  // namespace

Motion resample(const Motion& m, double fps) {
    const int n = resampled_count(m.frames(), m.fps, fps);
    Motion out = m;
    out.fps = fps;
    out.root_position.resize(n);
    out.rotation.resize(size_t(n) * m.joints());
    for (int i = 0; i < n; ++i) {
        double src = i * m.fps / fps;
        int f0 = std::min(int(std::floor(src)), m.frames() - 1);
        int f1 = std::min(f0 + 1, m.frames() - 1);
        double t = src - f0;
        out.root_position[i] = m.root_position[f0] * (1 - t) + m.root_position[f1] * t;
        for (int j = 0; j < m.joints(); ++j) out.rot(i, j) = slerp(m.rot(f0, j), m.rot(f1, j), t);
    }
    if (!m.translation.empty()) {
        const size_t J = size_t(m.joints());
        out.translation.resize(size_t(n) * J);
        for (int i = 0; i < n; ++i) {
            double src = i * m.fps / fps;
            int f0 = std::min(int(std::floor(src)), m.frames() - 1);
            int f1 = std::min(f0 + 1, m.frames() - 1);
            double t = src - f0;
            for (size_t j = 0; j < J; ++j)
                out.translation[i * J + j] = m.translation[f0 * J + j] * (1 - t) + m.translation[f1 * J + j] * t;
        }
    }
    return out;
}

MarkerMotion resample(const MarkerMotion& m, double fps) {
    const int n = resampled_count(m.frames(), m.fps, fps);
    const int M = m.markers();
    MarkerMotion out = m;
    out.fps = fps;
    out.position.resize(size_t(n) * M);
    out.filled.assign(size_t(n) * M, 0);
    out.gaps.clear();  // gap frame numbers refer to the source rate; the per-sample flags stay
    for (int i = 0; i < n; ++i) {
        double src = i * m.fps / fps;
        int f0 = std::min(int(std::floor(src)), m.frames() - 1);
        int f1 = std::min(f0 + 1, m.frames() - 1);
        double t = src - f0;
        for (int k = 0; k < M; ++k) {
            out.at(i, k) = m.at(f0, k) * (1 - t) + m.at(f1, k) * t;
            if (!m.filled.empty())
                out.filled[size_t(i) * M + k] = m.filled[size_t(f0) * M + k] | m.filled[size_t(f1) * M + k];
        }
    }
    return out;
}

namespace {
// World position and rotation of joint j in frame f, walking only the chain from the root to j.
void chain_pose(const Motion& m, int f, int j, Vec3& pos, Quat& rot) {
    if (j <= 0 || j >= m.joints()) {
        pos = m.root_position[size_t(f)];
        rot = m.rot(f, 0);
        return;
    }
    int chain[64];
    int n = 0;
    for (int k = j; k > 0 && n < 64; k = m.skeleton.joints[size_t(k)].parent) chain[n++] = k;
    if (n == 64) {  // a deep chain (a hostile --root-joint): full forward kinematics
        std::vector<Vec3> p;
        std::vector<Quat> r;
        forward_kinematics(m, f, p, r);
        pos = p[size_t(j)];
        rot = r[size_t(j)];
        return;
    }
    pos = m.root_position[size_t(f)];
    rot = m.rot(f, 0);
    for (int i = n - 1; i >= 0; --i) {
        pos = pos + rot * m.local_offset(f, chain[i]);
        rot = rot * m.rot(f, chain[i]);
    }
}
int ground_of(const Motion& m) {
    const int g = m.skeleton.ground_joint;
    return g > 0 && g < m.joints() ? g : 0;
}
}  // namespace

Vec3 ground_position(const Motion& m, int f) {
    Vec3 p;
    Quat q;
    chain_pose(m, f, ground_of(m), p, q);
    return p;
}

Quat ground_rotation(const Motion& m, int f) {
    Vec3 p;
    Quat q;
    chain_pose(m, f, ground_of(m), p, q);
    return q;
}

double ground_heading(const Motion& m, int f) { return yaw_of(ground_rotation(m, f)); }

int detect_ground_joint(const Motion& m) {
    constexpr double kMoves = 0.01;  // metres
    const int F = m.frames(), J = m.joints();
    if (F == 0 || J == 0) return 0;
    for (int f = 1; f < F; ++f)
        if ((m.root_position[size_t(f)] - m.root_position[0]).norm() > kMoves) return 0;
    if (m.translation.empty()) return 0;
    std::vector<int> depth(size_t(J), 0);
    int deepest = 0;
    for (int j = 1; j < J; ++j) {
        depth[size_t(j)] = depth[size_t(m.skeleton.joints[size_t(j)].parent)] + 1;
        deepest = std::max(deepest, depth[size_t(j)]);
    }
    auto moves = [&](int j) {
        for (int f = 1; f < F; ++f)
            if ((m.translation[size_t(f) * J + j] - m.translation[size_t(j)]).norm() > kMoves) return true;
        return false;
    };
    for (int d = 1; d <= deepest; ++d)
        for (int j = 1; j < J; ++j)
            if (depth[size_t(j)] == d && !m.skeleton.joints[size_t(j)].end_site && moves(j)) return j;
    return 0;
}

void set_ground_joint(Motion& m, const std::string& name) {
    const int j = m.skeleton.find(name);
    if (j < 0) {
        std::string names;
        for (int k = 0; k < m.joints() && k < 12; ++k) names += (k ? ", " : "") + m.skeleton.joints[size_t(k)].name;
        if (m.joints() > 12) names += ", ...";
        throw InputError(m.name + ": --root-joint '" + name + "' is not a joint of this skeleton (" + names + ")");
    }
    m.skeleton.ground_joint = j;
}

std::pair<int, int> first_far_joint(const Motion& m, double limit) {
    const int F = m.frames(), J = m.joints();
    // reach[j]: an upper bound of |world(j) - root| (rotations keep lengths).
    std::vector<double> reach(size_t(J), 0.0);
    std::vector<Vec3> pos;
    std::vector<Quat> rot;
    for (int f = 0; f < F; ++f) {
        double longest = 0;
        for (int j = 1; j < J; ++j) {
            reach[size_t(j)] = reach[size_t(m.skeleton.joints[size_t(j)].parent)] + m.local_offset(f, j).norm();
            longest = std::max(longest, reach[size_t(j)]);
        }
        if (m.root_position[size_t(f)].norm() + longest <= limit) continue;
        forward_kinematics(m, f, pos, rot);
        for (int j = 0; j < J; ++j)
            if (!(pos[size_t(j)].norm() <= limit)) return {f, j};
    }
    return {-1, -1};
}

std::vector<Vec3> root_trajectory(const Motion& m) {
    std::vector<Vec3> out(m.frames());
    for (int f = 0; f < m.frames(); ++f) {
        const Vec3 p = ground_position(m, f);
        out[f] = Vec3(p.x(), 0, p.z());
    }
    return out;
}

std::vector<double> root_heading(const Motion& m) {
    std::vector<double> out(m.frames());
    for (int f = 0; f < m.frames(); ++f) out[f] = ground_heading(m, f);
    return out;
}

std::vector<double> bone_lengths(const Motion& m, int f) {
    auto pos = forward_kinematics(m, f);
    std::vector<double> out;
    for (int j = 1; j < m.joints(); ++j) out.push_back((pos[j] - pos[m.skeleton.joints[j].parent]).norm());
    return out;
}

namespace {
double median(std::vector<double> v) {
    if (v.empty()) return 0;
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
}
}  // namespace

double standing_height(const Motion& m) {
    std::vector<double> h;
    std::vector<Vec3> pos;
    std::vector<Quat> rot;
    for (int f = 0; f < m.frames(); ++f) {
        forward_kinematics(m, f, pos, rot);
        double lo = pos[0].y(), hi = lo;
        for (auto& p : pos) { lo = std::min(lo, p.y()); hi = std::max(hi, p.y()); }
        h.push_back(hi - lo);
    }
    return median(h);
}

double standing_height(const MarkerMotion& m) {
    std::vector<double> h;
    for (int f = 0; f < m.frames(); ++f) {
        double lo = 1e300, hi = -1e300;
        for (int k = 0; k < m.markers(); ++k) { lo = std::min(lo, m.at(f, k).y()); hi = std::max(hi, m.at(f, k).y()); }
        if (m.markers()) h.push_back(hi - lo);
    }
    return median(h);
}

double distance_travelled(const Motion& m) {
    double d = 0;
    Vec3 prev = m.frames() ? ground_position(m, 0) : Vec3::Zero();
    for (int f = 1; f < m.frames(); ++f) {
        const Vec3 p = ground_position(m, f);
        d += det::hypot(p.x() - prev.x(), p.z() - prev.z());
        prev = p;
    }
    return d;
}

double distance_travelled(const MarkerMotion& m) {
    double d = 0;
    Vec3 prev = Vec3::Zero();
    for (int f = 0; f < m.frames(); ++f) {
        Vec3 c = Vec3::Zero();
        for (int k = 0; k < m.markers(); ++k) c += m.at(f, k);
        if (m.markers()) c /= m.markers();
        if (f > 0) d += det::hypot(c.x() - prev.x(), c.z() - prev.z());
        prev = c;
    }
    return d;
}

}  // namespace mograph
