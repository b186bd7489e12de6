#include "mograph/blend.hpp"

#include <string>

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

Motion blend_transition(const Motion& a, int a_first, const Motion& b, int b_first, int k,
                        const PlanarTransform& align_b) {
    if (k < 1) throw InputError("blend_transition: transition length must be at least 1 frame");
    if (a.joints() != b.joints())
        throw InputError("blend_transition: '" + a.name + "' has " + std::to_string(a.joints()) +
                         " joints but '" + b.name + "' has " + std::to_string(b.joints()));
    if (a_first < 0 || a_first + k > a.frames())
        throw InputError("blend_transition: frames " + std::to_string(a_first) + ".." +
                         std::to_string(a_first + k - 1) + " are outside '" + a.name + "' (" +
                         std::to_string(a.frames()) + " frames)");
    if (b_first < 0 || b_first + k > b.frames())
        throw InputError("blend_transition: frames " + std::to_string(b_first) + ".." +
                         std::to_string(b_first + k - 1) + " are outside '" + b.name + "' (" +
                         std::to_string(b.frames()) + " frames)");
    const int J = a.joints();
    const bool translated = !a.translation.empty() || !b.translation.empty();
    auto translation = [](const Motion& m, int f, int j) -> Vec3 {
        return m.translation.empty() ? Vec3::Zero() : m.translation[size_t(f) * m.joints() + j];
    };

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
        const int fa = a_first + p, fb = b_first + p;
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
        if (translated)
            for (int j = 0; j < J; ++j)
                out.translation[size_t(p) * J + j] =
                    w == 1.0 ? translation(a, fa, j)
                    : w == 0.0 ? translation(b, fb, j)
                               : Vec3(w * translation(a, fa, j) + (1 - w) * translation(b, fb, j));
    }
    return out;
}

}  // namespace mograph
