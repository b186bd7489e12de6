// Viewer frames: world joint positions of a motion, ready to draw (what the page's 3D view plays),
// and their binary wire format, shared by the browser session and the server's
// GET /api/graphs/{id}/motion and rollout?format=frames.
#pragma once
#include <string>
#include <vector>

#include "mograph/motion.hpp"

namespace mograph {

struct ViewerFrames {
    int joints = 0;
    int frames = 0;
    double fps = 30.0;
    bool markers = false;            // C3D markers: draw points, not bones
    std::vector<int> parents;        // joints; -1 for the root
    std::vector<std::string> names;  // joints
    std::vector<float> xyz;          // frames x joints x 3, metres, Y up
};

ViewerFrames viewer_frames(const Motion& m);

// Binary layout of ViewerFrames (all little-endian, no padding):
//   offset 0   char[4]  magic "MGVF"
//   offset 4   uint32   version (1)
//   offset 8   uint32   J, joints
//   offset 12  uint32   F, frames
//   offset 16  float32  fps
//   offset 20  uint32   flags: bit 0 = markers (joints are C3D markers: draw points, not bones)
//   offset 24  int32[J] parent of each joint (-1 = root)
//   then       float32[F * J * 3] world positions, frame-major: frame f, joint j, x y z (metres, Y up)
//   then       for each joint: uint8 name length n (names cut at 255 bytes), n bytes UTF-8
std::string encode_viewer_frames(const Motion& m);
std::string encode_viewer_frames(const ViewerFrames& v);
ViewerFrames decode_viewer_frames(const std::string& bytes);  // throws ParseError on bad bytes

}  // namespace mograph
