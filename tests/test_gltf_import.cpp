// glTF/GLB and FBX import checked against independent truth: the files Blender made from CMU BVH
// files (scripts/make-test-animations) must give the joint positions of the BVH as mograph reads
// it, and of Blender's own evaluated pose, within 1e-4 m on every frame; clips, frames, joints,
// units and the ground root must be what the sources say.
#include <gtest/gtest.h>

#include <cstdio>

#include "anim_data.hpp"
#include "mograph/anim_import.hpp"
#include "mograph/motion_io.hpp"

using namespace mograph;
using test::animation;

namespace {

constexpr double kTol = 1e-4;  // metres

bool ends_with(const std::string& s, const std::string& suffix) {
    return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// The clip of an imported file that came from a Blender action: glTF names it after the action,
// Blender's FBX "<armature>|<action>".
const Motion* clip_for_action(const std::vector<Motion>& clips, const std::string& action) {
    for (const Motion& m : clips)
        if (ends_with(m.name, "#" + action) || ends_with(m.name, "|" + action)) return &m;
    return nullptr;
}

bool reader_built(const std::string& file) {
    return ends_with(file, ".fbx") ? fbx_supported() : gltf_supported();
}

nlohmann::json blender_dump(const nlohmann::json& entry) {
    return nlohmann::json::parse(test::read_file(animation(entry.at("blender_dump"))));
}

const nlohmann::json* dump_clip(const nlohmann::json& dump, const std::string& action) {
    for (const auto& c : dump.at("clips"))
        if (c.at("name") == action) return &c;
    return nullptr;
}

void report(const std::string& what, const test::Agreement& a) {
    std::printf("%-58s max %.3g m over %d frames x %d joints (worst %s)\n", what.c_str(), a.max_error, a.frames,
                a.joints, a.worst.c_str());
}

}  // namespace

TEST(GltfImport, EveryClipMatchesItsBvhSourceOnEveryFrame) {
    MOGRAPH_REQUIRE_ANIMATIONS();
    MOGRAPH_REQUIRE_MOCAP("cmu/bvh/07_01.bvh");
    const nlohmann::json manifest = test::animations_manifest();
    for (const auto& entry : manifest.at("files")) {
        std::string file = entry.at("file");
        if (!reader_built(file)) { std::printf("%s: reader not built, skipped\n", file.c_str()); continue; }
        std::vector<Motion> clips = load_motions({animation(file)});
        EXPECT_EQ(clips.size(), entry.at("clips").size()) << file;
        for (const auto& c : entry.at("clips")) {
            const Motion* m = clip_for_action(clips, c.at("action"));
            ASSERT_NE(m, nullptr) << file << " has no clip for action " << c.at("action");
            Motion bvh = load_motions({test::mocap(c.at("source"))}).at(0);
            EXPECT_EQ(m->frames(), bvh.frames()) << m->name;
            EXPECT_EQ(m->frames(), c.at("bvh_frames").get<int>()) << m->name;
            EXPECT_NEAR(m->fps, bvh.fps, 1e-3) << m->name;
            auto a = test::compare_positions(test::motion_positions(*m), test::motion_positions(bvh), test::bone_map(entry));
            report(m->name + " vs " + c.at("source").get<std::string>(), a);
            EXPECT_EQ(a.frames, bvh.frames()) << m->name;
            EXPECT_GE(a.joints, 43) << m->name;  // every BVH joint (glTF: all but the end sites)
            EXPECT_LT(a.max_error, kTol) << m->name << " worst at " << a.worst;
        }
    }
}

TEST(GltfImport, EveryClipMatchesBlendersEvaluatedPose) {
    MOGRAPH_REQUIRE_ANIMATIONS();
    const nlohmann::json manifest = test::animations_manifest();
    for (const auto& entry : manifest.at("files")) {
        std::string file = entry.at("file");
        if (!reader_built(file)) continue;
        std::vector<Motion> clips = load_motions({animation(file)});
        nlohmann::json dump = blender_dump(entry);
        for (const auto& c : entry.at("clips")) {
            const Motion* m = clip_for_action(clips, c.at("action"));
            const nlohmann::json* d = dump_clip(dump, c.at("action"));
            ASSERT_TRUE(m && d) << file << " " << c.at("action");
            auto a = test::compare_positions(test::motion_positions(*m), test::blender_positions(*d));
            report(m->name + " vs Blender", a);
            EXPECT_EQ(a.frames, d->at("frames").get<int>());
            EXPECT_GE(a.joints, 43);
            EXPECT_LT(a.max_error, kTol) << m->name << " worst at " << a.worst;
        }
    }
}

// The truth chain itself: Blender's BVH import (which made every file) poses the skeleton where
// mograph's BVH reader does. (These CMU files have ROOT OFFSET 0 0 0, so Blender's habit of not
// adding the ROOT OFFSET to the position channels makes no difference here.)
TEST(GltfImport, BlendersBvhImportAgreesWithMographsBvhReader) {
    MOGRAPH_REQUIRE_ANIMATIONS();
    MOGRAPH_REQUIRE_MOCAP("cmu/bvh/07_01.bvh");
    for (std::string trial : {"07_01", "09_06"}) {
        nlohmann::json dump = nlohmann::json::parse(test::read_file(animation(trial + ".blender.json")));
        Motion bvh = load_motions({test::mocap("cmu/bvh/" + trial + ".bvh")}).at(0);
        auto a = test::compare_positions(test::motion_positions(bvh), test::blender_positions(dump.at("clips").at(0)));
        report(trial + ".bvh (mograph) vs Blender's BVH import", a);
        EXPECT_EQ(a.frames, bvh.frames());
        EXPECT_EQ(a.joints, bvh.joints());  // 43 heads + 14 end-site tails
        EXPECT_LT(a.max_error, kTol) << a.worst;
    }
}

TEST(GltfImport, GroundRootIsTheHipsAndCarriesTheTranslation) {
    MOGRAPH_REQUIRE_ANIMATIONS();
    for (std::string file : {"mixamo_pack.fbx", "mixamo_pack.glb", "07_01.fbx", "07_01.glb"}) {
        if (!reader_built(file)) continue;
        for (const Motion& m : load_motions({animation(file)})) {
            std::string want = file.rfind("mixamo", 0) == 0 ? "mixamorig:Hips" : "hip";
            EXPECT_EQ(m.skeleton.joints[0].name, want) << m.name;  // not the armature node above it
            EXPECT_EQ(m.skeleton.joints[0].parent, -1);
            EXPECT_GT(distance_travelled(m), 1.0) << m.name;      // the walks and runs cover metres
            EXPECT_TRUE(m.translation.empty()) << m.name << ": bones keep their lengths";
        }
    }
}

TEST(GltfImport, JointCountsFollowTheFormat) {
    MOGRAPH_REQUIRE_ANIMATIONS();
    MOGRAPH_REQUIRE_MOCAP("cmu/bvh/07_01.bvh");
    Motion bvh = load_motions({test::mocap("cmu/bvh/07_01.bvh")}).at(0);
    int end_sites = 0;
    for (const auto& j : bvh.skeleton.joints) end_sites += j.end_site;
    EXPECT_EQ(bvh.joints(), 57);
    EXPECT_EQ(end_sites, 14);
    if (fbx_supported()) {  // Blender's FBX adds a leaf bone per chain end: the BVH's End Sites
        Motion fbx = load_motions({animation("07_01.fbx")}).at(0);
        EXPECT_EQ(fbx.joints(), bvh.joints());
        int leaves = 0;
        for (const auto& j : fbx.skeleton.joints) leaves += j.end_site;
        EXPECT_EQ(leaves, end_sites);
    }
    if (gltf_supported()) {  // glTF keeps bone heads only: the End Sites are not in the file
        EXPECT_EQ(load_motions({animation("07_01.glb")}).at(0).joints(), bvh.joints() - end_sites);
    }
}

TEST(GltfImport, FbxUnitScaleFactorIsHonoured) {
    MOGRAPH_REQUIRE_ANIMATIONS();
    if (!fbx_supported()) GTEST_SKIP() << "built without assimp";
    // The same animation written in centimetres (UnitScaleFactor 1) and in metres (100).
    Motion cm = load_motions({animation("07_01.fbx")}).at(0);
    Motion m = load_motions({animation("07_01_metres.fbx")}).at(0);
    EXPECT_EQ(cm.unit, "cm");
    EXPECT_EQ(m.unit, "m");
    EXPECT_DOUBLE_EQ(cm.unit_scale, 0.01);
    EXPECT_DOUBLE_EQ(m.unit_scale, 1.0);
    auto a = test::compare_positions(test::motion_positions(cm), test::motion_positions(m));
    EXPECT_EQ(a.joints, 57);
    EXPECT_LT(a.max_error, 1e-5);  // both store float32: centimetres keep fewer digits below a metre
    EXPECT_NEAR(standing_height(cm), 1.49, 0.01);  // metres, as the BVH's
}

TEST(GltfImport, MixamoPackHasFiveClipsWithTheirFrameCounts) {
    MOGRAPH_REQUIRE_ANIMATIONS();
    for (std::string file : {"mixamo_pack.fbx", "mixamo_pack.glb"}) {
        if (!reader_built(file)) continue;
        auto files = load_files({animation(file)});
        ASSERT_EQ(files.size(), 5u) << file;
        std::map<std::string, int> frames;
        for (const auto& f : files) {
            EXPECT_EQ(f.name, f.motion->name);
            EXPECT_EQ(f.name.rfind(file + "#", 0), 0u) << f.name;
            std::string clip = f.name.substr(f.name.find('|') == std::string::npos ? f.name.find('#') + 1 : f.name.find('|') + 1);
            frames[clip] = f.motion->frames();
        }
        // The CMU Daz BVH headers' Frames: values (SOURCES.md).
        std::map<std::string, int> want{{"walk_07_01", 317}, {"slow_walk_07_04", 450}, {"walk_08_02", 310},
                                        {"stride_08_05", 299}, {"run_09_01", 149}};
        EXPECT_EQ(frames, want) << file;
    }
}
