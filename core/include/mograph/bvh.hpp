// BVH (Biovision hierarchy) motion: parse bytes into a Motion in metres, and write one back.
//
// Reading follows each joint's CHANNELS line: the rotation order is the listed order, applied
// intrinsically (R = R(c1) * R(c2) * R(c3), kinematics.hpp euler_rotation); position channels
// may come in any order on any joint. The root's world position is its OFFSET plus its position
// channels; a non-root joint's position channels go into Motion::translation (added to OFFSET).
// End Sites are kept as joints with end_site = true, named "<parent>_end".
// Every problem in the text is a ParseError naming the file and the line.
#pragma once
#include <string>
#include <string_view>

#include "mograph/motion.hpp"

namespace mograph {

// With unit_scale = 0 the loader measures the rest pose (offsets only, all rotations zero): its
// largest extent along x, y or z, which is the standing height for a standing or T-pose rest
// pose whatever the up axis; frame 0 when the rest pose is flat (all offsets zero).
struct BvhOptions {
    double unit_scale = 0;    // metres per file unit; 0 = detect from the skeleton's height
    bool drop_tpose = false;  // drop frame 0 (the cgspeed conversions prepend a T-pose)
};

// Sizes are bounded by limits() (limits.hpp: max_joints, max_frames, max_poses, max_line_bytes).
Motion parse_bvh(std::string_view text, const std::string& name = "<memory>", const BvhOptions& = {});
Motion load_bvh(const std::string& path, const BvhOptions& = {});  // read_file + parse_bvh

// The motion as BVH text in metres. Each joint keeps its stored channel list; joints without one
// (ASF, synthetic) get "Xposition Yposition Zposition Zrotation Xrotation Yrotation" on the root
// and "Zrotation Xrotation Yrotation" elsewhere. Joints are written depth first, children in
// index order, so a skeleton whose indices are already depth first reads back index for index.
// BVH stores no End Site names: they read back as "<parent>_end". Throws InputError for a motion
// without joints or frames, or whose joint 0 is not the only root.
std::string write_bvh(const Motion& m);

// Unit detection: metres per unit for a skeleton `height` file units tall, choosing among
// m, cm, mm, inch and CMU ASF units (1/0.45 inch) the one that gives 1.0-2.5 m; `unit` gets
// its name. Heights that fit none get the unit closest to 1.7 m (on a log scale).
double detect_unit_scale(double height, std::string& unit);

// Euler angles (radians) a[0..2] with R(axes[0], a[0]) * R(axes[1], a[1]) * R(axes[2], a[2]) = q,
// for three distinct axes (0 = x, 1 = y, 2 = z). The inverse of euler_rotation.
void euler_angles(const Quat& q, const int axes[3], double angles[3]);

}  // namespace mograph
