// glTF 2.0 animation import: a .glb, or a .gltf whose buffers are embedded (data: URIs), read with
// tinygltf (Debian's libtinygltf-dev, header-only, compiled here with its file system, image and
// stb code switched off). tinygltf rather than assimp for glTF because it hands over glTF as
// written: STEP and CUBICSPLINE interpolation, node matrices and accessor types stay what the file
// says, so sampling here follows the glTF spec. Assimp 5.2.5 turns glTF animations into its own
// keys with no interpolation mode (a CUBICSPLINE or STEP clip samples wrongly between keys), and
// it is not available to the WASM build; tinygltf builds for both. FBX goes through assimp (fbx.hpp).
//
// Every problem is a ParseError naming the file (and the byte offset for a broken GLB container,
// or the animation / accessor / node for broken content). The result feeds scene_to_motions().
#pragma once
#include <string>
#include <string_view>

#include "mograph/anim_scene.hpp"

namespace mograph {

AnimScene read_gltf(std::string_view bytes, const std::string& name = "<memory>");

}  // namespace mograph
