// FBX -> AnimScene through assimp (fbx.hpp). Passes: assimp reads the bytes (no post-processing,
// pivots folded), then nodes depth first, mesh bones as skin joints, animation stacks as clips,
// and the file's unit and axes from its GlobalSettings metadata.
#include "mograph/fbx.hpp"

#include <assimp/cimport.h>
#include <assimp/config.h>
#include <assimp/scene.h>
#include <dlfcn.h>
#include <map>
#include <memory>
#include <mutex>

#include "mograph/anim_import.hpp"
#include "mograph/error.hpp"
#include "mograph/limits.hpp"

namespace mograph {

namespace {

// assimp is loaded on the first FBX, through its C API: linked in, its library and what it pulls
// in cost every run of the CLI about 5 ms of dynamic linking, whether it reads an FBX or not.
// The types come from assimp's own header (decltype needs no symbol).
struct Assimp {
    decltype(&aiCreatePropertyStore) create_store = nullptr;
    decltype(&aiReleasePropertyStore) release_store = nullptr;
    decltype(&aiSetImportPropertyInteger) set_integer = nullptr;
    decltype(&aiImportFileFromMemoryWithProperties) import = nullptr;
    decltype(&aiReleaseImport) release = nullptr;
    decltype(&aiGetErrorString) error = nullptr;
    std::string why_not;  // empty when loaded
    std::mutex mu;        // aiGetErrorString is one global: one import at a time
};

void load_assimp(Assimp& a) {
    void* lib = nullptr;
    std::string tried;
    for (const char* so : {MOGRAPH_ASSIMP_SONAME, "libassimp.so"}) {
        if ((lib = dlopen(so, RTLD_NOW | RTLD_LOCAL))) break;
        tried += std::string(tried.empty() ? "" : "; ") + dlerror();
    }
    if (!lib) {
        a.why_not = "assimp could not be loaded (" + tried + ")";
        return;
    }
    auto get = [&](auto& fn, const char* sym) {
        fn = reinterpret_cast<std::remove_reference_t<decltype(fn)>>(dlsym(lib, sym));
        if (!fn && a.why_not.empty()) a.why_not = std::string("assimp has no ") + sym;
    };
    get(a.create_store, "aiCreatePropertyStore");
    get(a.release_store, "aiReleasePropertyStore");
    get(a.set_integer, "aiSetImportPropertyInteger");
    get(a.import, "aiImportFileFromMemoryWithProperties");
    get(a.release, "aiReleaseImport");
    get(a.error, "aiGetErrorString");
}

Assimp& assimp() {
    static Assimp a;
    static std::once_flag once;
    std::call_once(once, [] { load_assimp(a); });
    return a;
}

struct SceneRelease {
    void operator()(const aiScene* sc) const { assimp().release(sc); }
};
using ScenePtr = std::unique_ptr<const aiScene, SceneRelease>;

ScenePtr read_scene(std::string_view b, const std::string& name) {
    if (!looks_like_fbx(b)) throw ParseError(name, 0, 0, "not an FBX file (no 'Kaydara FBX Binary' header and no FBXHeaderExtension)");
    Assimp& ai = assimp();
    if (!ai.why_not.empty()) throw InputError(name + ": FBX: " + ai.why_not);
    if (b.size() > 0xffffffffu) throw ParseError(name, 0, "FBX: larger than 4 GB");
    std::lock_guard<std::mutex> lock(ai.mu);
    std::unique_ptr<aiPropertyStore, decltype(ai.release_store)> props(ai.create_store(), ai.release_store);
    ai.set_integer(props.get(), AI_CONFIG_IMPORT_FBX_PRESERVE_PIVOTS, 0);  // one node per FBX model
    ai.set_integer(props.get(), AI_CONFIG_IMPORT_FBX_READ_MATERIALS, 0);
    ai.set_integer(props.get(), AI_CONFIG_IMPORT_FBX_READ_TEXTURES, 0);
    ai.set_integer(props.get(), AI_CONFIG_IMPORT_FBX_READ_CAMERAS, 0);
    ai.set_integer(props.get(), AI_CONFIG_IMPORT_FBX_READ_LIGHTS, 0);
    ScenePtr sc;
    try {
        sc.reset(ai.import(b.data(), unsigned(b.size()), 0, "fbx", props.get()));
    } catch (const std::exception& e) {
        throw ParseError(name, 0, std::string("FBX: ") + e.what());
    }
    if (!sc || !sc->mRootNode) {
        std::string why = ai.error();
        const std::string magic = "$$$___magic___$$$.fbx";  // assimp's name for memory input
        for (size_t at; (at = why.find(magic)) != std::string::npos;) why.replace(at, magic.size(), name);
        throw ParseError(name, 0, "FBX: " + (why.empty() ? std::string("assimp could not read it") : why));
    }
    return sc;
}

Eigen::Matrix4d to_eigen(const aiMatrix4x4& m) {
    Eigen::Matrix4d e;
    e << m.a1, m.a2, m.a3, m.a4, m.b1, m.b2, m.b3, m.b4, m.c1, m.c2, m.c3, m.c4, m.d1, m.d2, m.d3, m.d4;
    return e;
}

void copy_nodes(const aiScene* sc, const std::string& name, AnimScene& s, std::map<std::string, int>& by_name) {
    std::vector<std::pair<const aiNode*, int>> stack{{sc->mRootNode, -1}};
    while (!stack.empty()) {
        auto [node, parent] = stack.back();
        stack.pop_back();
        if (int(s.nodes.size()) >= limits().max_joints)
            throw ParseError(name, 0, "more than " + std::to_string(limits().max_joints) + " nodes (the limit)");
        SceneNode n;
        n.name = node->mName.C_Str();
        n.parent = parent;
        n.has_mesh = node->mNumMeshes > 0;
        Eigen::Affine3d a(to_eigen(node->mTransformation));
        Eigen::Matrix3d rot, scl;
        a.computeRotationScaling(&rot, &scl);
        n.translation = a.translation();
        n.rotation = Quat(rot);
        n.scale = scl.diagonal();
        by_name.emplace(n.name, int(s.nodes.size()));
        int self = int(s.nodes.size());
        s.nodes.push_back(std::move(n));
        for (unsigned c = node->mNumChildren; c-- > 0;) stack.push_back({node->mChildren[c], self});
    }
    for (unsigned m = 0; m < sc->mNumMeshes; ++m)
        for (unsigned b = 0; b < sc->mMeshes[m]->mNumBones; ++b) {
            auto it = by_name.find(sc->mMeshes[m]->mBones[b]->mName.C_Str());
            if (it != by_name.end()) s.nodes[size_t(it->second)].skin_joint = true;
        }
}

// One assimp key list as a channel; keys at a time not after the previous one are dropped.
template <class Key, class Put>
AnimChannel keys_channel(int node, AnimPath path, const Key* keys, unsigned n, double tps, Put put) {
    AnimChannel c;
    c.node = node;
    c.path = path;
    for (unsigned k = 0; k < n; ++k) {
        double t = keys[k].mTime / tps;
        if (!c.times.empty() && !(t > c.times.back())) continue;
        c.times.push_back(t);
        put(keys[k].mValue, c.values);
    }
    return c;
}

AnimClip copy_animation(const aiAnimation* a, size_t index, const std::map<std::string, int>& by_name) {
    AnimClip clip;
    clip.name = a->mName.length ? a->mName.C_Str() : "animation" + std::to_string(index);
    double tps = a->mTicksPerSecond > 0 ? a->mTicksPerSecond : 25.0;  // assimp's documented default
    auto vec = [](const aiVector3D& v, std::vector<double>& out) { out.insert(out.end(), {v.x, v.y, v.z}); };
    auto quat = [](const aiQuaternion& q, std::vector<double>& out) { out.insert(out.end(), {q.x, q.y, q.z, q.w}); };
    for (unsigned i = 0; i < a->mNumChannels; ++i) {
        const aiNodeAnim* ch = a->mChannels[i];
        auto it = by_name.find(ch->mNodeName.C_Str());
        if (it == by_name.end()) continue;  // a curve for a node assimp did not keep
        if (ch->mNumPositionKeys) clip.channels.push_back(keys_channel(it->second, AnimPath::Translation, ch->mPositionKeys, ch->mNumPositionKeys, tps, vec));
        if (ch->mNumRotationKeys) clip.channels.push_back(keys_channel(it->second, AnimPath::Rotation, ch->mRotationKeys, ch->mNumRotationKeys, tps, quat));
        if (ch->mNumScalingKeys) clip.channels.push_back(keys_channel(it->second, AnimPath::Scale, ch->mScalingKeys, ch->mNumScalingKeys, tps, vec));
    }
    return clip;
}

bool meta_number(const aiScene* sc, const char* key, double& out) {
    if (!sc->mMetaData) return false;
    const aiMetadata* md = sc->mMetaData;
    for (unsigned i = 0; i < md->mNumProperties; ++i) {
        if (std::string(md->mKeys[i].C_Str()) != key) continue;
        const aiMetadataEntry& e = md->mValues[i];
        switch (e.mType) {
            case AI_DOUBLE: out = *static_cast<const double*>(e.mData); return true;
            case AI_FLOAT: out = *static_cast<const float*>(e.mData); return true;
            case AI_INT32: out = *static_cast<const int32_t*>(e.mData); return true;
            default: return false;
        }
    }
    return false;
}

// GlobalSettings: UnitScaleFactor (cm per unit) and the axes, turned into metres and Y up.
void units_and_axes(const aiScene* sc, AnimScene& s) {
    double f = 1;
    if (meta_number(sc, "UnitScaleFactor", f) && f > 0 && std::isfinite(f)) s.unit_scale = f / 100;
    else s.unit_scale = 0.01, f = 1;
    s.unit = f == 1 ? "cm" : f == 100 ? "m" : "cm x " + std::to_string(f);
    double up = 1, up_sign = 1, front = 2, front_sign = 1, coord = 0, coord_sign = 1;
    meta_number(sc, "UpAxis", up);
    meta_number(sc, "UpAxisSign", up_sign);
    meta_number(sc, "FrontAxis", front);
    meta_number(sc, "FrontAxisSign", front_sign);
    meta_number(sc, "CoordAxis", coord);
    meta_number(sc, "CoordAxisSign", coord_sign);
    int ax[3] = {int(coord), int(up), int(front)};
    double sg[3] = {coord_sign < 0 ? -1.0 : 1.0, up_sign < 0 ? -1.0 : 1.0, front_sign < 0 ? -1.0 : 1.0};
    bool distinct = ax[0] != ax[1] && ax[1] != ax[2] && ax[0] != ax[2];
    for (int a : ax) distinct = distinct && a >= 0 && a <= 2;
    if (!distinct) return;  // odd settings: keep the file's axes
    s.axes.setZero();
    for (int r = 0; r < 3; ++r) s.axes(r, ax[r]) = sg[r];  // row r: the file axis that becomes x, y, z
}

}  // namespace

AnimScene read_fbx(std::string_view bytes, const std::string& name) {
    const ScenePtr scene = read_scene(bytes, name);
    const aiScene* sc = scene.get();
    AnimScene s;
    s.name = name;
    s.format = "fbx";
    std::map<std::string, int> by_name;
    copy_nodes(sc, name, s, by_name);
    for (unsigned a = 0; a < sc->mNumAnimations; ++a) s.clips.push_back(copy_animation(sc->mAnimations[a], a, by_name));
    units_and_axes(sc, s);
    validate_scene(s);
    return s;
}

}  // namespace mograph
