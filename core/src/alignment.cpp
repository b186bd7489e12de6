#include "mograph/alignment.hpp"

#include "mograph/detmath.hpp"
#include "mograph/kinematics.hpp"

namespace mograph {

Vec3 PlanarTransform::apply(const Vec3& q) const {
    const double c = det::cos(theta), s = det::sin(theta);
    return Vec3(q.x() * c + q.z() * s + x0, q.y(), -q.x() * s + q.z() * c + z0);
}

Quat PlanarTransform::apply(const Quat& q) const { return yaw_rotation(theta) * q; }

PlanarTransform PlanarTransform::compose(const PlanarTransform& inner) const {
    // this(inner(q)) = R(theta) (R(inner.theta) q + t_inner) + t = R(theta + inner.theta) q + R t_inner + t
    const Vec3 t = apply(Vec3(inner.x0, 0, inner.z0));
    double th = theta + inner.theta;
    if (th > det::kPi) th -= 2 * det::kPi;
    if (th < -det::kPi) th += 2 * det::kPi;
    return {th, t.x(), t.z()};
}

PlanarTransform PlanarTransform::inverse() const {
    // q = R(-theta) (p - t)
    const PlanarTransform r{-theta, 0, 0};
    const Vec3 t = r.apply(Vec3(-x0, 0, -z0));
    return {-theta, t.x(), t.z()};
}

PlanarTransform eq1_transform(const AlignmentSums& s) {
    PlanarTransform t;
    if (!(s.w > 0)) return t;
    const double num = s.cross - (s.x * s.zq - s.xq * s.z) / s.w;
    const double den = s.dot - (s.x * s.xq + s.z * s.zq) / s.w;
    t.theta = det::atan2(num, den);
    const double c = det::cos(t.theta), sn = det::sin(t.theta);
    t.x0 = (s.x - s.xq * c - s.zq * sn) / s.w;
    t.z0 = (s.z + s.xq * sn - s.zq * c) / s.w;
    return t;
}

namespace {
template <class T>
AlignmentSums sums(const T* p, const T* q, const T* w, int n) {
    AlignmentSums s;
    for (int i = 0; i < n; ++i) {
        const double wi = w ? double(w[i]) : 1.0;
        const double x = p[3 * i], z = p[3 * i + 2], xq = q[3 * i], zq = q[3 * i + 2];
        s.w += wi;
        s.x += wi * x;
        s.z += wi * z;
        s.xq += wi * xq;
        s.zq += wi * zq;
        s.dot += wi * (x * xq + z * zq);
        s.cross += wi * (x * zq - xq * z);
    }
    return s;
}

template <class T>
double distance(const T* p, const T* q, const T* w, int n, const PlanarTransform& t) {
    const double c = det::cos(t.theta), s = det::sin(t.theta);
    double d = 0;
    for (int i = 0; i < n; ++i) {
        const double wi = w ? double(w[i]) : 1.0;
        const double xq = q[3 * i], yq = q[3 * i + 1], zq = q[3 * i + 2];
        const double dx = double(p[3 * i]) - (xq * c + zq * s + t.x0);
        const double dy = double(p[3 * i + 1]) - yq;
        const double dz = double(p[3 * i + 2]) - (-xq * s + zq * c + t.z0);
        d += wi * (dx * dx + dy * dy + dz * dz);
    }
    return d;
}
}  // namespace

PlanarTransform align(const float* p, const float* q, const float* w, int n) { return eq1_transform(sums(p, q, w, n)); }
PlanarTransform align(const double* p, const double* q, const double* w, int n) { return eq1_transform(sums(p, q, w, n)); }

double aligned_distance(const float* p, const float* q, const float* w, int n, const PlanarTransform& t) {
    return distance(p, q, w, n, t);
}
double aligned_distance(const double* p, const double* q, const double* w, int n, const PlanarTransform& t) {
    return distance(p, q, w, n, t);
}

}  // namespace mograph
