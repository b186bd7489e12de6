// A simple body for a skeleton: one capsule-like solid per bone (a six-sided tube between two
// pointed caps, from the parent joint to the child), every vertex bound to the parent joint with
// weight 1, so it follows the skeleton as a rigid piece. What write_glb() skins; the page can draw
// the same shapes.
#pragma once
#include <cstdint>
#include <vector>

#include "mograph/motion.hpp"

namespace mograph {

struct BodyMesh {
    std::vector<float> position;   // vertices x 3, metres, in the pose given
    std::vector<float> normal;     // vertices x 3, unit
    std::vector<uint16_t> joint;   // vertices: the joint each vertex follows
    std::vector<uint32_t> index;   // triangles x 3, counter-clockwise seen from outside
    size_t vertices() const { return joint.size(); }
};

// Capsules for the bones of `sk` posed at `joint_positions` (world, one per joint). Bones shorter
// than 5 mm get none; the radius is 18 % of the bone's length, within 1.5 to 6 cm.
BodyMesh make_body(const Skeleton& sk, const std::vector<Vec3>& joint_positions);

}  // namespace mograph
