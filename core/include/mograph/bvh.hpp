// BVH (Biovision hierarchy) motion: parse bytes into a Motion in metres, and write one back.
//
// Reading follows each joint's CHANNELS line: the rotation order is the listed order, applied
// intrinsically (R = R(c1) * R(c2) * R(c3), kinematics.hpp euler_rotation); position channels
// may come in any order on any joint. End Sites are kept as joints with end_site = true, named
// "<parent>_end". Every problem in the text is a ParseError naming the file and the line.
//
// Position channels and OFFSET. Readers disagree on how a joint's position channels combine
// with its OFFSET: three.js's BVHLoader ADDS them (root included); Blender and MotionBuilder
// REPLACE the OFFSET by them (root included: the ROOT OFFSET is then ignored). They agree when the
// OFFSET is zero, as in the CMU conversions. Where they differ the data tells which one the
// writer meant. The rule, per joint with position channels (BvhPositions::Auto):
//   replace when the channels sit nearer the OFFSET than the origin, i.e. when the median over
//   the frames of (channels . OFFSET) / |OFFSET|^2 is more than 1/2; add otherwise.
// So channels that repeat the OFFSET on every frame (game-industry files and MotionBuilder
// exports with 6 channels on every joint) give bones equal to the OFFSETs, not twice them; a
// ROOT with an OFFSET of about 1 m whose channels already hold absolute positions stands on the
// floor; and channels that hold small displacements from the OFFSET (and files written by
// earlier mograph versions: channel = root - OFFSET) are added. `--bvh-positions add|replace`
// (BvhOptions::positions) imposes one convention on every joint.
// Result: the root's world position is OFFSET + channels (add) or the channels (replace); a
// child's Motion::translation is the channels (add) or channels - OFFSET (replace), so
// Motion::local_offset = OFFSET + translation in both cases, and a translation table that is zero
// everywhere (channels equal to the OFFSETs) is dropped.
//
// After reading: frame rate in [limits().min_fps, max_fps] (the Frame Time line), no joint more
// than limits().max_coordinate_m from the origin after the unit (the line of the frame), and the
// ground joint detected (kinematics.hpp detect_ground_joint: a ROOT that never moves hands the
// trajectory to the child that does).
#pragma once
#include <string>
#include <string_view>

#include "mograph/motion.hpp"

namespace mograph {

enum class BvhPositions { Auto, Add, Replace };
const char* bvh_positions_name(BvhPositions p);        // "auto", "add", "replace"
BvhPositions parse_bvh_positions(const std::string& s); // InputError for anything else

// With unit_scale = 0 the loader measures the rest pose (offsets only, all rotations zero): its
// largest extent along x, y or z, which is the standing height for a standing or T-pose rest
// pose whatever the up axis; frame 0 when the rest pose is flat (all offsets zero).
struct BvhOptions {
    double unit_scale = 0;    // metres per file unit; 0 = detect from the skeleton's height
    bool drop_tpose = false;  // drop frame 0 (the cgspeed conversions prepend a T-pose)
    BvhPositions positions = BvhPositions::Auto;  // how position channels combine with OFFSET
};

// Sizes are bounded by limits() (limits.hpp: max_joints, max_frames, max_poses, max_line_bytes).
Motion parse_bvh(std::string_view text, const std::string& name = "<memory>", const BvhOptions& = {});
Motion load_bvh(const std::string& path, const BvhOptions& = {});  // read_file + parse_bvh

// The motion as BVH text in metres, written so that adding and replacing readers (three.js,
// Blender, mograph) read the same joint positions: the ROOT has OFFSET 0 and absolute positions
// in its channels; a joint below it with a translation has OFFSET 0 and its whole local position
// (offset + translation) in its channels; every other joint has no position channels and its
// offset as OFFSET. Each joint keeps its stored rotation order; joints without one (ASF,
// synthetic) get "Xposition Yposition Zposition Zrotation Xrotation Yrotation" on the root and
// "Zrotation Xrotation Yrotation" elsewhere. Joints are written depth first, children in index
// order, so a skeleton whose indices are already depth first reads back index for index.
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
