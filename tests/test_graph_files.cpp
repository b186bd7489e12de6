// A stored graph's files (graph_files.hpp): their order and names, and the job folder's two JSON
// files read back as written, with bad fields named.
#include <gtest/gtest.h>

#include "mograph/bvh.hpp"
#include "mograph/error.hpp"
#include "mograph/graph_files.hpp"
#include "mograph/graph_io.hpp"
#include "mograph/synthetic.hpp"

using namespace mograph;
using nlohmann::json;

TEST(GraphFiles, TheFilesOfAWalkerGraphInWriteOrder) {
    const std::vector<GraphDataset> datasets{{"walker", true, {}}};
    const std::vector<GraphFile> files = build_graph_files(datasets, GraphRequest{}, 64);
    std::vector<std::string> names;
    for (const auto& f : files) names.push_back(f.suffix);
    EXPECT_EQ(names, (std::vector<std::string>{"clip0.mgvf", "graph", "png", "grid.f32", "json"}));
    const MotionGraph g = graph_from_binary(files[1].bytes, "graph");
    const json summary = json::parse(files.back().bytes);
    EXPECT_EQ(summary["node_count"], g.node_count());
    EXPECT_EQ(summary["datasets"], json({"walker"}));
    EXPECT_EQ(summary["grid"]["width"].get<size_t>() * summary["grid"]["height"].get<size_t>() * 4, files[3].bytes.size());
    EXPECT_LE(summary["grid"]["width"], 64);
    EXPECT_THROW(build_graph_files({}, GraphRequest{}, 64), InputError);  // no motion
}

TEST(GraphFiles, AJobReadsBackAsWrittenWithoutItsBytes) {
    GraphJob job;
    job.request.graph.ratio = 0.4;
    job.request.load.amc_fps = 60;
    job.grid_size = 300;
    job.datasets = {{"walker", true, {}}, {"data:16.asf", false, {{"16.asf", "x"}, {"16_01.amc", "y"}}}};
    const json j = graph_job_json(job);
    EXPECT_EQ(j["datasets"][1]["files"][1], json({{"name", "16_01.amc"}, {"path", "in/1-1"}}));
    const GraphJob back = graph_job_from_json(json::parse(j.dump()), "job.json");
    EXPECT_EQ(back.request.graph.ratio, 0.4);
    EXPECT_EQ(back.request.load.amc_fps, 60);
    EXPECT_EQ(back.grid_size, 300);
    ASSERT_EQ(back.datasets.size(), 2u);
    EXPECT_TRUE(back.datasets[0].walker);
    EXPECT_EQ(back.datasets[1].id, "data:16.asf");
    ASSERT_EQ(back.datasets[1].files.size(), 2u);
    EXPECT_EQ(back.datasets[1].files[1].name, "16_01.amc");
    EXPECT_EQ(back.datasets[1].files[1].bytes, "");
}

TEST(GraphFiles, BadJobFieldsAreNamed) {
    GraphJob job;
    job.datasets = {{"upload:x", false, {{"a.bvh", ""}}}};
    const json good = graph_job_json(job);
    auto message = [](const json& j) {
        try {
            graph_job_from_json(j, "job.json");
        } catch (const InputError& e) {
            return std::string(e.what());
        }
        return std::string("no error");
    };
    json j = good;
    j["datasets"][0]["files"][0]["path"] = "/etc/passwd";
    EXPECT_EQ(message(j), "job.json: field 'datasets[0].files[0].path' must be \"in/0-0\"");
    j = good;
    j["datasets"][0].erase("walker");
    EXPECT_EQ(message(j), "job.json: no field 'datasets[0].walker'");
    j = good;
    j["grid_size"] = "big";
    EXPECT_EQ(message(j), "job.json: field 'grid_size' has the wrong type");
    j = good;
    j["datasets"] = json::array();
    EXPECT_EQ(message(j), "job.json: field 'datasets' is empty");
    j = good;
    j["format"] = "other";
    EXPECT_EQ(message(j), "job.json: not a graph job (no \"format\": \"mograph-graph-job\")");
    j = good;
    j["request"]["ratio"] = 7;
    EXPECT_NE(message(j).find("ratio"), std::string::npos) << message(j);
    EXPECT_EQ(message(good), "no error");
}

TEST(GraphFiles, TheDoneFileListsPlainNamesEndingWithTheSummary) {
    const std::vector<GraphFile> files{{"graph", ""}, {"json", ""}};
    EXPECT_EQ(graph_job_done_from_json(graph_job_done_json(files), "done"), (std::vector<std::string>{"graph", "json"}));
    EXPECT_THROW(graph_job_done_from_json(json{{"files", {"../graph", "json"}}}, "done"), InputError);
    EXPECT_THROW(graph_job_done_from_json(json{{"files", {"json", "graph"}}}, "done"), InputError);
    EXPECT_THROW(graph_job_done_from_json(json::object(), "done"), InputError);
}
