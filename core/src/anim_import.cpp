// import_gltf / import_fbx (and write_glb): the optional parts when the build has them, a clear
// refusal when not.
#include "mograph/anim_import.hpp"

#include "mograph/error.hpp"
#include "mograph/gltf_write.hpp"
#ifdef MOGRAPH_HAVE_GLTF
#include "mograph/gltf.hpp"
#endif
#ifdef MOGRAPH_HAVE_FBX
#include "mograph/fbx.hpp"
#endif

namespace mograph {

bool looks_like_gltf(std::string_view b) {
    if (b.substr(0, 4) == "glTF") return true;
    size_t i = b.find_first_not_of(" \t\r\n");
    return i != std::string_view::npos && b[i] == '{' && b.substr(0, 4096).find("\"asset\"") != std::string_view::npos;
}

bool looks_like_fbx(std::string_view b) {
    return b.substr(0, 18) == "Kaydara FBX Binary" || b.substr(0, 4096).find("FBXHeaderExtension") != std::string_view::npos;
}

#ifdef MOGRAPH_HAVE_GLTF
bool gltf_supported() { return true; }
std::vector<Motion> import_gltf(std::string_view bytes, const std::string& name, const AnimSampleOptions& opt) {
    return scene_to_motions(read_gltf(bytes, name), opt);
}
#else
bool gltf_supported() { return false; }
std::vector<Motion> import_gltf(std::string_view, const std::string& name, const AnimSampleOptions&) {
    throw InputError(name + ": this build of mograph reads no glTF (tinygltf, Debian's libtinygltf-dev, was not found when it was built)");
}
std::string write_glb(const Motion&, const GlbOptions&) {
    throw InputError("this build of mograph writes no glTF (tinygltf, Debian's libtinygltf-dev, was not found when it was built)");
}
#endif

#ifdef MOGRAPH_HAVE_FBX
bool fbx_supported() { return true; }
std::vector<Motion> import_fbx(std::string_view bytes, const std::string& name, const AnimSampleOptions& opt) {
    return scene_to_motions(read_fbx(bytes, name), opt);
}
#else
bool fbx_supported() { return false; }
std::vector<Motion> import_fbx(std::string_view, const std::string& name, const AnimSampleOptions&) {
#ifdef __EMSCRIPTEN__
    throw InputError(name + ": the WASM build of mograph reads no FBX (assimp has no WASM build): read it with three.js's FBXLoader");
#else
    throw InputError(name + ": this build of mograph reads no FBX (assimp, Debian's libassimp-dev, was not found when it was built)");
#endif
}
#endif

}  // namespace mograph
