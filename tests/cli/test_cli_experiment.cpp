// `mograph train`, `rollout`, `export-bvh` and `experiment paper`: exit codes and files.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <sys/wait.h>
#include <unistd.h>

#include "mograph/policy.hpp"
#include "test_support.hpp"

using namespace mograph;

// ---- the command line: exit codes and files ---------------------------------------------------


namespace {
int run_cli(const std::string& args) {
    std::string cmd = std::string(MOGRAPH_CLI) + " " + args + " >/dev/null 2>&1";
    int rc = std::system(cmd.c_str());
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}
}  // namespace

TEST(Cli, TrainRolloutExperiment_AndBadInputExitsTwo) {
    namespace fs = std::filesystem;
    fs::path dir = fs::temp_directory_path() / ("mograph_rl_cli_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    std::string pol = (dir / "p.json").string(), pol2 = (dir / "p2.json").string();
    ASSERT_EQ(run_cli("train walker --preset exp2-2 --mode relative --episodes 2000 --seed 3 -q -o " + pol), 0);
    ASSERT_EQ(run_cli("train walker --preset exp2-2 --mode relative --episodes 2000 --seed 3 -q -o " + pol2), 0);
    Policy a = policy_from_text(test::read_file(pol), "p.json"), b = policy_from_text(test::read_file(pol2), "p2.json");
    EXPECT_EQ(q_table_hash(a), q_table_hash(b));
    EXPECT_EQ(a.episodes, 2000);
    EXPECT_EQ(run_cli("rollout walker " + pol + " --schedule 5s:+x,5s:+z -o " + (dir / "t.svg").string()), 0);
    EXPECT_NE(test::read_file((dir / "t.svg").string()).find("<svg"), std::string::npos);
    EXPECT_EQ(run_cli("rollout walker " + pol + " --schedule 10:+x -o " + (dir / "t.json").string()), 0);
    EXPECT_EQ(nlohmann::json::parse(test::read_file((dir / "t.json").string()))["edges"].size(), 10u);
    EXPECT_EQ(run_cli("export-bvh walker " + pol + " --schedule 3s:+x -o " + (dir / "o.bvh").string()), 0);
    EXPECT_EQ(test::read_file((dir / "o.bvh").string()).rfind("HIERARCHY", 0), 0u);
    EXPECT_EQ(run_cli("experiment paper --episodes 300 --ratios 0.2 -q --out " + (dir / "exp").string()), 0);
    EXPECT_TRUE(fs::exists(dir / "exp" / "index.html"));
    EXPECT_TRUE(fs::exists(dir / "exp" / "exp2-2_r20_paper" / "episode_first.svg"));
    EXPECT_TRUE(fs::exists(dir / "exp" / "exp1_r20_relative" / "metrics.json"));
    // Bad input: exit code 2.
    EXPECT_EQ(run_cli("train walker --preset exp3 -o " + pol), 2);
    EXPECT_EQ(run_cli("train walker --schedule 100:+x,oops -o " + pol), 2);
    EXPECT_EQ(run_cli("train walker --schedule 0:+x -o " + pol), 2);
    EXPECT_EQ(run_cli("train walker --episodes 0 -o " + pol), 2);
    EXPECT_EQ(run_cli("rollout walker " + (dir / "t.json").string() + " --schedule 10:+x -o x.svg"), 2);
    fs::remove_all(dir);
}
