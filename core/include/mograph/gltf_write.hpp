// A Motion as a binary glTF 2.0 file (GLB) that three.js, Blender and game engines play, written
// with tinygltf's writer (built with MOGRAPH_HAVE_GLTF, natively and in WASM; without it,
// write_glb throws an InputError saying so).
//
// Layout: one node per joint, named as the joint, in the skeleton's order (node i = joint i),
// each with its rest transform (translation = the joint's offset, the root's = its first-frame
// position; no rotation) = the bind pose. One animation (LINEAR, key f at f / fps, from 0):
// the root's translation, the rotation of every joint that is not an end site (sign-continuous
// quaternions), and the translation of joints whose Motion::translation moves them. With a body:
// a skin over all joints (inverse bind matrices of the rest pose) and one skinned mesh of
// capsules (body_mesh.hpp) with a plain material. Metres, Y up.
// Reading it back (import_gltf, three.js GLTFLoader, Blender) gives the motion's forward
// kinematics within float32 rounding (about 1e-6 m).
#pragma once
#include <string>

#include "mograph/motion.hpp"

namespace mograph {

struct GlbOptions {
    bool body = true;        // the skinned capsule body (a skeleton alone without)
    std::string clip_name;   // the animation's name; "" = the motion's name
};

// Throws InputError for a motion without frames or joints, or whose joint 0 is not the only root.
std::string write_glb(const Motion& m, const GlbOptions& opt = {});

}  // namespace mograph
