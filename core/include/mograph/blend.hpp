// Transition clips (seed Eq.2-3): k frames that fade from one clip into another.
#pragma once
#include "mograph/alignment.hpp"
#include "mograph/motion.hpp"

namespace mograph {

// Eq.3, exactly as the seed gives it:
//   alpha(p) = 1                                   for p <= 1
//            = 2((p+1)/k)^3 - 3((p+1)/k)^2 + 1      for 1 < p < k
//            = 0                                   for k <= p
// At p = k-1, (p+1)/k = 1 and the cubic gives 2 - 3 + 1 = 0: the last blended frame is purely
// the second clip, i.e. exactly (aligned) b[j], the to-node's pose. Frames 0 and 1 are purely the
// first clip (a[i], a[i+1]), so the edge starts exactly at its from-node's pose.
double alpha(int p, int k);

// Eq.2 for skeletons: tf(p) = alpha(p) a[a_first + p] + (1 - alpha(p)) T b[b_first + p],
// p = 0..k-1, where T = align_b (Eq.1, maps b's window onto a's) is applied to b's root position
// and root rotation first. Root positions lerp, joint rotations slerp (kinematics.hpp), non-root
// translations (BVH position channels, markers stored as joints) lerp. Where alpha is exactly 1
// or 0 the frame is copied, so the endpoints are bit-exact. The result is in a's coordinates,
// with a's skeleton, name "<a> -> <b>". When the ground joint (Skeleton::ground_joint) is below
// the root, its world pose is blended like a root's instead (the root may stand still at the
// origin, far from the body). Throws InputError if a window leaves its clip, k < 1, or
// the skeletons have different joint counts.
Motion blend_transition(const Motion& a, int a_first, const Motion& b, int b_first, int k,
                        const PlanarTransform& align_b);

// Apply a planar transform to frame f of m in place (root position and root rotation).
void transform_frame(Motion& m, int f, const PlanarTransform& t);

}  // namespace mograph
