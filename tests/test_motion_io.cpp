// Format detection, the ASF-then-AMC grouping rule, and `mograph info` on the real files.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "mograph/error.hpp"
#include "mograph/motion_io.hpp"
#include "test_support.hpp"

using namespace mograph;

namespace {
// Runs the CLI, returns stdout; exit code in *code.
std::string run_cli(const std::string& args, int* code) {
    std::string cmd = std::string(MOGRAPH_CLI) + " " + args + " 2>/dev/null";
    FILE* p = popen(cmd.c_str(), "r");
    std::string out;
    std::array<char, 4096> buf;
    size_t n;
    while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) out.append(buf.data(), n);
    int st = pclose(p);
    *code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
    return out;
}
}  // namespace

TEST(MotionIo, DetectsFormatByExtensionThenContent) {
    EXPECT_EQ(detect_format("a/WALK.BVH", ""), FileFormat::Bvh);
    EXPECT_EQ(detect_format("x.asf", ""), FileFormat::Asf);
    EXPECT_EQ(detect_format("x.amc", ""), FileFormat::Amc);
    EXPECT_EQ(detect_format("x.c3d", ""), FileFormat::C3d);
    EXPECT_EQ(detect_format("upload", "\r\n HIERARCHY\nROOT a"), FileFormat::Bvh);
    EXPECT_EQ(detect_format("upload", ":version 1.10\n:root\n"), FileFormat::Asf);
    EXPECT_EQ(detect_format("upload", "#!OML:ASF x\n:FULLY-SPECIFIED\n:DEGREES\n1\n"), FileFormat::Amc);
    EXPECT_EQ(detect_format("upload", "hello"), FileFormat::Unknown);
}

TEST(MotionIo, AmcWithoutAsfAndUnknownFormatAreClearErrors) {
    try {
        load_files_from_bytes({{"walk.amc", ":FULLY-SPECIFIED\n1\nroot 0 0 0 0 0 0\n"}});
        FAIL() << "no error";
    } catch (const ParseError& e) {
        EXPECT_NE(std::string(e.what()).find("walk.amc"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("ASF"), std::string::npos) << e.what();
    }
    EXPECT_THROW(load_files_from_bytes({{"notes.txt", "hello"}}), ParseError);
    EXPECT_THROW(load_files({"/nonexistent/dir/x.bvh"}), ParseError);
}

TEST(MotionIo, LoadsEveryRealFileWithTheCountsOfSources) {
    MOGRAPH_REQUIRE_MOCAP("cmu/asf_amc/16.asf");
    using test::mocap;
    auto files = load_files({mocap("cmu/bvh/07_01.bvh"), mocap("cmu/asf_amc/16.asf"),
                             mocap("cmu/asf_amc/16_12.amc"), mocap("cmu/asf_amc/16_29.amc"),
                             mocap("cmu/c3d/85_02.c3d")});
    ASSERT_EQ(files.size(), 4u);  // the ASF yields no entry of its own
    EXPECT_EQ(files[0].motion->frames(), 317);
    EXPECT_EQ(files[1].motion->frames(), 441);
    EXPECT_EQ(files[2].motion->frames(), 282);
    EXPECT_EQ(files[3].markers->frames(), 810);
    EXPECT_EQ(files[3].markers->markers(), 41);
    auto motions = load_motions({mocap("cmu/c3d/85_02.c3d")});  // markers become joints
    ASSERT_EQ(motions.size(), 1u);
    EXPECT_EQ(motions[0].frames(), 810);
}

TEST(CliInfo, TableAndJsonOnRealFiles) {
    MOGRAPH_REQUIRE_MOCAP("cmu/c3d/85_02.c3d");
    using test::mocap;
    int code = 0;
    std::string table = run_cli("info " + mocap("cmu/c3d/85_02.c3d") + " " + mocap("cmu/bvh/09_06.bvh"), &code);
    EXPECT_EQ(code, 0);
    EXPECT_NE(table.find("85_02.c3d"), std::string::npos) << table;
    EXPECT_NE(table.find("810"), std::string::npos) << table;
    EXPECT_NE(table.find("41 markers"), std::string::npos) << table;
    EXPECT_NE(table.find("142"), std::string::npos) << table;
    auto j = nlohmann::json::parse(run_cli("info --json --drop-tpose " + mocap("cmu/bvh/09_06.bvh"), &code));
    EXPECT_EQ(code, 0);
    EXPECT_EQ(j.at(0).at("frames"), 141);
    EXPECT_EQ(j.at(0).at("unit"), "cm");
    EXPECT_NEAR(j.at(0).at("fps").get<double>(), 120.0, 1e-3);
}

TEST(CliInfo, BadInputExitsTwoWithTheFileName) {
    int code = 0;
    FILE* p = popen((std::string(MOGRAPH_CLI) + " info /nonexistent/walk.bvh 2>&1").c_str(), "r");
    char buf[512] = {};
    size_t n = fread(buf, 1, sizeof buf - 1, p);
    int st = pclose(p);
    std::string err(buf, n);
    EXPECT_EQ(WEXITSTATUS(st), 2);
    EXPECT_NE(err.find("walk.bvh"), std::string::npos) << err;
    run_cli("info --unit parsecs x.bvh", &code);
    EXPECT_EQ(code, 2);
}
