#include "mograph/markers.hpp"

#include "mograph/detmath.hpp"
#include "mograph/error.hpp"
#include "mograph/kinematics.hpp"

namespace mograph {

std::string marker_base_name(const std::string& label) {
    size_t c = label.rfind(':');
    return c == std::string::npos ? label : label.substr(c + 1);
}

int find_marker(const MarkerMotion& m, const std::string& base) {
    auto up = [](std::string s) {
        for (char& c : s)
            if (c >= 'a' && c <= 'z') c = char(c - 'a' + 'A');
        return s;
    };
    const std::string want = up(base);
    for (int k = 0; k < m.markers(); ++k)
        if (up(marker_base_name(m.labels[k])) == want) return k;
    return -1;
}

namespace {

// Which markers make the root (the four pelvis markers present, else every marker seen at least
// once, else all), and which give the left-right axis.
struct RootMarkers {
    std::vector<int> centre, left, right;

    explicit RootMarkers(const MarkerMotion& mm) {
        const int F = mm.frames(), M = mm.markers();
        const int lf = find_marker(mm, "LFWT"), rf = find_marker(mm, "RFWT");
        const int lb = find_marker(mm, "LBWT"), rb = find_marker(mm, "RBWT");
        for (int k : {lf, rf, lb, rb})
            if (k >= 0) centre.push_back(k);
        for (int k : {lf, lb})
            if (k >= 0) left.push_back(k);
        for (int k : {rf, rb})
            if (k >= 0) right.push_back(k);
        if (!centre.empty()) return;
        for (int k = 0; k < M; ++k) {
            bool seen = mm.filled.empty();
            for (int f = 0; f < F && !seen; ++f) seen = !mm.filled[size_t(f) * M + k];
            if (seen) centre.push_back(k);
        }
        if (centre.empty())
            for (int k = 0; k < M; ++k) centre.push_back(k);
    }
};

Vec3 mean_of(const MarkerMotion& mm, int f, const std::vector<int>& ks) {
    Vec3 s = Vec3::Zero();
    for (int k : ks) s += mm.at(f, k);
    return Vec3(s / double(ks.size()));
}

}  // namespace

Motion markers_to_motion(const MarkerMotion& mm) {
    const int F = mm.frames(), M = mm.markers();
    if (F == 0 || M == 0) throw InputError("markers_to_motion: '" + mm.name + "' has no frames or no markers");

    for (const Vec3& p : mm.position)
        if (!p.allFinite())
            throw InputError("markers_to_motion: '" + mm.name + "' has missing (NaN) samples; load it with gaps filled");

    Motion out;
    out.name = mm.name;
    out.format = mm.format;
    out.fps = mm.fps;
    out.unit_scale = mm.unit_scale;
    out.unit = mm.unit;
    out.skeleton.joints.push_back({"root", -1, Vec3::Zero(), {}, false});
    for (int k = 0; k < M; ++k)
        out.skeleton.joints.push_back({mm.labels[k], 0, Vec3::Zero(),
                                       {Channel::Xposition, Channel::Yposition, Channel::Zposition}, false});
    const int J = M + 1;
    const RootMarkers rm(mm);

    out.root_position.resize(F);
    out.rotation.assign(size_t(F) * J, Quat::Identity());
    out.translation.assign(size_t(F) * J, Vec3::Zero());
    double yaw = 0;
    for (int f = 0; f < F; ++f) {
        const Vec3 root = mean_of(mm, f, rm.centre);
        if (!rm.left.empty() && !rm.right.empty()) {
            Vec3 lr = mean_of(mm, f, rm.left) - mean_of(mm, f, rm.right);
            Vec3 fwd = lr.cross(Vec3::UnitY());  // horizontal by construction
            if (fwd.norm() > 1e-9) yaw = det::atan2(fwd.x(), fwd.z());
        }
        const Quat q = yaw_rotation(yaw);
        const Quat qi = q.conjugate();
        out.root_position[f] = root;
        out.rot(f, 0) = q;
        for (int k = 0; k < M; ++k) out.translation[size_t(f) * J + k + 1] = qi * (mm.at(f, k) - root);
    }
    return out;
}

const char* marker_root_name(const MarkerMotion& m) {
    for (const char* p : {"LFWT", "RFWT", "LBWT", "RBWT"})
        if (find_marker(m, p) >= 0) return "pelvis";
    return "centroid";
}

}  // namespace mograph
