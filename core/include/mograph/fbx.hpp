// FBX animation import (binary 7.x as Mixamo and Blender write it, and ASCII FBX), read with
// assimp (Debian's libassimp-dev 5.2.5; the only FBX reader Debian packages). Built only when
// CMake finds assimp (MOGRAPH_HAVE_FBX); the WASM build has none (the page uses three.js's
// FBXLoader). assimp's pivot helper nodes are folded into their nodes, so each FBX model is one
// node with its full local transform.
//
// Units and axes come from the file's GlobalSettings: UnitScaleFactor (centimetres per file
// unit, so metres = value x UnitScaleFactor / 100) and Up/Front/Coord axes (turned to Y up).
// Every problem is a ParseError naming the file.
#pragma once
#include <string>
#include <string_view>

#include "mograph/anim_scene.hpp"

namespace mograph {

AnimScene read_fbx(std::string_view bytes, const std::string& name = "<memory>");

}  // namespace mograph
