// Format detection, the ASF-then-AMC grouping rule, and loading the real files.
#include <gtest/gtest.h>

#include "mograph/error.hpp"
#include "mograph/motion_io.hpp"

#include <cmath>
#include <stdexcept>
#include <vector>
#include "test_support.hpp"

using namespace mograph;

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

// Issue 11: the AMC rate (an option, since AMC stores none) must be 1..10000 Hz, and the error names
// the file; the root joint option names an existing joint of every motion.
TEST(MotionIo, AmcRateOutOfRangeNamesTheFile) {
    const std::string asf = test::read_file(test::test_data("asf_amc/tiny.asf"));
    const std::string amc = test::read_file(test::test_data("asf_amc/tiny.amc"));
    for (double fps : {0.5, 0.0, 20000.0, std::nan("")}) {
        LoadOptions o;
        o.amc_fps = fps;
        try {
            load_files_from_bytes({{"tiny.asf", asf}, {"walk.amc", amc}}, o);
            ADD_FAILURE() << fps << ": no error";
        } catch (const InputError& e) {
            EXPECT_NE(std::string(e.what()).find("walk.amc: the AMC frame rate (--amc-fps) must be 1..10000 Hz"),
                      std::string::npos)
                << e.what();
        }
    }
    LoadOptions ok;
    ok.amc_fps = 10000;
    EXPECT_NO_THROW(load_files_from_bytes({{"tiny.asf", asf}, {"walk.amc", amc}}, ok));
}

// in_stage: a standard-library exception becomes an error naming the input and the stage;
// InputError passes unchanged (it already names its file).
TEST(MotionIo, StageErrorsNameTheFileAndTheStage) {
    try {
        in_stage("walk.c3d", "graph build", [] { std::vector<int> v; v.resize(size_t(-1) / 2); return 0; });
        FAIL() << "no error";
    } catch (const StageError& e) {
        EXPECT_EQ(std::string(e.what()).rfind("walk.c3d: graph build: ", 0), 0u) << e.what();
    }
    try {
        in_stage("walk.c3d", "load", [] { throw std::out_of_range("vector::_M_range_check"); });
        FAIL() << "no error";
    } catch (const StageError& e) {
        EXPECT_EQ(std::string(e.what()), "walk.c3d: load: vector::_M_range_check");
    }
    EXPECT_THROW(in_stage("walk.c3d", "load", [] { throw ParseError("walk.c3d", 3, "bad"); }), ParseError);
    EXPECT_EQ(in_stage("x", "y", [] { return 7; }), 7);
}
