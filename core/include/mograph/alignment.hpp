// Seed Eq.1: the planar rigid motion (rotation about +Y, translation on the ground) that best maps
// one weighted point cloud onto another, in closed form.
#pragma once
#include "mograph/motion.hpp"

namespace mograph {

// p = T q: rotate q about +Y by theta, then translate by (x0, 0, z0):
//   x = x' cos(theta) + z' sin(theta) + x0,   y = y',   z = -x' sin(theta) + z' cos(theta) + z0.
// (The rotation is yaw_rotation(theta) of kinematics.hpp.)
struct PlanarTransform {
    double theta = 0, x0 = 0, z0 = 0;

    Vec3 apply(const Vec3& q) const;
    Quat apply(const Quat& q) const;              // yaw(theta) * q: a root orientation
    PlanarTransform compose(const PlanarTransform& inner) const;  // this after inner
    PlanarTransform inverse() const;
};

// The weighted sums Eq.1 needs; p are the target points (unprimed), q the moved ones (primed).
struct AlignmentSums {
    double w = 0;             // sum w
    double x = 0, z = 0;      // sum w x, sum w z            (the paper's x-bar, z-bar)
    double xq = 0, zq = 0;    // sum w x', sum w z'
    double dot = 0;           // sum w (x x' + z z')
    double cross = 0;         // sum w (x z' - x' z)
};

// Eq.1 in closed form from the sums (atan2 instead of atan, so theta is in the right quadrant):
//   theta = atan2(cross - (x zq - xq z)/w, dot - (x xq + z zq)/w)
//   x0 = (x - xq cos theta - zq sin theta)/w,   z0 = (z + xq sin theta - zq cos theta)/w
PlanarTransform eq1_transform(const AlignmentSums& s);

// The transform T minimising sum_i w_i |p_i - T q_i|^2 over n points (xyz triples), w may be null
// (all 1). Sums are accumulated in double.
PlanarTransform align(const float* p, const float* q, const float* w, int n);
PlanarTransform align(const double* p, const double* q, const double* w, int n);

// sum_i w_i |p_i - T q_i|^2 (w null = all 1).
double aligned_distance(const float* p, const float* q, const float* w, int n, const PlanarTransform& t);
double aligned_distance(const double* p, const double* q, const double* w, int n, const PlanarTransform& t);

}  // namespace mograph
