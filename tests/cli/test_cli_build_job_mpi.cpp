// `mpirun -np N mograph graph build-job DIR`: the ranks write the same files as one process; a
// rank whose copy of the job folder lacks an input ends the job with an error naming that rank
// and file, and no rank writes anything.
#include <gtest/gtest.h>

#include <filesystem>

#include "build_job_folder.hpp"
#include "cli_run.hpp"

using namespace mograph;
using namespace mograph::test;
namespace fs = std::filesystem;

namespace {

const std::string kMpirun = "mpirun --oversubscribe --allow-run-as-root";

std::string cli_job(const fs::path& dir) { return std::string(MOGRAPH_CLI) + " graph build-job " + dir.string(); }

int run(const std::string& cmd, std::string& output) {
    int code = -1;
    output = run_command(cmd + " 2>&1", &code);
    return code;
}

bool has_output(const fs::path& dir) {
    for (const auto& e : fs::directory_iterator(dir))
        if (e.path().filename() != "in" && e.path().filename() != kGraphJobFile) return true;
    return false;
}

}  // namespace

TEST(CliBuildJobMpi, RanksWriteTheSameFilesAsOneProcess) {
    const fs::path base = scratch_dir();
    const GraphJob job = two_bvh_job();
    write_job_folder(base / "one", job);
    std::string out;
    ASSERT_EQ(run(cli_job(base / "one"), out), 0) << out;
    const std::vector<GraphFile> one = job_output(base / "one");
    ASSERT_EQ(one.size(), 6u);
    for (int n : {2, 3}) {
        const fs::path dir = base / ("np" + std::to_string(n));
        write_job_folder(dir, job);
        ASSERT_EQ(run(kMpirun + " -np " + std::to_string(n) + " " + cli_job(dir), out), 0) << out;
        const std::vector<GraphFile> got = job_output(dir);
        ASSERT_EQ(got.size(), one.size()) << out;
        for (size_t i = 0; i + 1 < got.size(); ++i)  // the summary's timings differ
            EXPECT_TRUE(got[i].suffix == one[i].suffix && got[i].bytes == one[i].bytes)
                << "-np " << n << ": " << got[i].suffix << " differs from one process's";
        for (int r = 0; r < n; ++r)  // every rank computed its share
            EXPECT_NE(out.find("rank " + std::to_string(r) + ": "), std::string::npos) << out;
        // Progress comes from rank 0 alone: each stage's end once.
        size_t loads = 0;
        for (size_t at = 0; (at = out.find("progress load 1.0000", at)) != std::string::npos; ++at) ++loads;
        EXPECT_EQ(loads, 1u) << out;
    }
}

// Each rank reads the folder its node sees: here rank 1's copy (or rank 0's) lacks the second
// dataset's file (MPMD: one program line per rank).
TEST(CliBuildJobMpi, AMissingInputOnOneRankNamesThatRank) {
    const fs::path base = scratch_dir();
    write_job_folder(base / "whole", two_bvh_job());
    write_job_folder(base / "partial", two_bvh_job());
    fs::remove(base / "partial" / graph_job_input(1, 0));
    for (int missing : {1, 0}) {
        const fs::path rank0 = missing == 0 ? base / "partial" : base / "whole";
        const fs::path rank1 = missing == 1 ? base / "partial" : base / "whole";
        std::string out;
        EXPECT_EQ(run(kMpirun + " -np 1 " + cli_job(rank0) + " : -np 1 " + cli_job(rank1), out), 2) << out;
        EXPECT_NE(out.find("mograph: the inputs could not be read on 1 of 2 ranks; rank " +
                           std::to_string(missing) + ": cannot read in/1-0 (walk9.bvh of dataset upload:bbbbbbbbbbbbbbbb)"),
                  std::string::npos) << out;
        EXPECT_EQ(out.find("rank " + std::to_string(1 - missing) + ": cannot read"), std::string::npos) << out;
        EXPECT_FALSE(has_output(base / "whole")) << out;
        EXPECT_FALSE(has_output(base / "partial")) << out;
    }
}
