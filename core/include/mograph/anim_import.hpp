// Skeletal animation files (glTF/GLB, FBX) -> one Motion per clip: the reader (gltf.hpp, fbx.hpp)
// and scene_to_motions() (anim_scene.hpp) in one call, for motion_io's dispatch. The readers are
// optional parts of the build (DESIGN §4b): without tinygltf or assimp these throw an InputError
// that says what the build lacks.
#pragma once
#include <string>
#include <string_view>
#include <vector>

#include "mograph/anim_scene.hpp"

namespace mograph {

// Content sniffing for files without a telling extension (always built, whatever the readers).
// glTF: the GLB magic "glTF", or JSON with an "asset" member near the start. FBX: the binary
// magic "Kaydara FBX Binary", or ASCII FBX's "FBXHeaderExtension" near the start.
bool looks_like_gltf(std::string_view bytes);
bool looks_like_fbx(std::string_view bytes);

bool gltf_supported();  // built with tinygltf
bool fbx_supported();   // built with assimp

std::vector<Motion> import_gltf(std::string_view bytes, const std::string& name, const AnimSampleOptions& = {});
std::vector<Motion> import_fbx(std::string_view bytes, const std::string& name, const AnimSampleOptions& = {});

}  // namespace mograph
