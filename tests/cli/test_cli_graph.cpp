// `mograph graph build`, `graph grid-image` and `synthesize`: files written, the same motion as
// in process, exit code 2 with the file named on bad input.
#include <gtest/gtest.h>

#include <cstdlib>
#include <string>
#include <sys/wait.h>

#include "mograph/bvh.hpp"
#include "mograph/file_io.hpp"
#include "mograph/graph_io.hpp"
#include "mograph/synthesis.hpp"
#include "test_support.hpp"

using namespace mograph;

namespace {
int run(const std::string& args, std::string& output) {
    const std::string log = test::scratch_dir() + "cli.log";
    int status = std::system((std::string(MOGRAPH_CLI) + " " + args + " > " + log + " 2>&1").c_str());
    output = test::read_file(log);
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}
}  // namespace

TEST(GraphCli, BuildThenSynthesize) {
    const std::string dir = test::scratch_dir();
    std::string out;
    ASSERT_EQ(run("graph build --walker-seconds 8 -o " + dir + "g.bin", out), 0) << out;
    EXPECT_NE(out.find("before SCC:"), std::string::npos) << out;
    EXPECT_NE(out.find("after SCC:"), std::string::npos) << out;
    EXPECT_NE(out.find("grid "), std::string::npos) << out;
    MotionGraph g = graph_from_binary(test::read_file(dir + "g.bin"), "g.bin");
    EXPECT_GT(g.edge_count(), 0);
    ASSERT_EQ(run("synthesize " + dir + "g.bin --random-walk 50 --seed 4 -o " + dir + "walk.bvh", out), 0) << out;
    const std::string bvh = test::read_file(dir + "walk.bvh");
    EXPECT_EQ(bvh.rfind("HIERARCHY", 0), 0u);
    // The file holds the same motion synthesize gives in process.
    Motion expect = synthesize(g, random_walk(g, 50, 4));
    Motion got = parse_bvh(bvh, "walk.bvh", BvhOptions{1.0, false});
    ASSERT_EQ(got.frames(), expect.frames());
    EXPECT_NEAR((got.root_position.back() - expect.root_position.back()).norm(), 0, 1e-4);
    // Same seed, same file.
    ASSERT_EQ(run("synthesize " + dir + "g.bin --random-walk 50 --seed 4 -o " + dir + "walk2.bvh", out), 0) << out;
    EXPECT_EQ(test::read_file(dir + "walk2.bvh"), bvh);
}

TEST(GraphCli, GridImageWritesAPng) {
    const std::string dir = test::scratch_dir();
    std::string out;
    ASSERT_EQ(run("graph grid-image --walker-seconds 6 --size 128 -o " + dir + "grid.png", out), 0) << out;
    const std::string png = test::read_file(dir + "grid.png");
    ASSERT_GT(png.size(), 8u);
    EXPECT_EQ(png.substr(1, 3), "PNG");
    EXPECT_NE(out.find("selected (red)"), std::string::npos) << out;
    EXPECT_EQ(run("graph grid-image --walker-seconds 6 --size 3 -o " + dir + "g2.png", out), 2) << out;
}

TEST(GraphCli, EmptyGraphAndBadFilesAreClearErrors) {
    const std::string dir = test::scratch_dir();
    std::string out;
    EXPECT_EQ(run("graph build --walker-seconds 4 --threshold 1e-12 -o " + dir + "e.json", out), 2) << out;
    EXPECT_NE(out.find("empty graph: "), std::string::npos) << out;
    EXPECT_EQ(run("graph build --walker-seconds 4 -o " + dir + "e.txt", out), 2) << out;
    EXPECT_NE(out.find(".json or .bin"), std::string::npos) << out;
    write_file_atomic(dir + "junk.json", "{\"format\":\"mograph-graph\",\"version\":3}");
    EXPECT_EQ(run("synthesize " + dir + "junk.json -o " + dir + "x.bvh", out), 2) << out;
    EXPECT_NE(out.find("junk.json: version: unsupported format version 3"), std::string::npos) << out;
}
