// write_glb (gltf_write.hpp): passes over a tinygltf model: the joints as nodes, the animation,
// the skinned body, then tinygltf's GLB writer.
#include "mograph/gltf_write.hpp"

#include <cmath>
#include <cstring>
#include <sstream>

#include "mograph/body_mesh.hpp"
#include "mograph/error.hpp"
#include "tinygltf.hpp"

namespace mograph {

namespace {

// Appends typed arrays to the one buffer (the GLB's BIN chunk), a view and an accessor each.
struct GlbBuilder {
    tinygltf::Model model;

    GlbBuilder() {
        model.asset.version = "2.0";
        model.asset.generator = "mograph";
        model.buffers.emplace_back();
    }

    int view(const void* data, size_t bytes, int target) {
        auto& bin = model.buffers[0].data;
        while (bin.size() % 4) bin.push_back(0);  // every view starts 4-byte aligned
        tinygltf::BufferView v;
        v.buffer = 0;
        v.byteOffset = bin.size();
        v.byteLength = bytes;
        v.target = target;
        const auto* p = static_cast<const unsigned char*>(data);
        bin.insert(bin.end(), p, p + bytes);
        model.bufferViews.push_back(v);
        return int(model.bufferViews.size() - 1);
    }

    int accessor(const void* data, size_t count, int type, int component, size_t elem_bytes, int target = 0) {
        tinygltf::Accessor a;
        a.bufferView = view(data, count * elem_bytes, target);
        a.componentType = component;
        a.count = count;
        a.type = type;
        model.accessors.push_back(a);
        return int(model.accessors.size() - 1);
    }

    int floats(const std::vector<float>& v, int type, int comps, int target = 0) {
        return accessor(v.data(), v.size() / size_t(comps), type, TINYGLTF_COMPONENT_TYPE_FLOAT, 4 * size_t(comps), target);
    }

    // Per-component min and max (required for POSITION and animation inputs).
    void bounds(int acc, const std::vector<float>& v, int comps) {
        auto& a = model.accessors[size_t(acc)];
        a.minValues.assign(size_t(comps), HUGE_VAL);
        a.maxValues.assign(size_t(comps), -HUGE_VAL);
        for (size_t i = 0; i < v.size(); ++i) {
            size_t c = i % size_t(comps);
            a.minValues[c] = std::min(a.minValues[c], double(v[i]));
            a.maxValues[c] = std::max(a.maxValues[c], double(v[i]));
        }
    }
};

void check_motion(const Motion& m) {
    if (m.joints() == 0 || m.frames() == 0) throw InputError("write_glb: the motion has no joints or no frames");
    if (m.skeleton.joints[0].parent != -1) throw InputError("write_glb: joint 0 must be the root");
    for (int j = 1; j < m.joints(); ++j) {
        int p = m.skeleton.joints[size_t(j)].parent;
        if (p < 0 || p >= j) throw InputError("write_glb: joint " + std::to_string(j) + " must come after its parent (one root)");
    }
    if (m.joints() > 65535) throw InputError("write_glb: more than 65535 joints");
    if (!(m.fps > 0) || !std::isfinite(m.fps)) throw InputError("write_glb: the frame rate must be a positive number");
    if (!std::isfinite(float((m.frames() - 1) / m.fps))) throw InputError("write_glb: the motion is too long for float32 key times");
}

// The bind pose: offsets from the root's first-frame position, no rotation.
std::vector<Vec3> bind_positions(const Motion& m) {
    std::vector<Vec3> p(size_t(m.joints()));
    p[0] = m.root_position[0];
    for (int j = 1; j < m.joints(); ++j) p[size_t(j)] = p[size_t(m.skeleton.joints[size_t(j)].parent)] + m.skeleton.joints[size_t(j)].offset;
    return p;
}

void add_joint_nodes(GlbBuilder& b, const Motion& m) {
    for (int j = 0; j < m.joints(); ++j) {
        const Joint& jt = m.skeleton.joints[size_t(j)];
        tinygltf::Node n;
        n.name = jt.name;
        Vec3 t = j == 0 ? m.root_position[0] : jt.offset;
        n.translation = {t.x(), t.y(), t.z()};
        b.model.nodes.push_back(n);
        if (jt.parent >= 0) b.model.nodes[size_t(jt.parent)].children.push_back(j);
    }
}

bool moves_joint(const Motion& m, int j) {
    if (m.translation.empty() || j == 0) return false;
    for (int f = 0; f < m.frames(); ++f)
        if (m.translation[size_t(f) * size_t(m.joints()) + size_t(j)] != Vec3::Zero()) return true;
    return false;
}

void add_channel(GlbBuilder& b, tinygltf::Animation& anim, int input, int node, const char* path,
                 const std::vector<float>& values, int type, int comps) {
    tinygltf::AnimationSampler s;
    s.input = input;
    s.output = b.floats(values, type, comps);
    s.interpolation = "LINEAR";
    anim.samplers.push_back(s);
    tinygltf::AnimationChannel c;
    c.sampler = int(anim.samplers.size() - 1);
    c.target_node = node;
    c.target_path = path;
    anim.channels.push_back(c);
}

void add_animation(GlbBuilder& b, const Motion& m, const std::string& name) {
    const int F = m.frames(), J = m.joints();
    std::vector<float> times(static_cast<size_t>(F));
    for (int f = 0; f < F; ++f) times[size_t(f)] = float(f / m.fps);
    int input = b.floats(times, TINYGLTF_TYPE_SCALAR, 1);
    b.bounds(input, times, 1);
    tinygltf::Animation anim;
    anim.name = name;
    std::vector<float> v;
    for (int f = 0; f < F; ++f) {
        const Vec3& p = m.root_position[size_t(f)];
        v.insert(v.end(), {float(p.x()), float(p.y()), float(p.z())});
    }
    add_channel(b, anim, input, 0, "translation", v, TINYGLTF_TYPE_VEC3, 3);
    for (int j = 0; j < J; ++j) {
        if (!m.skeleton.joints[size_t(j)].end_site) {  // an end site's rotation moves nothing
            v.clear();
            Quat prev = Quat::Identity();
            for (int f = 0; f < F; ++f) {
                Quat q = m.rot(f, j).normalized();
                if (prev.dot(q) < 0) q.coeffs() = -q.coeffs();  // no long way round between keys
                prev = q;
                v.insert(v.end(), {float(q.x()), float(q.y()), float(q.z()), float(q.w())});
            }
            add_channel(b, anim, input, j, "rotation", v, TINYGLTF_TYPE_VEC4, 4);
        }
        if (!moves_joint(m, j)) continue;
        v.clear();
        for (int f = 0; f < F; ++f) {
            Vec3 t = m.local_offset(f, j);
            v.insert(v.end(), {float(t.x()), float(t.y()), float(t.z())});
        }
        add_channel(b, anim, input, j, "translation", v, TINYGLTF_TYPE_VEC3, 3);
    }
    b.model.animations.push_back(std::move(anim));
}

// The capsule body, skinned to every joint through inverse bind matrices of the rest pose.
int add_body(GlbBuilder& b, const Motion& m) {
    std::vector<Vec3> bind = bind_positions(m);
    BodyMesh body = make_body(m.skeleton, bind);
    if (body.vertices() == 0) return -1;
    tinygltf::Primitive prim;
    prim.mode = TINYGLTF_MODE_TRIANGLES;
    prim.attributes["POSITION"] = b.floats(body.position, TINYGLTF_TYPE_VEC3, 3, TINYGLTF_TARGET_ARRAY_BUFFER);
    b.bounds(prim.attributes["POSITION"], body.position, 3);
    prim.attributes["NORMAL"] = b.floats(body.normal, TINYGLTF_TYPE_VEC3, 3, TINYGLTF_TARGET_ARRAY_BUFFER);
    std::vector<uint16_t> joints(body.vertices() * 4, 0);
    std::vector<float> weights(body.vertices() * 4, 0.0f);
    for (size_t i = 0; i < body.vertices(); ++i) { joints[4 * i] = body.joint[i]; weights[4 * i] = 1.0f; }
    prim.attributes["JOINTS_0"] = b.accessor(joints.data(), body.vertices(), TINYGLTF_TYPE_VEC4,
                                             TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, 8, TINYGLTF_TARGET_ARRAY_BUFFER);
    prim.attributes["WEIGHTS_0"] = b.floats(weights, TINYGLTF_TYPE_VEC4, 4, TINYGLTF_TARGET_ARRAY_BUFFER);
    prim.indices = b.accessor(body.index.data(), body.index.size(), TINYGLTF_TYPE_SCALAR,
                              TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, 4, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
    tinygltf::Material mat;
    mat.name = "body";
    mat.pbrMetallicRoughness.baseColorFactor = {0.72, 0.76, 0.84, 1.0};
    mat.pbrMetallicRoughness.metallicFactor = 0.0;
    mat.pbrMetallicRoughness.roughnessFactor = 0.6;
    b.model.materials.push_back(mat);
    prim.material = 0;
    tinygltf::Mesh mesh;
    mesh.name = "body";
    mesh.primitives.push_back(prim);
    b.model.meshes.push_back(mesh);

    std::vector<float> ibm;  // column-major 4x4 per joint: translate(-bind position)
    tinygltf::Skin skin;
    for (int j = 0; j < m.joints(); ++j) {
        const Vec3& p = bind[size_t(j)];
        ibm.insert(ibm.end(), {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, float(-p.x()), float(-p.y()), float(-p.z()), 1});
        skin.joints.push_back(j);
    }
    skin.inverseBindMatrices = b.floats(ibm, TINYGLTF_TYPE_MAT4, 16);
    skin.skeleton = 0;
    b.model.skins.push_back(skin);
    tinygltf::Node node;
    node.name = "body";
    node.mesh = 0;
    node.skin = 0;
    b.model.nodes.push_back(node);
    return int(b.model.nodes.size() - 1);
}

}  // namespace

std::string write_glb(const Motion& m, const GlbOptions& opt) {
    check_motion(m);
    GlbBuilder b;
    add_joint_nodes(b, m);
    add_animation(b, m, opt.clip_name.empty() ? m.name : opt.clip_name);
    tinygltf::Scene scene;
    scene.name = m.name;
    scene.nodes.push_back(0);
    if (opt.body) {
        int body = add_body(b, m);
        if (body >= 0) scene.nodes.push_back(body);
    }
    b.model.scenes.push_back(scene);
    b.model.defaultScene = 0;
    std::ostringstream out;
    tinygltf::TinyGLTF writer;
    if (!writer.WriteGltfSceneToStream(&b.model, out, false, true)) throw InputError("write_glb: tinygltf could not write the file");
    return out.str();
}

}  // namespace mograph
