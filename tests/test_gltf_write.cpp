// write_glb (gltf_write.hpp): the GLB container and glTF JSON are what the spec asks for, the body
// is closed and faces outward, and reading the file back (mograph's reader here; three.js and
// Blender in tests/js and tests/cli) gives the motion's forward kinematics within float32 rounding.
#include <gtest/gtest.h>

#include <cstring>
#include <nlohmann/json.hpp>

#include "mograph/anim_import.hpp"
#include "mograph/body_mesh.hpp"
#include "mograph/error.hpp"
#include "mograph/gltf_write.hpp"
#include "mograph/kinematics.hpp"
#include "mograph/synthetic.hpp"

using namespace mograph;

namespace {

uint32_t u32(const std::string& b, size_t at) {
    uint32_t v;
    std::memcpy(&v, b.data() + at, 4);
    return v;
}

nlohmann::json glb_json(const std::string& glb) {
    return nlohmann::json::parse(glb.substr(20, u32(glb, 12)));
}

double max_position_error(const Motion& a, const Motion& b) {
    double e = 0;
    for (int f = 0; f < a.frames(); ++f) {
        auto pa = forward_kinematics(a, f), pb = forward_kinematics(b, f);
        for (size_t j = 0; j < pa.size(); ++j) e = std::max(e, (pa[j] - pb[j]).norm());
    }
    return e;
}

Motion short_walker() {
    WalkerOptions o;
    o.seconds = 4;
    return make_walker(o);
}

}  // namespace

TEST(GltfWrite, GlbContainerAndJsonFollowTheSpec) {
    if (!gltf_supported()) GTEST_SKIP() << "built without tinygltf";
    Motion m = short_walker();
    std::string glb = write_glb(m);
    ASSERT_GE(glb.size(), 28u);
    EXPECT_EQ(glb.substr(0, 4), "glTF");
    EXPECT_EQ(u32(glb, 4), 2u);
    EXPECT_EQ(u32(glb, 8), glb.size());
    EXPECT_EQ(u32(glb, 16), 0x4E4F534Au);  // JSON
    size_t bin_at = 20 + u32(glb, 12);
    EXPECT_EQ(bin_at % 4, 0u);
    EXPECT_EQ(u32(glb, bin_at + 4), 0x004E4942u);  // BIN
    nlohmann::json j = glb_json(glb);
    EXPECT_EQ(j["asset"]["version"], "2.0");
    EXPECT_EQ(j["nodes"].size(), size_t(m.joints()) + 1);  // the joints and the body
    for (int i = 0; i < m.joints(); ++i) EXPECT_EQ(j["nodes"][i]["name"], m.skeleton.joints[size_t(i)].name);
    ASSERT_EQ(j["animations"].size(), 1u);
    int end_sites = 0;
    for (const auto& jt : m.skeleton.joints) end_sites += jt.end_site;
    EXPECT_EQ(j["animations"][0]["channels"].size(), size_t(1 + m.joints() - end_sites));  // root translation + rotations
    const auto& times = j["accessors"][j["animations"][0]["samplers"][0]["input"].get<int>()];
    EXPECT_EQ(times["count"], m.frames());
    EXPECT_NEAR(times["max"][0].get<double>(), (m.frames() - 1) / m.fps, 1e-6);
    ASSERT_EQ(j["skins"].size(), 1u);
    EXPECT_EQ(j["skins"][0]["joints"].size(), size_t(m.joints()));
    EXPECT_EQ(j["accessors"][j["skins"][0]["inverseBindMatrices"].get<int>()]["count"], m.joints());
    const auto& prim = j["meshes"][0]["primitives"][0];
    EXPECT_TRUE(prim["attributes"].contains("JOINTS_0") && prim["attributes"].contains("WEIGHTS_0"));
    EXPECT_TRUE(j["accessors"][prim["attributes"]["POSITION"].get<int>()].contains("min"));
    for (const auto& v : j["bufferViews"]) {  // every view inside the BIN chunk, 4-byte aligned
        size_t off = v.value("byteOffset", size_t(0)), len = v.at("byteLength");
        EXPECT_TRUE(off % 4 == 0 && off + len <= u32(glb, bin_at));
    }
}

TEST(GltfWrite, ReadingItBackGivesTheSameJointPositions) {
    if (!gltf_supported()) GTEST_SKIP() << "built without tinygltf";
    Motion m = short_walker();
    Motion back = import_gltf(write_glb(m), "walker.glb").at(0);
    ASSERT_EQ(back.frames(), m.frames());
    ASSERT_EQ(back.joints(), m.joints());
    EXPECT_EQ(back.fps, m.fps);
    for (int j = 0; j < m.joints(); ++j) {
        EXPECT_EQ(back.skeleton.joints[size_t(j)].name, m.skeleton.joints[size_t(j)].name);
        EXPECT_EQ(back.skeleton.joints[size_t(j)].parent, m.skeleton.joints[size_t(j)].parent);
        EXPECT_EQ(back.skeleton.joints[size_t(j)].end_site, m.skeleton.joints[size_t(j)].end_site);
    }
    double e = max_position_error(m, back);
    std::printf("walker -> GLB -> import: max joint error %.3g m over %d frames\n", e, m.frames());
    EXPECT_LT(e, 1e-5);  // float32 storage
}

TEST(GltfWrite, StretchingBonesTravelAsTranslationChannels) {
    if (!gltf_supported()) GTEST_SKIP() << "built without tinygltf";
    Motion m = short_walker();
    m.translation.assign(size_t(m.frames()) * size_t(m.joints()), Vec3::Zero());
    for (int f = 0; f < m.frames(); ++f) m.translation[size_t(f) * size_t(m.joints()) + 3] = Vec3(0, 0.001 * f, 0);
    size_t plain = glb_json(write_glb(short_walker()))["animations"][0]["channels"].size();
    std::string glb = write_glb(m);
    EXPECT_EQ(glb_json(glb)["animations"][0]["channels"].size(), plain + 1);  // joint 3's translation
    Motion back = import_gltf(glb, "stretch.glb").at(0);
    EXPECT_FALSE(back.translation.empty());
    EXPECT_LT(max_position_error(m, back), 1e-5);
}

TEST(GltfWrite, SameMotionSameBytes) {
    if (!gltf_supported()) GTEST_SKIP() << "built without tinygltf";
    Motion m = short_walker();
    EXPECT_EQ(write_glb(m), write_glb(m));
    GlbOptions bare;
    bare.body = false;
    nlohmann::json j = glb_json(write_glb(m, bare));
    EXPECT_FALSE(j.contains("meshes"));
    EXPECT_FALSE(j.contains("skins"));
}

TEST(GltfWrite, BodyIsClosedFacesOutwardAndFollowsTheParentJoint) {
    Motion m = short_walker();
    std::vector<Vec3> rest(size_t(m.joints()));
    for (int j = 1; j < m.joints(); ++j) rest[size_t(j)] = rest[size_t(m.skeleton.joints[size_t(j)].parent)] + m.skeleton.joints[size_t(j)].offset;
    BodyMesh b = make_body(m.skeleton, rest);
    ASSERT_GT(b.vertices(), 0u);
    EXPECT_EQ(b.index.size() % 3, 0u);
    auto at = [&](uint32_t i) { return Vec3(b.position[3 * i], b.position[3 * i + 1], b.position[3 * i + 2]); };
    auto nrm = [&](uint32_t i) { return Vec3(b.normal[3 * i], b.normal[3 * i + 1], b.normal[3 * i + 2]); };
    std::map<std::pair<uint32_t, uint32_t>, int> edges;  // closed: every edge used once each way
    for (size_t t = 0; t < b.index.size(); t += 3) {
        uint32_t i0 = b.index[t], i1 = b.index[t + 1], i2 = b.index[t + 2];
        ASSERT_TRUE(i0 < b.vertices() && i1 < b.vertices() && i2 < b.vertices());
        Vec3 face = (at(i1) - at(i0)).cross(at(i2) - at(i0));
        EXPECT_GT(face.dot(nrm(i0) + nrm(i1) + nrm(i2)), 0) << "triangle " << t / 3 << " faces inward";
        ++edges[{i0, i1}]; ++edges[{i1, i2}]; ++edges[{i2, i0}];
        EXPECT_EQ(b.joint[i0], b.joint[i1]);
    }
    for (const auto& [e, n] : edges) EXPECT_TRUE(n == 1 && edges.count({e.second, e.first})) << e.first << "-" << e.second;
    for (uint16_t j : b.joint) EXPECT_LT(j, m.joints());
}

TEST(GltfWrite, EmptyMotionIsAnInputError) {
    Motion empty;
    EXPECT_THROW(write_glb(empty), InputError);
}
