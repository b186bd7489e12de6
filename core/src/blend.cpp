#include "mograph/blend.hpp"

#include <string>
#include <vector>

#include "mograph/error.hpp"
#include "mograph/kinematics.hpp"

namespace mograph {

double alpha(int p, int k) {
    if (p <= 1) return 1.0;
    if (p >= k) return 0.0;
    double s = double(p + 1) / double(k);
    return 2 * s * s * s - 3 * s * s + 1;
}

void transform_frame(Motion& m, int f, const PlanarTransform& t) {
    m.root_position[f] = t.apply(m.root_position[f]);
    m.rot(f, 0) = t.apply(m.rot(f, 0));
}

namespace {

void check_frames(const Motion& m, int first, int k) {
    if (first < 0 || first + k > m.frames())
        throw InputError("blend_transition: frames " + std::to_string(first) + ".." + std::to_string(first + k - 1) +
                         " are outside '" + m.name + "' (" + std::to_string(m.frames()) + " frames)");
}

Vec3 translation_of(const Motion& m, int f, int j) {
    return m.translation.empty() ? Vec3::Zero() : m.translation[size_t(f) * m.joints() + j];
}

// Frame p of the transition: a's frame fa weighted alpha(p, k), b's frame fb (aligned) the rest.
void blend_frame(Motion& out, int p, int k, const Motion& a, int fa, const Motion& b, int fb,
                 const PlanarTransform& align_b) {
    const int J = a.joints();
    const double w = alpha(p, k);  // weight of a
    const Vec3 rb = align_b.apply(b.root_position[fb]);
    const Quat qb = align_b.apply(b.rot(fb, 0));
    if (w == 1.0) {
        out.root_position[p] = a.root_position[fa];
        for (int j = 0; j < J; ++j) out.rot(p, j) = a.rot(fa, j);
    } else if (w == 0.0) {
        out.root_position[p] = rb;
        out.rot(p, 0) = qb;
        for (int j = 1; j < J; ++j) out.rot(p, j) = b.rot(fb, j);
    } else {
        out.root_position[p] = w * a.root_position[fa] + (1 - w) * rb;
        out.rot(p, 0) = slerp(a.rot(fa, 0), qb, 1 - w);
        for (int j = 1; j < J; ++j) out.rot(p, j) = slerp(a.rot(fa, j), b.rot(fb, j), 1 - w);
    }
    if (!out.translation.empty())
        for (int j = 0; j < J; ++j)
            out.translation[size_t(p) * J + j] =
                w == 1.0 ? translation_of(a, fa, j)
                : w == 0.0 ? translation_of(b, fb, j)
                           : Vec3(w * translation_of(a, fa, j) + (1 - w) * translation_of(b, fb, j));
}

// When the body hangs from a ground joint below the root (a ROOT that stands still), blending in
// the root's frame would swing the body around the origin: the two roots are far apart after the
// alignment. So the ground joint's world pose is blended like a root's (position lerp, rotation
// slerp) and its local rotation and translation are set to reach that pose from its blended parent.
void blend_ground(Motion& out, int p, double w, const Motion& a, int fa, const Motion& b, int fb,
                  const PlanarTransform& align_b) {
    const int g = a.skeleton.ground_joint, J = out.joints();
    const Vec3 pos = w * ground_position(a, fa) + (1 - w) * align_b.apply(ground_position(b, fb));
    const Quat rot = slerp(ground_rotation(a, fa), align_b.apply(ground_rotation(b, fb)), 1 - w);
    std::vector<Vec3> wp;
    std::vector<Quat> wr;
    forward_kinematics(out, p, wp, wr);
    const int parent = out.skeleton.joints[size_t(g)].parent;
    const Quat inv = wr[size_t(parent)].conjugate();
    out.rot(p, g) = inv * rot;
    out.translation[size_t(p) * J + g] = inv * (pos - wp[size_t(parent)]) - out.skeleton.joints[size_t(g)].offset;
}

}  // namespace

Motion blend_transition(const Motion& a, int a_first, const Motion& b, int b_first, int k,
                        const PlanarTransform& align_b) {
    if (k < 1) throw InputError("blend_transition: transition length must be at least 1 frame");
    if (a.joints() != b.joints())
        throw InputError("blend_transition: '" + a.name + "' has " + std::to_string(a.joints()) +
                         " joints but '" + b.name + "' has " + std::to_string(b.joints()));
    check_frames(a, a_first, k);
    check_frames(b, b_first, k);
    const int J = a.joints();
    const int g = a.skeleton.ground_joint;
    const bool below_root = g > 0 && g < J && b.skeleton.ground_joint == g;
    const bool translated = !a.translation.empty() || !b.translation.empty() || below_root;

    Motion out;
    out.name = a.name + " -> " + b.name;
    out.format = a.format;
    out.skeleton = a.skeleton;
    out.fps = a.fps;
    out.unit_scale = a.unit_scale;
    out.unit = a.unit;
    out.root_position.resize(k);
    out.rotation.resize(size_t(k) * J);
    if (translated) out.translation.resize(size_t(k) * J);
    for (int p = 0; p < k; ++p) {
        blend_frame(out, p, k, a, a_first + p, b, b_first + p, align_b);
        const double w = alpha(p, k);
        if (below_root && w != 1.0 && w != 0.0) blend_ground(out, p, w, a, a_first + p, b, b_first + p, align_b);
    }
    return out;
}

}  // namespace mograph
