// Point clouds for the distance grid (Kovar 2002 / seed §2.2): world positions of chosen joints
// per frame, with per-point weights, and the windows of k frames the grid compares.
#pragma once
#include <string>
#include <vector>

#include "mograph/motion.hpp"

namespace mograph {

// World positions (forward kinematics) of `joints` (empty = every joint, end sites included, but
// the ground joint's ancestors: a ROOT that stands still while its child walks is no part of the
// body, and would pull every alignment toward the origin; see Skeleton::ground_joint) in
// every frame, each with its weight (empty = all 1). Throws InputError for a joint index out of
// range, a weights list whose length differs from the joints', or a negative / non-finite weight.
PointClouds motion_points(const Motion& m, const std::vector<int>& joints = {},
                          const std::vector<float>& weights = {});
// Joints by name (throws InputError naming an unknown joint).
std::vector<int> joint_indices(const Motion& m, const std::vector<std::string>& names);

// Kovar's window: 1/3 s of frames, at least 1.
int default_window(double fps);

// Frames [first, first + k) of c as one cloud of k * points points (xyz, double) and their weights
// (the per-point weights repeated for every frame).
void window_cloud(const PointClouds& c, int first, int k, std::vector<double>& xyz, std::vector<double>& w);

// Input checks shared by the grid and the transition search (InputError with a clear sentence):
// no clips, an empty clip, a clip of one frame, window < 1 or longer than a clip, clips with
// different point counts or weights, bad weights, and "frame F of clip C has a non-finite coordinate".
void check_clips(const std::vector<PointClouds>& clips, int window);

}  // namespace mograph
