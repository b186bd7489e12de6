// tinygltf as mograph compiles it (private to core): bytes in, bytes out. No file system (core
// reads no files; a .gltf's external buffers are refused with a message), no image decoding or
// encoding (skins and animation need none), nlohmann-json for the JSON. Every file that includes
// tiny_gltf.h goes through here, so all see the same settings; gltf_tinygltf.cpp holds its code.
#pragma once
#define TINYGLTF_NO_FS
#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#define TINYGLTF_NO_EXTERNAL_IMAGE
#include <fstream>  // tinygltf 2.7.0 uses std::ofstream even with TINYGLTF_NO_FS, without including it
#include <tiny_gltf.h>
