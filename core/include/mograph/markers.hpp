// Marker data as a Motion, so the motion graph, blending and learning need one code path.
//
// The skeleton is a root plus one child joint per marker (offset 0, position channels). The root
// is the centroid of the pelvis markers LFWT RFWT LBWT RBWT (matched with any subject prefix,
// "Male:LFWT"; those present are used) or of all markers when none is present (markers never
// seen in the clip are left out). The root rotation is a yaw only: forward = (left − right) × up,
// where left/right are the means of the left/right pelvis markers, so a subject facing +Z with
// its left hip at +X has yaw 0. Without a left and a right pelvis marker (or when their
// horizontal separation vanishes) the yaw of the previous frame is kept (0 at the start).
// Each marker's per-frame translation is R_root⁻¹ (marker − root), so forward kinematics gives
// back the marker positions. Needs gap-filled data (C3dOptions::fill_gaps, the default): a NaN
// sample is an InputError.
#pragma once
#include "mograph/motion.hpp"
#include <string>

namespace mograph {

// "Male:LFWT" -> "LFWT" (the part after the last ':'); a label without a prefix is returned as is.
std::string marker_base_name(const std::string& label);
// Index of the first marker whose base name equals `base` (case-insensitive), or -1.
int find_marker(const MarkerMotion& m, const std::string& base);

// The motion's root joint is the ground joint (Skeleton::ground_joint = 0): the pelvis centroid.
Motion markers_to_motion(const MarkerMotion& m);

// What the root of markers_to_motion is made of: "pelvis" (some of LFWT RFWT LBWT RBWT) or
// "centroid" (every marker seen), as `mograph info` names it.
const char* marker_root_name(const MarkerMotion& m);

}  // namespace mograph
