// mograph export-gltf and mograph info on glTF/FBX: the exported GLB read back by mograph and by
// Blender (background mode) gives the joint positions mograph wrote (--positions) within 1e-4 m;
// `info` on the Blender-made test files gives the frames and joints of their BVH sources.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "../anim_data.hpp"
#include "cli_run.hpp"
#include "mograph/anim_import.hpp"
#include "mograph/motion_io.hpp"

using namespace mograph;

namespace {

std::string run(const std::string& cmd, int* code) { return mograph::test::run_command(cmd + " 2>&1", code); }

std::string cli(const std::string& args, int* code) { return run(std::string(MOGRAPH_CLI) + " " + args, code); }

// The JSON `info --json` prints after any progress lines.
nlohmann::json info_json(const std::string& file) {
    int code = 0;
    std::string out = cli("info --json " + file, &code);
    EXPECT_EQ(code, 0) << out;
    return nlohmann::json::parse(out.substr(out.find('[')));
}

bool have_blender() {
    int code = 0;
    run("command -v blender", &code);
    return code == 0;
}

const std::string kBlenderJoints = std::string(MOGRAPH_TEST_DATA) + "/../../scripts/blender/blender_joints.py";

}  // namespace

TEST(CliGltf, RandomWalkExportReadsBackNatively) {
    if (!gltf_supported()) GTEST_SKIP() << "built without tinygltf";
    std::string dir = test::scratch_dir();
    int code = 0;
    std::string out = cli("export-gltf walker --random-walk 40 --seed 2 -o " + dir + "walk.glb --positions " + dir + "walk.json", &code);
    ASSERT_EQ(code, 0) << out;
    auto truth = nlohmann::json::parse(test::read_file(dir + "walk.json")).at("clips").at(0);
    auto info = info_json(dir + "walk.glb");
    ASSERT_EQ(info.size(), 1u);
    EXPECT_EQ(info[0]["frames"], truth["frames"]);
    EXPECT_EQ(info[0]["joints"], truth["joints"].size());
    EXPECT_EQ(info[0]["format"], "gltf");
    Motion back = load_motions({dir + "walk.glb"}).at(0);
    auto a = test::compare_positions(test::motion_positions(back), test::blender_positions(truth));
    std::printf("export-gltf walk read by mograph: max %.3g m over %d frames x %d joints\n", a.max_error, a.frames, a.joints);
    EXPECT_EQ(a.joints, int(truth["joints"].size()));
    EXPECT_LT(a.max_error, 1e-4);
}

TEST(CliGltf, PolicyReplayExportHasTheFramesOfExportBvh) {
    if (!gltf_supported()) GTEST_SKIP() << "built without tinygltf";
    std::string dir = test::scratch_dir();
    int code = 0;
    std::string out = cli("graph build -o " + dir + "g.json", &code);
    ASSERT_EQ(code, 0) << out;
    out = cli("train " + dir + "g.json --preset exp1 --mode relative --episodes 500 --seed 1 -o " + dir + "p.json", &code);
    ASSERT_EQ(code, 0) << out;
    std::string replay = dir + "g.json " + dir + "p.json --schedule 4s:+x,4s:+z --steering bins --course 0 ";
    out = cli("export-gltf " + replay + "-o " + dir + "r.glb --positions " + dir + "r.json", &code);
    ASSERT_EQ(code, 0) << out;
    out = cli("export-bvh " + replay + "-o " + dir + "r.bvh", &code);
    ASSERT_EQ(code, 0) << out;
    Motion bvh = load_motions({dir + "r.bvh"}).at(0), glb = load_motions({dir + "r.glb"}).at(0);
    EXPECT_EQ(glb.frames(), bvh.frames());
    EXPECT_GT(glb.frames(), int(7 * glb.fps));  // 8 s of replay
    auto a = test::compare_positions(test::motion_positions(glb), test::motion_positions(bvh));
    EXPECT_LT(a.max_error, 1e-4) << a.worst;  // the same synthesized motion through both writers
}

TEST(CliGltf, BlenderReadsTheExportBackWithTheSameJointPositions) {
    if (!gltf_supported()) GTEST_SKIP() << "built without tinygltf";
    if (!have_blender()) {
        if (test::data_required()) FAIL() << "no blender (MOGRAPH_REQUIRE_DATA=1; scripts/setup installs it)";
        GTEST_SKIP() << "no blender";
    }
    std::string dir = test::scratch_dir();
    int code = 0;
    std::string out = cli("export-gltf walker --random-walk 60 --seed 5 -o " + dir + "w.glb --positions " + dir + "w.json", &code);
    ASSERT_EQ(code, 0) << out;
    auto truth = nlohmann::json::parse(test::read_file(dir + "w.json")).at("clips").at(0);
    out = run("blender -b --factory-startup --python-exit-code 1 --python " + kBlenderJoints + " -- " + dir + "w.glb " + dir +
                  "w.blender.json --fps " + std::to_string(int(truth.at("fps").get<double>())), &code);
    ASSERT_EQ(code, 0) << out;
    auto clips = nlohmann::json::parse(test::read_file(dir + "w.blender.json")).at("clips");
    ASSERT_EQ(clips.size(), 1u);
    EXPECT_EQ(clips[0]["frames"], truth["frames"]);
    auto a = test::compare_positions(test::blender_positions(truth), test::blender_positions(clips[0]));
    std::printf("export-gltf walk read by Blender %s: max %.3g m over %d frames x %d joints\n",
                nlohmann::json::parse(test::read_file(dir + "w.blender.json")).value("blender", "?").c_str(), a.max_error,
                a.frames, a.joints);
    EXPECT_EQ(a.joints, int(truth["joints"].size()));
    EXPECT_EQ(a.frames, truth["frames"].get<int>());
    EXPECT_LT(a.max_error, 1e-4) << a.worst;
}

TEST(CliGltf, InfoOnTheTestAnimationsGivesTheBvhSourcesFramesAndJoints) {
    MOGRAPH_REQUIRE_ANIMATIONS();
    MOGRAPH_REQUIRE_MOCAP("cmu/bvh/07_01.bvh");
    const nlohmann::json manifest = test::animations_manifest();
    for (const auto& entry : manifest.at("files")) {
        std::string file = entry.at("file");
        bool fbx = file.size() > 4 && file.substr(file.size() - 4) == ".fbx";
        if (fbx ? !fbx_supported() : !gltf_supported()) continue;
        auto rows = info_json(test::animation(file));
        ASSERT_EQ(rows.size(), entry.at("clips").size()) << file;
        for (const auto& c : entry.at("clips")) {
            auto src = info_json(test::mocap(c.at("source")))[0];
            const nlohmann::json* row = nullptr;
            for (const auto& r : rows)
                if (r["file"].get<std::string>().find(c.at("action").get<std::string>()) != std::string::npos) row = &r;
            ASSERT_NE(row, nullptr) << file << " " << c.at("action");
            std::printf("%-40s %4d frames %2d joints | %s %4d frames %2d joints\n", (*row)["file"].get<std::string>().c_str(),
                        (*row)["frames"].get<int>(), (*row)["joints"].get<int>(), c.at("source").get<std::string>().c_str(),
                        src["frames"].get<int>(), src["joints"].get<int>());
            EXPECT_EQ((*row)["frames"], src["frames"]);
            EXPECT_NEAR((*row)["fps"].get<double>(), src["fps"].get<double>(), 1e-3);
            // FBX keeps the End Sites (Blender's leaf bones); glTF has the 43 bone heads only.
            EXPECT_EQ((*row)["joints"].get<int>(), src["joints"].get<int>() - (fbx ? 0 : 14));
        }
    }
}

TEST(CliGltf, BadFilesExitTwoNamingTheFile) {
    std::string dir = test::scratch_dir();
    {
        std::ofstream(dir + "cut.glb", std::ios::binary) << std::string("glTF\x02\0\0\0\xff\0\0\0", 12);
    }
    int code = 0;
    std::string out = cli("info " + dir + "cut.glb", &code);
    EXPECT_EQ(code, 2) << out;
    EXPECT_NE(out.find("cut.glb"), std::string::npos) << out;
    out = cli("export-gltf walker --random-walk 5 -o " + dir + "x.gltf", &code);
    EXPECT_EQ(code, 2) << out;  // only .glb is written
    out = cli("export-gltf -o " + dir + "x.glb", &code);
    EXPECT_EQ(code, 2) << out;  // nothing to export
}
