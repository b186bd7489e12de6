// The command line of the start protocol and the experiment over seeds: train --start, rollout
// --start, experiment paper --seeds twice (same table bytes), experiment readme, bad input.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sys/wait.h>

#include "mograph/policy.hpp"
#include "test_support.hpp"

using namespace mograph;
namespace fs = std::filesystem;

namespace {
int run_cli(const std::string& args, const std::string& log = "/dev/null") {
    std::string cmd = std::string(MOGRAPH_CLI) + " " + args + " >" + log + " 2>&1";
    int rc = std::system(cmd.c_str());
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}
void write(const std::string& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }
}  // namespace

TEST(PaperCli, TrainAndRolloutTakeTheStartProtocol) {
    const std::string d = test::scratch_dir();
    ASSERT_EQ(run_cli("train walker --episodes 300 --start fixed -q -o " + d + "f.json", d + "train.log"), 0);
    EXPECT_NE(test::read_file(d + "train.log").find("every episode started at node 0"), std::string::npos)
        << test::read_file(d + "train.log");
    EXPECT_EQ(policy_from_text(test::read_file(d + "f.json"), "f.json").start, "fixed");
    ASSERT_EQ(run_cli("train walker --episodes 300 --start fixed:7 -q -o " + d + "f7.json"), 0);
    EXPECT_EQ(nlohmann::json::parse(test::read_file(d + "f7.json"))["start"], "fixed:7");
    ASSERT_EQ(run_cli("train walker --episodes 300 -q -o " + d + "r.json"), 0);
    EXPECT_FALSE(nlohmann::json::parse(test::read_file(d + "r.json")).contains("start"));
    ASSERT_EQ(run_cli("rollout walker " + d + "f.json --start fixed --schedule 10:+x -o " + d + "t.json"), 0);
    nlohmann::json t = nlohmann::json::parse(test::read_file(d + "t.json"));
    EXPECT_EQ(t["x"][0], 0.0);
    EXPECT_EQ(t["z"][0], 0.0);
    EXPECT_EQ(t["edges"].size(), 10u);
    EXPECT_EQ(run_cli("train walker --start sometimes -o " + d + "x.json"), 2);
    EXPECT_EQ(run_cli("train walker --start fixed:100000 -o " + d + "x.json"), 2);
    EXPECT_EQ(run_cli("rollout walker " + d + "f.json --start random --schedule 10:+x -o " + d + "x.json"), 2);
    EXPECT_EQ(run_cli("rollout walker " + d + "f.json --steering round --schedule 10:+x -o " + d + "x.json"), 2);
    fs::remove_all(d);
}

TEST(PaperCli, ExperimentTwiceGivesTheSameTable_ReadmeTakesIt) {
    const std::string d = test::scratch_dir();
    const std::string args = "experiment paper --seeds 2 --episodes 300 --ratios 0.2 -q --label walker --out ";
    ASSERT_EQ(run_cli(args + d + "a", d + "a.log"), 0) << test::read_file(d + "a.log");
    ASSERT_EQ(run_cli(args + d + "b"), 0);
    const std::string ta = test::read_file(d + "a/table.md");
    EXPECT_EQ(ta, test::read_file(d + "b/table.md"));
    EXPECT_NE(ta.find("| walker | 20 % |"), std::string::npos);
    EXPECT_NE(test::read_file(d + "a.log").find("12 configurations x 2 seeds = 24 runs in"), std::string::npos);
    for (const char* id : {"exp1_r20_paper", "exp1_r20_paper_fixed", "exp2-2_r20_relative_fixed"})
        for (const char* f : {"episode_first.svg", "episode_last.svg", "horizon.svg", "replay.svg", "learning_curve.svg", "metrics.json"})
            EXPECT_TRUE(fs::exists(fs::path(d) / "a" / id / f)) << id << "/" << f;
    write(d + "R.md", "# R\n<!-- paper-results:begin -->\nold\n<!-- paper-results:end -->\ntail\n");
    ASSERT_EQ(run_cli("experiment readme " + d + "R.md " + d + "a"), 0);
    const std::string r = test::read_file(d + "R.md");
    EXPECT_NE(r.find(ta.substr(0, ta.size() - 1)), std::string::npos);
    EXPECT_EQ(r.find("old"), std::string::npos);
    EXPECT_NE(r.find("Run time"), std::string::npos);
    EXPECT_EQ(r.substr(r.size() - 5), "tail\n");
    // Bad input: exit code 2.
    write(d + "plain.md", "no markers\n");
    EXPECT_EQ(run_cli("experiment readme " + d + "plain.md " + d + "a"), 2);
    EXPECT_EQ(run_cli("experiment readme " + d + "R.md " + d + "nowhere"), 2);
    EXPECT_EQ(run_cli("experiment paper --seeds 0 --out " + d + "c"), 2);
    EXPECT_EQ(run_cli("experiment paper --starts sometimes --out " + d + "c"), 2);
    EXPECT_EQ(run_cli("experiment paper --steering round --out " + d + "c"), 2);
    fs::remove_all(d);
}

// Issue 11: C3D wherever a motion is accepted, the loader flags on experiment paper, and `walker`
// or a motion file wherever a GRAPH is expected.
TEST(PaperCli, MarkersAndOtherToolsFilesRunTheExperiment) {
    const std::string d = test::scratch_dir();
    const std::string markers = test::test_data("other_tools/walk_markers.c3d");
    const std::string args = "experiment paper --seeds 1 --episodes 200 --ratios 0.2 --modes paper -q --data ";
    ASSERT_EQ(run_cli(args + markers + " --out " + d + "c", d + "c.log"), 0) << test::read_file(d + "c.log");
    EXPECT_NE(test::read_file(d + "c/table.md").find("| walk_markers.c3d | 20 % |"), std::string::npos);
    const std::string stat = test::test_data("other_tools/static_root.bvh");
    EXPECT_EQ(run_cli(args + stat + " --root-joint Hips --bvh-positions replace --out " + d + "s"), 0);
    EXPECT_EQ(run_cli(args + stat + " --root-joint Pelvis --out " + d + "x", d + "x.log"), 2);
    EXPECT_NE(test::read_file(d + "x.log").find("static_root.bvh: --root-joint 'Pelvis' is not a joint"), std::string::npos)
        << test::read_file(d + "x.log");
    EXPECT_EQ(run_cli(args + stat + " --bvh-positions sum --out " + d + "x"), 2);
    ASSERT_EQ(run_cli("train " + markers + " --episodes 200 -q -o " + d + "p.json", d + "t.log"), 0) << test::read_file(d + "t.log");
    EXPECT_EQ(run_cli("rollout " + markers + " " + d + "p.json --schedule 10:+x -o " + d + "r.json"), 0);
    EXPECT_EQ(run_cli("synthesize walker --random-walk 10 -o " + d + "w.bvh"), 0);
    EXPECT_TRUE(fs::exists(d + "w.bvh"));
    fs::remove_all(d);
}
