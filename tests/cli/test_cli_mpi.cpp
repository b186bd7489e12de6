// `mpirun -np N mograph graph build`: the sharded build writes the same graph bytes as one
// process, for N = 1, 2 and 3 (uneven shards), on a synthetic corpus and on CMU subject 16.
#include <gtest/gtest.h>

#include <cstdlib>
#include <string>
#include <sys/wait.h>

#include "test_support.hpp"

namespace {

using mograph::test::read_file;
using mograph::test::scratch_dir;

int run(const std::string& cmd, std::string& output) {
    const std::string log = scratch_dir() + "cmd.log";
    const int status = std::system((cmd + " > " + log + " 2>&1").c_str());
    output = read_file(log);
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string mpirun(int ranks) {
    return "mpirun --oversubscribe --allow-run-as-root -np " + std::to_string(ranks) + " " + MOGRAPH_CLI;
}

// Builds `inputs` in process and with 1, 2 and 3 ranks; every file must hold the same bytes.
void expect_same_bytes_sharded(const std::string& inputs) {
    const std::string dir = scratch_dir();
    std::string out;
    ASSERT_EQ(run(std::string(MOGRAPH_CLI) + " graph build " + inputs + " -o " + dir + "one.bin", out), 0) << out;
    const std::string one = read_file(dir + "one.bin");
    ASSERT_GT(one.size(), 100u);
    for (int n : {1, 2, 3}) {
        const std::string file = dir + "np" + std::to_string(n) + ".bin";
        ASSERT_EQ(run(mpirun(n) + " graph build " + inputs + " -o " + file, out), 0) << out;
        EXPECT_NE(out.find("sharded over " + std::to_string(n) + " rank"), std::string::npos) << out;
        for (int r = 0; r < n; ++r)  // every rank says what it computed, how fast, and what it sent
            EXPECT_NE(out.find("rank " + std::to_string(r) + ":"), std::string::npos) << out;
        EXPECT_NE(out.find("pairs/s), sent "), std::string::npos) << out;
        EXPECT_TRUE(read_file(file) == one) << "-np " << n << " wrote other bytes than one process\n" << out;
    }
}

}  // namespace

TEST(MpiBuild, WalkerCorpusSameBytesAsOneProcess) {
    expect_same_bytes_sharded("--walkers 6 --walker-seconds 30");
}

TEST(MpiBuild, Cmu16SameBytesAsOneProcess) {
    std::string files = mograph::test::mocap("cmu/asf_amc/16.asf");
    MOGRAPH_REQUIRE_MOCAP("cmu/asf_amc/16.asf");
    for (const char* t : {"12", "13", "14", "15", "16", "17", "18", "24", "26", "29"}) {
        const std::string amc = std::string("cmu/asf_amc/16_") + t + ".amc";
        MOGRAPH_REQUIRE_MOCAP(amc);
        files += " " + mograph::test::mocap(amc);
    }
    expect_same_bytes_sharded(files);
}

TEST(MpiBuild, BadInputFailsOnEveryRankWithTheFileNamed) {
    std::string out;
    const std::string bad = scratch_dir() + "bad.bvh";
    ASSERT_EQ(std::system(("printf 'HIERARCHY\\nROOT x\\n' > " + bad).c_str()), 0);
    EXPECT_NE(run(mpirun(2) + " graph build " + bad + " -o " + scratch_dir() + "g.bin", out), 0) << out;
    EXPECT_NE(out.find("bad.bvh"), std::string::npos) << out;
    EXPECT_EQ(out.find("bad.bvh"), out.rfind("bad.bvh")) << "said once, by rank 0\n" << out;
    EXPECT_EQ(out.find("MPI_ABORT"), std::string::npos) << "every rank knew: a clean end\n" << out;
}

// Each rank reads the inputs its node sees: here one rank lacks the file (MPMD: a program line
// per rank). The job ends (not rank 0 waiting for ever in the first exchange), names that rank
// and writes no graph.
TEST(MpiBuild, AMissingInputOnOneRankNamesThatRank) {
    MOGRAPH_REQUIRE_MOCAP("cmu/bvh/07_01.bvh");
    const std::string dir = scratch_dir();
    const std::string good = mograph::test::mocap("cmu/bvh/07_01.bvh"), gone = dir + "gone.bvh", graph = dir + "g.bin";
    std::string out;
    const std::string base = "timeout 120 mpirun --oversubscribe --allow-run-as-root -np 1 ";
    EXPECT_EQ(run(base + MOGRAPH_CLI + " graph build " + good + " -o " + graph + " : -np 1 " + MOGRAPH_CLI +
                      " graph build " + gone + " -o " + graph, out), 2) << out;
    EXPECT_NE(out.find("mograph: the inputs could not be read on 1 of 2 ranks; rank 1: "), std::string::npos) << out;
    EXPECT_NE(out.find("gone.bvh"), std::string::npos) << out;
    EXPECT_EQ(out.find("rank 0: "), std::string::npos) << out;
    EXPECT_NE(std::system(("test -e " + graph).c_str()), 0) << "no graph is written";
}

TEST(MpiBuild, GridPictureIsRefusedWhenSharded) {
    std::string out;
    EXPECT_EQ(run(mpirun(2) + " graph grid-image --walker-seconds 8 -o " + scratch_dir() + "g.png", out), 2) << out;
    EXPECT_NE(out.find("one process"), std::string::npos) << out;
}

// A rank that dies mid-build (here a shell standing in for rank 1, killed by signal 9): mpirun
// ends the whole job, naming that rank, and rank 0 writes no graph.
TEST(MpiBuild, ARankThatDiesEndsTheJobNamingIt) {
    const std::string graph = scratch_dir() + "g.bin";
    std::string out;
    EXPECT_NE(run("timeout 120 mpirun --oversubscribe --allow-run-as-root -np 1 " + std::string(MOGRAPH_CLI) +
                      " graph build --walkers 4 --walker-seconds 30 -o " + graph + " : -np 1 sh -c 'sleep 0.3; kill -9 $$'",
                  out), 0) << out;
    EXPECT_NE(out.find("rank 1"), std::string::npos) << out;
    EXPECT_NE(out.find("signal 9"), std::string::npos) << out;
    EXPECT_NE(std::system(("test -e " + graph).c_str()), 0) << "no graph is written\n" << out;
}
