// Durability: the server binary is SIGKILLed in the middle of a build and restarted on the same
// store. No partial artifact is served, the stray files are cleaned up, and the same build can
// be requested again and succeeds (with the same content id).
#include "server_test_support.hpp"

#include "mograph/graph_io.hpp"

using nlohmann::json;
using namespace mograph::test;
namespace fs = std::filesystem;

static std::vector<std::string> graph_files(const fs::path& store, const std::string& id) {
    std::vector<std::string> out;
    for (auto& e : fs::directory_iterator(store / "graphs"))
        if (e.path().filename().string().rfind(id, 0) == 0) out.push_back(e.path().filename().string());
    return out;
}

TEST(ServerDurability, KillNineMidBuildLeavesNothingHalfWritten) {
    TempDir tmp;
    fs::path store = tmp.path / "store";
    const std::string req = R"({"datasets": ["walker"], "params": {"ratio": 0.3}})";
    std::string id;
    {
        // The test hook holds the build for 30 s after its first files are written and before
        // the summary (the commit marker) is: the kill lands in that window.
        SpawnedServer s({"--port", "0", "--store", store.string(), "--workers", "1", "--debug-build-delay-ms", "30000"});
        ASSERT_GT(s.port, 0);
        auto c = s.client();
        auto r = c.Post("/api/graphs", req, "application/json");
        ASSERT_TRUE(r);
        ASSERT_EQ(r->status, 202) << r->body;
        id = json::parse(r->body)["id"];
        json st;
        for (int i = 0; i < 1200; ++i) {  // until the build is storing (at most 60 s)
            st = body_json(c.Get(("/api/jobs/" + id).c_str()));
            if (st.value("stage", "") == "storing") break;
            std::this_thread::sleep_for(std::chrono::milliseconds(50));
        }
        ASSERT_EQ(st.value("stage", ""), "storing") << st.dump();
        EXPECT_FALSE(graph_files(store, id).empty());  // some files are there ...
        EXPECT_FALSE(fs::exists(store / "graphs" / (id + ".json")));  // ... the marker is not
        EXPECT_EQ(c.Get(("/api/graphs/" + id).c_str())->status, 202);
        s.kill9();
    }
    // What a kill inside write_file_atomic leaves: a temp file next to its target.
    write_text(store / "graphs" / (id + ".json.tmp.99999"), "{\"nodes\": 12, \"trunc");
    {
        SpawnedServer s({"--port", "0", "--store", store.string(), "--workers", "1"});
        ASSERT_GT(s.port, 0);
        auto c = s.client();
        // Nothing of the killed build is visible or left on disk.
        for (const char* part : {"", "/grid.png", "/motion", "/graph"}) {
            auto r = c.Get(("/api/graphs/" + id + part).c_str());
            ASSERT_TRUE(r);
            EXPECT_EQ(r->status, 404) << part;
        }
        EXPECT_TRUE(graph_files(store, id).empty());
        json h = body_json(c.Get("/api/health"));
        EXPECT_GE(h["store"]["stray_files_removed"], 1);
        // The same request builds again, under the same id, and succeeds.
        auto r = c.Post("/api/graphs", req, "application/json");
        ASSERT_EQ(r->status, 202) << r->body;
        EXPECT_EQ(json::parse(r->body)["id"], id);
        EXPECT_EQ(wait_job(c, id)["state"], "done");
        auto g = c.Get(("/api/graphs/" + id).c_str());
        ASSERT_EQ(g->status, 200);
        EXPECT_GT(json::parse(g->body)["node_count"].get<int>(), 0);
        auto whole = c.Get(("/api/graphs/" + id + "/graph").c_str());
        ASSERT_EQ(whole->status, 200);
        EXPECT_EQ(mograph::graph_from_binary(whole->body, "served").node_count(), json::parse(g->body)["node_count"].get<int>());
        EXPECT_EQ(c.Get(("/api/graphs/" + id + "/motion").c_str())->body.substr(0, 4), "MGVF");
        EXPECT_EQ(c.Get(("/api/graphs/" + id + "/grid.png").c_str())->body.substr(1, 3), "PNG");
    }
    {
        // A third start finds the finished graph from the files alone: served, not rebuilt.
        SpawnedServer s({"--port", "0", "--store", store.string()});
        auto c = s.client();
        EXPECT_EQ(c.Get(("/api/graphs/" + id).c_str())->status, 200);
        auto r = c.Post("/api/graphs", req, "application/json");
        EXPECT_EQ(r->status, 200);
        EXPECT_EQ(json::parse(r->body)["state"], "done");
        EXPECT_EQ(body_json(c.Get("/api/health"))["builds_started"], 0);
    }
}
