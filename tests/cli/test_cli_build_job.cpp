// `mograph graph build-job DIR` in one process: it builds what the core's build_graph_files
// builds (the server's in-process build), writes DIR/out whole and then DIR/done, reports
// progress as lines, and refuses a folder with a missing input, a bad job.json or a finished build.
#include <gtest/gtest.h>

#include <filesystem>

#include "build_job_folder.hpp"
#include "cli_run.hpp"

using namespace mograph;
using namespace mograph::test;
namespace fs = std::filesystem;

namespace {

struct JobRun {
    int code = -1;
    std::string out, err;
};

JobRun build_job(const fs::path& dir) {
    JobRun r;
    const std::string err = (dir.parent_path() / "stderr.txt").string();
    r.out = run_command(std::string(MOGRAPH_CLI) + " graph build-job " + dir.string() + " 2> " + err, &r.code);
    r.err = read_file(err);
    return r;
}

// Nothing of a build: no out/, no done, no temp folder.
void expect_no_output(const fs::path& dir) {
    for (const auto& e : fs::directory_iterator(dir)) {
        const std::string name = e.path().filename().string();
        EXPECT_TRUE(name == "in" || name == kGraphJobFile) << "left behind: " << name;
    }
}

nlohmann::json without_timings(const std::string& summary) {
    nlohmann::json j = nlohmann::json::parse(summary);
    j["report"].erase("seconds");
    j["report"].erase("stage_seconds");
    return j;
}

}  // namespace

TEST(CliBuildJob, WritesTheFilesTheCoreBuildMakes) {
    const fs::path dir = fs::path(scratch_dir()) / "job";
    const GraphJob job = two_bvh_job();
    write_job_folder(dir, job);
    const JobRun r = build_job(dir);
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.out.find("progress load 1.0000\n"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("progress grid "), std::string::npos) << r.out;
    EXPECT_EQ(r.err, "");
    const std::vector<GraphFile> want = build_graph_files(job.datasets, job.request, job.grid_size);
    const std::vector<GraphFile> got = job_output(dir);
    ASSERT_EQ(got.size(), want.size());
    ASSERT_EQ(got.size(), 6u);  // two clips' frames, graph, png, grid.f32, json
    for (size_t i = 0; i < got.size(); ++i) {
        EXPECT_EQ(got[i].suffix, want[i].suffix);
        if (got[i].suffix == "json") EXPECT_EQ(without_timings(got[i].bytes), without_timings(want[i].bytes));
        else EXPECT_TRUE(got[i].bytes == want[i].bytes) << got[i].suffix << " differs";
    }
    EXPECT_EQ(nlohmann::json::parse(got.back().bytes)["datasets"],
              nlohmann::json({"upload:aaaaaaaaaaaaaaaa", "upload:bbbbbbbbbbbbbbbb"}));
    // A folder is built once.
    const JobRun again = build_job(dir);
    EXPECT_EQ(again.code, 2);
    EXPECT_NE(again.err.find("the job folder holds a finished build already"), std::string::npos) << again.err;
    EXPECT_TRUE(read_file((dir / kGraphJobOut / "graph").string()) == want[2].bytes);
}

TEST(CliBuildJob, AMissingInputIsNamedAndNothingIsWritten) {
    const fs::path dir = fs::path(scratch_dir()) / "job";
    write_job_folder(dir, two_bvh_job());
    fs::remove(dir / graph_job_input(1, 0));
    const JobRun r = build_job(dir);
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_EQ(r.err, "mograph: cannot read in/1-0 (walk9.bvh of dataset upload:bbbbbbbbbbbbbbbb) in the job folder: "
                     "cannot open file: No such file or directory\n");
    expect_no_output(dir);
}

TEST(CliBuildJob, ABadJobFileNamesTheField) {
    const fs::path dir = fs::path(scratch_dir()) / "job";
    write_job_folder(dir, two_bvh_job());
    auto j = nlohmann::json::parse(read_file((dir / kGraphJobFile).string()));
    j["datasets"][0]["files"][0]["path"] = "../../etc/passwd";  // a job reads only its own folder
    write_bytes(dir / kGraphJobFile, j.dump());
    JobRun r = build_job(dir);
    EXPECT_EQ(r.code, 2);
    EXPECT_NE(r.err.find("job.json: field 'datasets[0].files[0].path' must be \"in/0-0\""), std::string::npos) << r.err;
    j["datasets"][0]["files"][0]["path"] = "in/0-0";
    j["version"] = 99;
    write_bytes(dir / kGraphJobFile, j.dump());
    r = build_job(dir);
    EXPECT_EQ(r.code, 2);
    EXPECT_NE(r.err.find("job.json: graph job version 99, this mograph reads version 1"), std::string::npos) << r.err;
    write_bytes(dir / kGraphJobFile, "{");
    r = build_job(dir);
    EXPECT_EQ(r.code, 2);
    EXPECT_NE(r.err.find("job.json of the job folder is not JSON"), std::string::npos) << r.err;
    fs::remove(dir / kGraphJobFile);
    r = build_job(dir);
    EXPECT_EQ(r.code, 2);
    EXPECT_NE(r.err.find("cannot read the job folder's job.json: cannot open file"), std::string::npos) << r.err;
    expect_no_output(dir);
}

TEST(CliBuildJob, HelpSaysWhatItWritesAndPrints) {
    int code = -1;
    const std::string help = run_command(std::string(MOGRAPH_CLI) + " graph build-job --help", &code);
    EXPECT_EQ(code, 0);
    EXPECT_NE(help.find("mograph-server --mpi"), std::string::npos) << help;
    EXPECT_NE(help.find("progress STAGE FRACTION"), std::string::npos) << help;
    EXPECT_NE(help.find("--threads"), std::string::npos) << help;
}
