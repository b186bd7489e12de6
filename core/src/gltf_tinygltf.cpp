// The one translation unit that compiles tinygltf's implementation (see tinygltf.hpp).
#define TINYGLTF_IMPLEMENTATION
#include "tinygltf.hpp"
