// glTF 2.0 -> AnimScene (gltf.hpp). Passes: check the GLB container and the JSON syntax here (so
// errors can name the byte), let tinygltf build its model, then copy nodes, skins and animations
// with every index and accessor range checked before a byte is read.
#include "mograph/gltf.hpp"

#include <cstring>
#include <map>
#include <nlohmann/json.hpp>

#include "mograph/error.hpp"
#include "mograph/limits.hpp"
#include "tinygltf.hpp"

namespace mograph {

namespace {

constexpr uint32_t kGlbMagic = 0x46546C67;  // "glTF"
constexpr uint32_t kChunkJson = 0x4E4F534A;  // "JSON"
constexpr uint32_t kChunkBin = 0x004E4942;   // "BIN\0"

uint32_t u32_at(std::string_view b, size_t at) {
    uint32_t v;
    std::memcpy(&v, b.data() + at, 4);
    return v;  // little-endian hosts only (x86, WASM)
}

std::string hex(uint32_t v) {
    char s[16];
    std::snprintf(s, sizeof s, "0x%08X", v);
    return s;
}

size_t glb_length(std::string_view b) { return u32_at(b, 8); }

struct JsonSpan {
    size_t offset = 0, size = 0;
};

// The GLB header and chunk table (spec §4.4): 12-byte header, a JSON chunk, an optional BIN chunk.
JsonSpan check_glb(std::string_view b, const std::string& name) {
    auto fail = [&](size_t at, const std::string& why) { throw ParseError(name, 0, long(at), why); };
    if (b.size() < 20) fail(b.size(), "truncated: a GLB file needs at least 20 bytes (header and a chunk), this has " + std::to_string(b.size()));
    if (u32_at(b, 4) != 2) fail(4, "GLB version " + std::to_string(u32_at(b, 4)) + " (only glTF 2.0 is read)");
    uint64_t length = u32_at(b, 8);
    if (length > b.size()) fail(8, "truncated: the GLB header says " + std::to_string(length) + " bytes, the file has " + std::to_string(b.size()));
    if (length < 20) fail(8, "the GLB header gives a length of " + std::to_string(length) + " bytes, too short for a chunk");
    uint64_t json_len = u32_at(b, 12);
    if (u32_at(b, 16) != kChunkJson) fail(16, "the first GLB chunk must be JSON (type 0x4E4F534A), got type " + hex(u32_at(b, 16)));
    if (json_len == 0 || 20 + json_len > length) fail(12, "the JSON chunk says " + std::to_string(json_len) + " bytes, but " + std::to_string(length - 20) + " follow it");
    uint64_t at = 20 + json_len;
    if (at < length) {
        if (at + 8 > length) fail(size_t(at), "truncated: the BIN chunk header is cut off");
        uint64_t bin_len = u32_at(b, size_t(at));
        if (u32_at(b, size_t(at + 4)) != kChunkBin) fail(size_t(at + 4), "the second GLB chunk must be BIN (type 0x004E4942), got type " + hex(u32_at(b, size_t(at + 4))));
        if (at + 8 + bin_len > length) fail(size_t(at), "truncated: the BIN chunk says " + std::to_string(bin_len) + " bytes, " + std::to_string(length - at - 8) + " follow it");
    }
    return {20, size_t(json_len)};
}

nlohmann::json check_json(std::string_view text, size_t base, const std::string& name) {
    try {
        return nlohmann::json::parse(text.begin(), text.end());
    } catch (const nlohmann::json::parse_error& e) {
        throw ParseError(name, 0, long(base + (e.byte > 0 ? e.byte - 1 : 0)), std::string("the glTF JSON does not parse: ") + e.what());
    }
}

// A buffer without a uri is the GLB's BIN chunk (spec 4.4.3.3); anything else is a missing buffer.
void check_buffers(const nlohmann::json& doc, bool glb_with_bin, const std::string& name) {
    if (!doc.is_object() || !doc.contains("buffers") || !doc["buffers"].is_array()) return;
    const auto& buffers = doc["buffers"];
    for (size_t i = 0; i < buffers.size(); ++i) {
        if (buffers[i].is_object() && buffers[i].contains("uri")) continue;
        if (i == 0 && glb_with_bin) continue;
        throw ParseError(name, 0, "buffer " + std::to_string(i) + " has no uri and " +
                                      (i == 0 ? "the file has no GLB BIN chunk" : "only buffer 0 can be the GLB's BIN chunk") +
                                      ": the buffer is missing");
    }
}

// tinygltf's file callbacks: nothing outside the given bytes is read.
bool fs_exists(const std::string&, void*) { return true; }
std::string fs_expand(const std::string& p, void*) { return p; }
bool fs_read(std::vector<unsigned char>*, std::string* err, const std::string&, void*) {
    if (err) *err = "external files are not read: use a .glb, or a .gltf with embedded (data:) buffers";
    return false;
}
bool fs_write(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
    if (err) *err = "no writing";
    return false;
}
bool no_image(tinygltf::Image*, const int, std::string*, std::string*, int, int, const unsigned char*, int, void*) {
    return true;  // images are not needed for skeletons and animation
}

// tinygltf's message on one line, cut short (it may quote a whole data: URI).
std::string trimmed(std::string s) {
    while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
    for (auto& c : s) if (c == '\n') c = ';';
    if (s.size() > 240) s = s.substr(0, 200) + " ...";
    return s;
}

tinygltf::Model load_model(std::string_view b, const std::string& name) {
    if (b.empty()) throw ParseError(name, 0, "the file is empty");
    bool glb = b.size() >= 4 && u32_at(b, 0) == kGlbMagic;
    JsonSpan js = glb ? check_glb(b, name) : JsonSpan{0, b.size()};
    check_buffers(check_json(b.substr(js.offset, js.size), js.offset, name), glb && js.offset + js.size < glb_length(b), name);
    if (b.size() > 0xFFFFFFF0u) throw ParseError(name, 0, "glTF files of 4 GiB or more are not read");
    tinygltf::TinyGLTF loader;
    loader.SetFsCallbacks({&fs_exists, &fs_expand, &fs_read, &fs_write, nullptr});
    loader.SetImageLoader(&no_image, nullptr);
    tinygltf::Model model;
    std::string err, warn;
    bool ok = glb ? loader.LoadBinaryFromMemory(&model, &err, &warn, reinterpret_cast<const unsigned char*>(b.data()), unsigned(b.size()))
                  : loader.LoadASCIIFromString(&model, &err, &warn, b.data(), unsigned(b.size()), "");
    if (!ok) throw ParseError(name, 0, "glTF: " + trimmed(err.empty() ? "tinygltf could not read it" : err));
    return model;
}

// ---- accessors --------------------------------------------------------------------------------

struct AccessorReader {
    const tinygltf::Model& m;
    const std::string& name;
    std::map<int, std::vector<double>> cache;

    [[noreturn]] void fail(int index, const std::string& why) const {
        throw ParseError(name, 0, "accessor " + std::to_string(index) + ": " + why);
    }

    // Checks that index, views and byte ranges stay inside the buffers; returns the first byte and the stride.
    const unsigned char* locate(int index, int comps, size_t comp_size, size_t& stride) const {
        const tinygltf::Accessor& a = m.accessors[size_t(index)];
        if (a.sparse.isSparse) fail(index, "sparse accessors are not supported");
        if (a.bufferView < 0 || size_t(a.bufferView) >= m.bufferViews.size()) fail(index, "has no valid buffer view");
        const tinygltf::BufferView& v = m.bufferViews[size_t(a.bufferView)];
        if (v.buffer < 0 || size_t(v.buffer) >= m.buffers.size()) fail(index, "its buffer view names buffer " + std::to_string(v.buffer) + ", which does not exist");
        const auto& data = m.buffers[size_t(v.buffer)].data;
        size_t elem = size_t(comps) * comp_size;
        stride = v.byteStride ? v.byteStride : elem;
        if (stride < elem) fail(index, "its byte stride " + std::to_string(stride) + " is smaller than an element");
        if (v.byteOffset > data.size() || v.byteLength > data.size() - v.byteOffset)
            fail(index, "its buffer view runs past the end of buffer " + std::to_string(v.buffer) + " (" + std::to_string(data.size()) + " bytes)");
        if (a.count == 0) fail(index, "has no elements");
        if (a.byteOffset > v.byteLength || a.count - 1 > (v.byteLength - a.byteOffset) / stride ||
            (a.count - 1) * stride + elem > v.byteLength - a.byteOffset)
            fail(index, std::to_string(a.count) + " elements do not fit in its buffer view (" + std::to_string(v.byteLength) + " bytes)");
        return data.data() + v.byteOffset + a.byteOffset;
    }

    // Floats, or for rotations the normalized integers KHR_mesh_quantization allows.
    const std::vector<double>& read(int index, int comps, bool normalized_ints_ok) {
        auto hit = cache.find(index);
        if (hit != cache.end()) return hit->second;
        if (index < 0 || size_t(index) >= m.accessors.size()) fail(index, "does not exist");
        const tinygltf::Accessor& a = m.accessors[size_t(index)];
        if (tinygltf::GetNumComponentsInType(uint32_t(a.type)) != comps)
            fail(index, "has " + std::to_string(tinygltf::GetNumComponentsInType(uint32_t(a.type))) + " components, expected " + std::to_string(comps));
        int ct = a.componentType;
        bool is_float = ct == TINYGLTF_COMPONENT_TYPE_FLOAT;
        bool is_norm = normalized_ints_ok && a.normalized && (ct == TINYGLTF_COMPONENT_TYPE_BYTE || ct == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE ||
                                                               ct == TINYGLTF_COMPONENT_TYPE_SHORT || ct == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT);
        if (!is_float && !is_norm) fail(index, "component type " + std::to_string(ct) + " is not allowed here (expected float)");
        size_t cs = size_t(tinygltf::GetComponentSizeInBytes(uint32_t(ct))), stride = 0;
        const unsigned char* p = locate(index, comps, cs, stride);
        std::vector<double> out(a.count * size_t(comps));
        for (size_t e = 0; e < a.count; ++e)
            for (int c = 0; c < comps; ++c) out[e * size_t(comps) + size_t(c)] = component(p + e * stride + size_t(c) * cs, ct);
        return cache.emplace(index, std::move(out)).first->second;
    }

    static double component(const unsigned char* p, int ct) {
        switch (ct) {
            case TINYGLTF_COMPONENT_TYPE_FLOAT: { float f; std::memcpy(&f, p, 4); return f; }
            case TINYGLTF_COMPONENT_TYPE_BYTE: return std::max(double(int8_t(*p)) / 127.0, -1.0);
            case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return double(*p) / 255.0;
            case TINYGLTF_COMPONENT_TYPE_SHORT: { int16_t s; std::memcpy(&s, p, 2); return std::max(double(s) / 32767.0, -1.0); }
            default: { uint16_t s; std::memcpy(&s, p, 2); return double(s) / 65535.0; }
        }
    }
};

// ---- nodes ------------------------------------------------------------------------------------

// Node order with parents first (depth first from each root, children in the file's order) and
// the parent of every node; rejects nodes with two parents and cycles.
std::vector<int> node_order(const tinygltf::Model& m, const std::string& name, std::vector<int>& parent) {
    size_t n = m.nodes.size();
    if (n > size_t(limits().max_joints))
        throw ParseError(name, 0, std::to_string(n) + " nodes exceed the limit of " + std::to_string(limits().max_joints));
    parent.assign(n, -1);
    for (size_t i = 0; i < n; ++i)
        for (int c : m.nodes[i].children) {
            if (c < 0 || size_t(c) >= n) throw ParseError(name, 0, "node " + std::to_string(i) + " has child " + std::to_string(c) + ", which does not exist");
            if (parent[size_t(c)] >= 0 || size_t(c) == i) throw ParseError(name, 0, "node " + std::to_string(c) + " has more than one parent");
            parent[size_t(c)] = int(i);
        }
    std::vector<int> order, stack;
    for (size_t r = 0; r < n; ++r) {
        if (parent[r] >= 0) continue;
        stack.push_back(int(r));
        while (!stack.empty()) {
            int i = stack.back();
            stack.pop_back();
            order.push_back(i);
            const auto& ch = m.nodes[size_t(i)].children;
            for (auto it = ch.rbegin(); it != ch.rend(); ++it) stack.push_back(*it);
        }
    }
    if (order.size() != n) throw ParseError(name, 0, "the node hierarchy has a cycle");
    return order;
}

void node_transform(const tinygltf::Node& g, size_t i, const std::string& name, SceneNode& n) {
    auto fail = [&](const char* what) { throw ParseError(name, 0, "node " + std::to_string(i) + " ('" + g.name + "'): " + what); };
    if (!g.matrix.empty()) {
        if (g.matrix.size() != 16) fail("a matrix needs 16 numbers");
        Eigen::Affine3d a;
        a.matrix() = Eigen::Map<const Eigen::Matrix4d>(g.matrix.data());  // glTF matrices are column-major
        Eigen::Matrix3d rot, scl;
        a.computeRotationScaling(&rot, &scl);
        n.translation = a.translation();
        n.rotation = Quat(rot);
        n.scale = scl.diagonal();
        return;
    }
    if (!g.translation.empty() && g.translation.size() != 3) fail("translation needs 3 numbers");
    if (!g.rotation.empty() && g.rotation.size() != 4) fail("rotation needs 4 numbers");
    if (!g.scale.empty() && g.scale.size() != 3) fail("scale needs 3 numbers");
    if (!g.translation.empty()) n.translation = Vec3(g.translation[0], g.translation[1], g.translation[2]);
    if (!g.rotation.empty()) n.rotation = Quat(g.rotation[3], g.rotation[0], g.rotation[1], g.rotation[2]);
    if (!g.scale.empty()) n.scale = Vec3(g.scale[0], g.scale[1], g.scale[2]);
}

std::vector<int> copy_nodes(const tinygltf::Model& m, const std::string& name, AnimScene& s) {
    std::vector<int> parent, slot(m.nodes.size());
    std::vector<int> order = node_order(m, name, parent);
    for (size_t k = 0; k < order.size(); ++k) slot[size_t(order[k])] = int(k);
    for (int i : order) {
        const tinygltf::Node& g = m.nodes[size_t(i)];
        SceneNode n;
        n.name = g.name.empty() ? "node" + std::to_string(i) : g.name;
        n.parent = parent[size_t(i)] < 0 ? -1 : slot[size_t(parent[size_t(i)])];
        n.has_mesh = g.mesh >= 0;
        node_transform(g, size_t(i), name, n);
        s.nodes.push_back(std::move(n));
    }
    for (size_t k = 0; k < m.skins.size(); ++k)
        for (int j : m.skins[k].joints) {
            if (j < 0 || size_t(j) >= m.nodes.size()) throw ParseError(name, 0, "skin " + std::to_string(k) + " lists joint " + std::to_string(j) + ", which does not exist");
            s.nodes[size_t(slot[size_t(j)])].skin_joint = true;
        }
    return slot;
}

// ---- animations -------------------------------------------------------------------------------

AnimClip copy_animation(const tinygltf::Model& m, size_t ai, const std::vector<int>& slot, AccessorReader& acc) {
    const tinygltf::Animation& a = m.animations[ai];
    AnimClip clip;
    clip.name = a.name.empty() ? "animation" + std::to_string(ai) : a.name;
    for (size_t ci = 0; ci < a.channels.size(); ++ci) {
        const tinygltf::AnimationChannel& ch = a.channels[ci];
        auto fail = [&](const std::string& why) {
            throw ParseError(acc.name, 0, "animation " + std::to_string(ai) + " ('" + clip.name + "') channel " + std::to_string(ci) + ": " + why);
        };
        AnimChannel c;
        if (ch.target_path == "translation") c.path = AnimPath::Translation;
        else if (ch.target_path == "rotation") c.path = AnimPath::Rotation;
        else if (ch.target_path == "scale") c.path = AnimPath::Scale;
        else continue;  // morph target weights, extensions: not part of a skeleton
        if (ch.target_node < 0) continue;
        if (size_t(ch.target_node) >= m.nodes.size()) fail("targets node " + std::to_string(ch.target_node) + ", which does not exist");
        if (ch.sampler < 0 || size_t(ch.sampler) >= a.samplers.size()) fail("sampler " + std::to_string(ch.sampler) + " does not exist");
        const tinygltf::AnimationSampler& sm = a.samplers[size_t(ch.sampler)];
        if (sm.interpolation.empty() || sm.interpolation == "LINEAR") c.interp = AnimInterp::Linear;
        else if (sm.interpolation == "STEP") c.interp = AnimInterp::Step;
        else if (sm.interpolation == "CUBICSPLINE") c.interp = AnimInterp::CubicSpline;
        else fail("unknown interpolation '" + sm.interpolation + "'");
        c.node = slot[size_t(ch.target_node)];
        c.times = acc.read(sm.input, 1, false);
        c.values = acc.read(sm.output, c.width(), c.path == AnimPath::Rotation);
        clip.channels.push_back(std::move(c));
    }
    return clip;
}

}  // namespace

AnimScene read_gltf(std::string_view bytes, const std::string& name) {
    tinygltf::Model model = load_model(bytes, name);
    AnimScene s;
    s.name = name;
    s.format = "gltf";
    s.unit = "m";
    std::vector<int> slot = copy_nodes(model, name, s);
    AccessorReader acc{model, name, {}};
    for (size_t a = 0; a < model.animations.size(); ++a) s.clips.push_back(copy_animation(model, a, slot, acc));
    validate_scene(s);
    return s;
}

}  // namespace mograph
