#include "mograph/body_mesh.hpp"

#include <algorithm>
#include <cmath>

namespace mograph {

namespace {

constexpr int kSides = 6;
// cos and sin of k * 60 degrees, written out so that the mesh is the same bits everywhere.
constexpr double kCos[kSides] = {1, 0.5, -0.5, -1, -0.5, 0.5};
constexpr double kSin[kSides] = {0, 0.86602540378443864676, 0.86602540378443864676, 0,
                                 -0.86602540378443864676, -0.86602540378443864676};

void put_vertex(BodyMesh& b, const Vec3& p, const Vec3& n, int joint) {
    b.position.insert(b.position.end(), {float(p.x()), float(p.y()), float(p.z())});
    b.normal.insert(b.normal.end(), {float(n.x()), float(n.y()), float(n.z())});
    b.joint.push_back(uint16_t(joint));
}

// Two unit vectors perpendicular to the unit axis a (and to each other).
void frame_around(const Vec3& a, Vec3& u, Vec3& v) {
    Vec3 helper = std::abs(a.y()) < 0.9 ? Vec3(0, 1, 0) : Vec3(1, 0, 0);
    u = a.cross(helper).normalized();
    v = a.cross(u);
}

// One capsule from `from` to `to`: tip, ring at 20 %, ring at 80 % (a little thinner), tip.
void add_capsule(BodyMesh& b, const Vec3& from, const Vec3& to, int joint) {
    Vec3 d = to - from;
    double len = d.norm();
    Vec3 a = d / len, u, v;
    frame_around(a, u, v);
    double r = std::clamp(0.18 * len, 0.015, 0.06);
    uint32_t base = uint32_t(b.vertices());
    put_vertex(b, from, -a, joint);
    const double at[2] = {0.2, 0.8}, radius[2] = {r, 0.8 * r};
    for (int ring = 0; ring < 2; ++ring)
        for (int k = 0; k < kSides; ++k) {
            Vec3 out = kCos[k] * u + kSin[k] * v;
            put_vertex(b, from + at[ring] * d + radius[ring] * out, out, joint);
        }
    put_vertex(b, to, a, joint);
    uint32_t tip0 = base, ring0 = base + 1, ring1 = base + 1 + kSides, tip1 = base + 1 + 2 * kSides;
    for (uint32_t k = 0; k < uint32_t(kSides); ++k) {
        uint32_t k1 = (k + 1) % uint32_t(kSides);
        b.index.insert(b.index.end(), {tip0, ring0 + k1, ring0 + k});
        b.index.insert(b.index.end(), {ring0 + k, ring0 + k1, ring1 + k1});
        b.index.insert(b.index.end(), {ring0 + k, ring1 + k1, ring1 + k});
        b.index.insert(b.index.end(), {ring1 + k, ring1 + k1, tip1});
    }
}

}  // namespace

BodyMesh make_body(const Skeleton& sk, const std::vector<Vec3>& pos) {
    BodyMesh b;
    for (int j = 0; j < sk.size(); ++j) {
        int p = sk.joints[size_t(j)].parent;
        if (p < 0 || (pos[size_t(j)] - pos[size_t(p)]).norm() < 0.005) continue;
        add_capsule(b, pos[size_t(p)], pos[size_t(j)], p);
    }
    return b;
}

}  // namespace mograph
