// Forward kinematics, rotations from Euler channels, resampling, root trajectory and heading.
#pragma once
#include "mograph/motion.hpp"
#include <string>
#include <utility>
#include <vector>

namespace mograph {

// Rotation of `angle` radians about the x, y or z axis (deterministic trig, see detmath.hpp).
Quat axis_rotation(int axis /*0=x,1=y,2=z*/, double angle);
// Intrinsic rotation in the listed order: R = R(axes[0], a[0]) * R(axes[1], a[1]) * R(axes[2], a[2]).
Quat euler_rotation(const int axes[3], const double angles[3]);
// Rotation about Y by theta: the planar rotation the motion graph uses.
Quat yaw_rotation(double theta);
// Heading of a rotation on the ground plane: the angle about +Y of its forward axis (+Z rotated),
// atan2(fwd.x, fwd.z). Zero means facing +Z.
double yaw_of(const Quat& q);

// World positions of every joint (end sites included) in frame f.
std::vector<Vec3> forward_kinematics(const Motion& m, int f);
// World positions and world rotations of every joint in frame f.
void forward_kinematics(const Motion& m, int f, std::vector<Vec3>& pos, std::vector<Quat>& rot);

// Resample to `fps`: rotations slerp, root position lerp. Frame 0 stays; the last sample is the
// last time <= duration. Throws InputError for fps <= 0 or an empty motion.
Motion resample(const Motion& m, double fps);
MarkerMotion resample(const MarkerMotion& m, double fps);

// ---- the ground joint (Skeleton::ground_joint) ----------------------------------------------
// World position, world rotation and heading (yaw_of) of the ground joint in frame f: what the
// trajectory, the distance, graph edges (dx, dz, dyaw), the learner's poses and the reward use.
Vec3 ground_position(const Motion& m, int f);
Quat ground_rotation(const Motion& m, int f);
double ground_heading(const Motion& m, int f);

// Which joint carries the body's translation. The rule (metres, after unit conversion):
// - the ROOT, when its world position moves by more than 1 cm over the clip
//   (max over frames of |root(f) - root(0)| > 0.01 m);
// - otherwise the first joint, in breadth-first order (smallest depth, then file order), whose
//   own translation (position channels: Motion::translation) moves by more than 1 cm;
// - otherwise the ROOT (nothing moves).
// So a file whose ROOT stays at the origin while its child "Hips" walks gives Hips.
int detect_ground_joint(const Motion& m);
// Sets skeleton.ground_joint to the joint named `name`; InputError naming the motion and the
// joints it has when there is none.
void set_ground_joint(Motion& m, const std::string& name);

// The first (frame, joint) farther than `limit` metres from the origin, or {-1, -1}. Exact (world
// positions by forward kinematics) but cheap: a frame is only walked joint by joint when the
// root's distance plus the longest chain of offsets (and translations) could exceed the limit.
std::pair<int, int> first_far_joint(const Motion& m, double limit);

// Ground joint position projected on the ground (y = 0) per frame, and its heading (yaw_of).
// (The ROOT for most files; see ground_joint.)
std::vector<Vec3> root_trajectory(const Motion& m);
std::vector<double> root_heading(const Motion& m);

// Lengths of every bone (joint j > 0: |world(j) - world(parent j)|) in frame f.
std::vector<double> bone_lengths(const Motion& m, int f);

// Spherical linear interpolation, shortest path, deterministic (detmath).
Quat slerp(const Quat& a, const Quat& b, double t);

// Standing height: the largest vertical extent of the joint cloud over the frames,
// measured as the median over frames of (max y - min y). Robust to a few odd frames.
double standing_height(const Motion& m);
double standing_height(const MarkerMotion& m);
// Distance travelled by the ground joint on the ground plane (sum of per-frame steps).
double distance_travelled(const Motion& m);
double distance_travelled(const MarkerMotion& m);  // mean of the markers' centroid path

}  // namespace mograph
