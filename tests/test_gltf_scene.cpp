// The format-neutral half of glTF/FBX import (anim_scene.hpp) on hand-made scenes with
// hand-computed answers: channel interpolation (LINEAR slerp, STEP, glTF's CUBICSPLINE), the
// choice of joints and ground root, sampling rate and frame count, scaled and rotated parents,
// and the errors for broken channels. Plus one hand-written glTF through the real reader.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "mograph/anim_import.hpp"
#include "mograph/anim_scene.hpp"
#include "mograph/error.hpp"
#include "mograph/kinematics.hpp"

using namespace mograph;

namespace {

AnimChannel channel(int node, AnimPath path, AnimInterp interp, std::vector<double> times, std::vector<double> values) {
    AnimChannel c;
    c.node = node;
    c.path = path;
    c.interp = interp;
    c.times = std::move(times);
    c.values = std::move(values);
    return c;
}

SceneNode node(const std::string& name, int parent, Vec3 t = Vec3::Zero()) {
    SceneNode n;
    n.name = name;
    n.parent = parent;
    n.translation = t;
    return n;
}

// armature (still, scaled) -> hips (walks along +x) -> spine -> head; hips -> leg; a mesh under the armature.
AnimScene rig(double armature_scale) {
    AnimScene s;
    s.name = "rig.test";
    s.nodes = {node("Armature", -1), node("Hips", 0, {0, 1, 0}), node("Spine", 1, {0, 0.5, 0}),
               node("Head", 2, {0, 0.3, 0}), node("Leg", 1, {0.1, -0.5, 0}), node("Body", 0)};
    s.nodes[0].scale = Vec3::Constant(armature_scale);
    s.nodes[5].has_mesh = true;
    AnimClip walk;
    walk.name = "walk";
    walk.channels.push_back(channel(1, AnimPath::Translation, AnimInterp::Linear, {0, 1}, {0, 1, 0, 2, 1, 0}));
    walk.channels.push_back(channel(0, AnimPath::Translation, AnimInterp::Linear, {0, 1}, {0, 0, 0, 0, 0, 0}));  // keyed, still
    // Spine turns 90 degrees about z over the clip.
    double h = std::sqrt(0.5);
    walk.channels.push_back(channel(2, AnimPath::Rotation, AnimInterp::Linear, {0, 1}, {0, 0, 0, 1, 0, 0, h, h}));
    s.clips.push_back(walk);
    return s;
}

}  // namespace

TEST(GltfScene, LinearStepAndCubicSplineFollowTheGltfSpec) {
    AnimChannel lin = channel(0, AnimPath::Translation, AnimInterp::Linear, {0, 2}, {0, 0, 0, 2, 4, 6});
    EXPECT_TRUE(sample_vec3(lin, 0.5).isApprox(Vec3(0.5, 1, 1.5)));
    EXPECT_TRUE(sample_vec3(lin, -1).isApprox(Vec3(0, 0, 0)));  // clamped before the first key
    EXPECT_TRUE(sample_vec3(lin, 9).isApprox(Vec3(2, 4, 6)));   // and after the last
    AnimChannel step = lin;
    step.interp = AnimInterp::Step;
    EXPECT_TRUE(sample_vec3(step, 1.99).isApprox(Vec3(0, 0, 0)));
    EXPECT_TRUE(sample_vec3(step, 2.0).isApprox(Vec3(2, 4, 6)));
    // CUBICSPLINE keys are (in-tangent, value, out-tangent). From 0 to 1 over dt = 1 with y
    // tangents out 2 (key 0) and in -2 (key 1): at u = 1/2, x = -2u^3 + 3u^2 = 0.5 and
    // y = (u^3 - 2u^2 + u) * 2 + (u^3 - u^2) * (-2) = 0.25 + 0.25 = 0.5.
    AnimChannel cub = channel(0, AnimPath::Translation, AnimInterp::CubicSpline, {0, 1},
                              {0, 0, 0, 0, 0, 0, 0, 2, 0, 0, -2, 0, 1, 0, 0, 0, 0, 0});
    EXPECT_TRUE(sample_vec3(cub, 0.5).isApprox(Vec3(0.5, 0.5, 0))) << sample_vec3(cub, 0.5).transpose();
    EXPECT_TRUE(sample_vec3(cub, 1.0).isApprox(Vec3(1, 0, 0)));
}

TEST(GltfScene, RotationsSlerpOnTheShortPath) {
    double h = std::sqrt(0.5);
    // identity -> 90 degrees about y, the second key stored with the opposite sign.
    AnimChannel r = channel(0, AnimPath::Rotation, AnimInterp::Linear, {0, 1}, {0, 0, 0, 1, 0, -h, 0, -h});
    Quat mid = sample_quat(r, 0.5);
    Vec3 x = mid * Vec3(1, 0, 0);  // 45 degrees about +y takes +x to (cos 45, 0, -sin 45)
    EXPECT_NEAR(x.x(), h, 1e-12);
    EXPECT_NEAR(x.z(), -h, 1e-12);
    EXPECT_NEAR(mid.norm(), 1.0, 1e-12);
}

TEST(GltfScene, GroundRootIsTheTopMostNodeThatMoves) {
    AnimScene s = rig(1.0);
    std::vector<int> j = choose_joints(s);
    // Armature is keyed but still, with one branch: baked in. The mesh is no joint.
    EXPECT_EQ(j, (std::vector<int>{1, 2, 3, 4}));
    // With a skin, its joints decide: the lowest common ancestor of Spine and Leg is Hips.
    s.nodes[2].skin_joint = s.nodes[4].skin_joint = true;
    EXPECT_EQ(choose_joints(s).front(), 1);
    // A skin that lists only Spine and Head starts at Spine.
    s.nodes[4].skin_joint = false;
    s.nodes[3].skin_joint = true;
    EXPECT_EQ(choose_joints(s), (std::vector<int>{2, 3}));
}

TEST(GltfScene, ScaledArmatureAndUnitsEndUpInWorldMetres) {
    // A Blender-style FBX: armature scaled 100, file in centimetres (unit 0.01): metres again.
    AnimScene s = rig(100.0);
    s.unit_scale = 0.01;
    auto motions = scene_to_motions(s, AnimSampleOptions{2.0});
    ASSERT_EQ(motions.size(), 1u);
    const Motion& m = motions[0];
    EXPECT_EQ(m.name, "rig.test#walk");
    EXPECT_EQ(m.frames(), 3);  // t = 0, 0.5, 1
    EXPECT_EQ(m.skeleton.joints[0].name, "Hips");
    auto p = forward_kinematics(m, 1);  // t = 0.5: hips at (1, 1, 0), spine turned 45 degrees about z
    EXPECT_TRUE(p[0].isApprox(Vec3(1, 1, 0)));
    EXPECT_TRUE(p[1].isApprox(Vec3(1, 1.5, 0)));
    double h = std::sqrt(0.5);
    EXPECT_NEAR((p[2] - Vec3(1 - 0.3 * h, 1.5 + 0.3 * h, 0)).norm(), 0, 1e-12);  // head swings toward -x
    EXPECT_TRUE(p[3].isApprox(Vec3(1.1, 0.5, 0)));
    EXPECT_TRUE(m.translation.empty());
    EXPECT_FALSE(m.skeleton.joints[1].end_site);  // Spine is keyed
    EXPECT_TRUE(m.skeleton.joints[2].end_site && m.skeleton.joints[3].end_site);  // unkeyed leaves
}

TEST(GltfScene, AxesTurnAZUpFileToYUp) {
    AnimScene s = rig(1.0);
    s.axes << 1, 0, 0, 0, 0, 1, 0, -1, 0;  // (x, y, z) -> (x, z, -y)
    Motion m = scene_to_motions(s, AnimSampleOptions{1.0}).at(0);
    auto p = forward_kinematics(m, 0);
    EXPECT_TRUE(p[0].isApprox(Vec3(0, 0, -1)));   // hips at file (0, 1, 0)
    EXPECT_TRUE(p[1].isApprox(Vec3(0, 0, -1.5)));
}

TEST(GltfScene, AnimatedBoneLengthGoesIntoTranslation) {
    AnimScene s = rig(1.0);
    s.clips[0].channels.push_back(channel(4, AnimPath::Translation, AnimInterp::Linear, {0, 1}, {0.1, -0.5, 0, 0.1, -0.9, 0}));
    Motion m = scene_to_motions(s, AnimSampleOptions{1.0}).at(0);
    ASSERT_FALSE(m.translation.empty());
    auto p = forward_kinematics(m, 1);
    EXPECT_TRUE(p[3].isApprox(Vec3(2.1, 0.1, 0))) << p[3].transpose();  // hips (2, 1, 0) + (0.1, -0.9, 0)
}

TEST(GltfScene, KeyRateSetsFpsAndFrameCount) {
    // Blender's glTF: float32 key times (k + 1) / 120 for k = 0..316.
    AnimClip c;
    AnimChannel ch = channel(0, AnimPath::Translation, AnimInterp::Linear, {}, {});
    for (int k = 0; k < 317; ++k) {
        ch.times.push_back(double(float((k + 1) / 120.0)));
        ch.values.insert(ch.values.end(), {0, 0, 0});
    }
    c.channels.push_back(ch);
    EXPECT_EQ(clip_fps(c, {}), 120.0);
    EXPECT_EQ(clip_frames(c, 120.0), 317.0);
    EXPECT_NEAR(clip_start(c), 1 / 120.0, 1e-8);
    EXPECT_EQ(clip_frames(c, 30.0), 80.0);  // 2.6333 s at 30 fps: frames 0..79
    EXPECT_EQ(clip_fps(c, AnimSampleOptions{24.0}), 24.0);
}

TEST(GltfScene, SparseKeysAreSampledAtOneFpsNotZero) {
    // Two keys 1000 s apart once gave a rate that rounded to 0 fps and a NaN sample time (fuzz_gltf).
    AnimScene s = rig(1.0);
    s.clips[0].channels = {channel(1, AnimPath::Translation, AnimInterp::Linear, {0, 1000}, {0, 1, 0, 1000, 1, 0})};
    EXPECT_EQ(clip_fps(s.clips[0], {}), 1.0);
    EXPECT_EQ(clip_frames(s.clips[0], 1.0), 1001.0);
    std::vector<Motion> m = scene_to_motions(s, {});
    ASSERT_EQ(m.size(), 1u);
    EXPECT_EQ(m[0].fps, 1.0);
    EXPECT_EQ(m[0].frames(), 1001);
    EXPECT_NEAR(m[0].root_position[500].x(), 500.0, 1e-9);
    EXPECT_TRUE(sample_vec3(s.clips[0].channels[0], std::nan("")).isApprox(Vec3(0, 1, 0)));
}

TEST(GltfScene, BrokenChannelsAreParseErrorsNamingTheClip) {
    AnimScene s = rig(1.0);
    s.clips[0].channels[0].times = {0, 0};  // not increasing
    try {
        scene_to_motions(s);
        FAIL() << "no error";
    } catch (const ParseError& e) {
        EXPECT_NE(std::string(e.what()).find("rig.test"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("'walk'"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("increase"), std::string::npos) << e.what();
    }
    s = rig(1.0);
    s.clips[0].channels[2].values.pop_back();
    EXPECT_THROW(scene_to_motions(s), ParseError);
    s = rig(1.0);
    s.clips[0].channels[1].node = 17;
    EXPECT_THROW(scene_to_motions(s), ParseError);
    s = rig(1.0);
    s.clips.clear();
    EXPECT_THROW(scene_to_motions(s), InputError);
}

namespace {
std::string base64(const std::string& in) {
    static const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    for (size_t i = 0; i < in.size(); i += 3) {
        uint32_t v = uint32_t(uint8_t(in[i])) << 16;
        if (i + 1 < in.size()) v |= uint32_t(uint8_t(in[i + 1])) << 8;
        if (i + 2 < in.size()) v |= uint32_t(uint8_t(in[i + 2]));
        out += t[(v >> 18) & 63];
        out += t[(v >> 12) & 63];
        out += i + 1 < in.size() ? t[(v >> 6) & 63] : '=';
        out += i + 2 < in.size() ? t[v & 63] : '=';
    }
    return out;
}

std::string floats(std::initializer_list<float> v) {
    return std::string(reinterpret_cast<const char*>(std::data(v)), v.size() * sizeof(float));
}
}  // namespace

// The case assimp 5.2.5 reads wrongly (it keeps only the key values: no tangents, no STEP):
// a CUBICSPLINE translation and a STEP rotation, sampled between the keys.
TEST(GltfScene, HandWrittenGltfWithCubicSplineAndStep) {
    if (!gltf_supported()) GTEST_SKIP() << "built without tinygltf";
    double h = std::sqrt(0.5);
    std::string data = floats({0, 1}) + floats({0, 0, 0, 0, 0, 0, 0, 2, 0, 0, -2, 0, 1, 0, 0, 0, 0, 0}) +
                       floats({0, 0, 0, 1, 0, float(h), 0, float(h)});
    nlohmann::json g = {
        {"asset", {{"version", "2.0"}}},
        {"nodes", {{{"name", "root"}, {"children", {1}}}, {{"name", "bone"}, {"translation", {1, 0, 0}}}}},
        {"buffers", {{{"byteLength", data.size()}, {"uri", "data:application/octet-stream;base64," + base64(data)}}}},
        {"bufferViews", {{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", 8}},
                         {{"buffer", 0}, {"byteOffset", 8}, {"byteLength", 72}},
                         {{"buffer", 0}, {"byteOffset", 80}, {"byteLength", 32}}}},
        {"accessors", {{{"bufferView", 0}, {"componentType", 5126}, {"count", 2}, {"type", "SCALAR"}, {"min", {0}}, {"max", {1}}},
                       {{"bufferView", 1}, {"componentType", 5126}, {"count", 6}, {"type", "VEC3"}},
                       {{"bufferView", 2}, {"componentType", 5126}, {"count", 2}, {"type", "VEC4"}}}},
        {"animations", {{{"name", "a"},
                         {"samplers", {{{"input", 0}, {"output", 1}, {"interpolation", "CUBICSPLINE"}},
                                       {{"input", 0}, {"output", 2}, {"interpolation", "STEP"}}}},
                         {"channels", {{{"sampler", 0}, {"target", {{"node", 0}, {"path", "translation"}}}},
                                       {{"sampler", 1}, {"target", {{"node", 0}, {"path", "rotation"}}}}}}}}}};
    Motion m = import_gltf(g.dump(), "interp.gltf", AnimSampleOptions{2.0}).at(0);
    ASSERT_EQ(m.frames(), 3);
    auto p = forward_kinematics(m, 1);  // t = 0.5: root (0.5, 0.5, 0) by the spline, not yet turned
    EXPECT_TRUE(p[0].isApprox(Vec3(0.5, 0.5, 0))) << p[0].transpose();
    EXPECT_TRUE(p[1].isApprox(Vec3(1.5, 0.5, 0))) << p[1].transpose();
    p = forward_kinematics(m, 2);  // t = 1: at (1, 0, 0), turned 90 degrees about y: bone to -z
    EXPECT_TRUE(p[1].isApprox(Vec3(1, 0, -1))) << p[1].transpose();
}
