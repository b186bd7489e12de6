// Graph and policy endpoints over real HTTP with the built-in walker: build (202 -> job ->
// done), summary, grid image, viewer frames, whole graph; content ids; policies, rollouts.
#include "server_test_support.hpp"

#include <cstring>
#include <limits>

#include "mograph/bvh.hpp"
#include "mograph/distance_grid.hpp"
#include "mograph/point_clouds.hpp"
#include "mograph/graph_io.hpp"
#include "mograph/policy.hpp"
#include "mograph/viewer_frames.hpp"
#include "mograph/synthetic.hpp"
#include "pipeline.hpp"

using nlohmann::json;
using namespace mograph::test;

namespace {

struct ServerGraphs : ::testing::Test {
    static inline TempDir* tmp = nullptr;
    static inline LocalServer* server = nullptr;
    static inline std::string graph_id;
    static void SetUpTestSuite() {
        tmp = new TempDir;
        mograph::server::ServerOptions o;
        o.store_dir = (tmp->path / "store").string();
        server = new LocalServer(o);
        auto c = server->client();
        auto r = c.Post("/api/graphs", R"({"datasets": ["walker"]})", "application/json");
        ASSERT_TRUE(r);
        ASSERT_EQ(r->status, 202) << r->body;
        json j = json::parse(r->body);
        graph_id = j["id"];
        EXPECT_EQ(j["status_url"], "/api/jobs/" + graph_id);
        EXPECT_EQ(r->get_header_value("Location"), "/api/jobs/" + graph_id);
        json st = wait_job(c, graph_id);
        ASSERT_EQ(st["state"], "done") << st.dump();
        EXPECT_EQ(st["result"], "/api/graphs/" + graph_id);
    }
    static void TearDownTestSuite() {
        delete server;
        delete tmp;
    }
};

}  // namespace

TEST_F(ServerGraphs, SummaryMatchesTheStoredGraph) {
    auto c = server->client();
    auto r = c.Get(("/api/graphs/" + graph_id).c_str());
    ASSERT_EQ(r->status, 200);
    EXPECT_EQ(r->get_header_value("Cache-Control"), "public, max-age=31536000, immutable");
    json s = json::parse(r->body);
    EXPECT_EQ(s["id"], graph_id);
    EXPECT_EQ(s["datasets"], json({"walker"}));
    // Independent check: the whole graph, decoded by the core reader, has these counts.
    auto g = c.Get(("/api/graphs/" + graph_id + "/graph").c_str());
    ASSERT_EQ(g->status, 200);
    mograph::MotionGraph mg = mograph::graph_from_binary(g->body, "served");
    EXPECT_GT(mg.node_count(), 0);
    EXPECT_EQ(s["node_count"], mg.node_count());
    EXPECT_EQ(s["edge_count"], mg.edge_count());
    EXPECT_EQ(s["nodes"].size(), size_t(mg.node_count()));
    EXPECT_EQ(s["clip_count"], 1);
    EXPECT_EQ(mg.clips.size(), 1u);
    // The request as normalized (params_json.hpp's dialect, every default filled in).
    EXPECT_EQ(s["request"]["window_seconds"], 1.0 / 3.0);
    EXPECT_EQ(s["request"]["blend_seconds"], 0.0);
    EXPECT_EQ(s["request"]["amc_fps"], 120.0);
    EXPECT_EQ(s["params"]["window_seconds"], mg.params.window_seconds);
    // ETag revalidation.
    auto again = c.Get(("/api/graphs/" + graph_id).c_str(), {{"If-None-Match", r->get_header_value("ETag")}});
    EXPECT_EQ(again->status, 304);
}

TEST_F(ServerGraphs, IdenticalRequestsGetTheSameIdAndNeverRebuild) {
    auto c = server->client();
    for (const char* body : {R"({"datasets": ["walker"]})", R"({"datasets": ["walker"], "params": {}})",
                             R"({"params": {"ratio": 0.2, "fps": 30.0}, "datasets": ["walker"]})"}) {
        auto r = c.Post("/api/graphs", body, "application/json");
        ASSERT_EQ(r->status, 200) << body << r->body;
        EXPECT_EQ(json::parse(r->body)["id"], graph_id) << body;
        EXPECT_EQ(json::parse(r->body)["state"], "done");
    }
    EXPECT_EQ(body_json(c.Get("/api/health"))["graph_builds"], 1);
}

TEST_F(ServerGraphs, GridImageIsAPng) {
    auto c = server->client();
    auto r = c.Get(("/api/graphs/" + graph_id + "/grid.png").c_str());
    ASSERT_EQ(r->status, 200) << r->body;
    EXPECT_EQ(r->get_header_value("Content-Type"), "image/png");
    ASSERT_GT(r->body.size(), 24u);
    EXPECT_EQ(r->body.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
    auto be32 = [&](size_t at) {
        const auto* b = reinterpret_cast<const unsigned char*>(r->body.data()) + at;
        return int(b[0]) << 24 | int(b[1]) << 16 | int(b[2]) << 8 | int(b[3]);
    };
    EXPECT_EQ(r->body.substr(12, 4), "IHDR");
    // The walker's 601 frames give ~590 window rows: drawn at most 512 pixels a side.
    EXPECT_GT(be32(16), 100);
    EXPECT_LE(be32(16), mograph::server::kGridImageSize);
    EXPECT_EQ(be32(16), be32(20));  // one clip against itself: square
    json grid = body_json(c.Get(("/api/graphs/" + graph_id).c_str()))["grid"];
    EXPECT_EQ(grid["width"], be32(16));
    EXPECT_EQ(grid["height"], be32(20));
}

// The served per-pixel distances are the minima over each pixel's block of the full grid,
// recomputed here in one tile from the walker (the graph's 30 fps are the walker's own).
TEST_F(ServerGraphs, GridDistancesAreTheBlockMinimaOfTheWholeGrid) {
    auto c = server->client();
    json grid = body_json(c.Get(("/api/graphs/" + graph_id).c_str()))["grid"];
    const int W = grid["width"], H = grid["height"], block = grid["block"], k = grid["window_frames"];
    auto r = c.Get(("/api/graphs/" + graph_id + "/grid.f32").c_str());
    ASSERT_EQ(r->status, 200);
    ASSERT_EQ(r->body.size(), size_t(W) * H * 4);
    std::vector<float> served(size_t(W) * H);
    std::memcpy(served.data(), r->body.data(), r->body.size());
    const std::vector<mograph::PointClouds> clouds{mograph::motion_points(mograph::make_walker())};
    const int n = clouds[0].frames - k + 1;
    ASSERT_EQ(W, (n + block - 1) / block);
    std::vector<float> full;
    mograph::for_each_grid_tile(clouds, k, 1 << 20, [&](const mograph::GridTile& t) {
        full.assign(t.distance, t.distance + size_t(t.rows) * t.cols);
    });
    ASSERT_EQ(full.size(), size_t(n) * n);
    int checked = 0;
    for (int y = 0; y < H; y += 13)
        for (int x = 0; x < W; x += 7, ++checked) {
            float m = std::numeric_limits<float>::infinity();
            for (int i = y * block; i < std::min(n, (y + 1) * block); ++i)
                for (int j = x * block; j < std::min(n, (x + 1) * block); ++j) m = std::min(m, full[size_t(i) * n + j]);
            ASSERT_EQ(served[size_t(y) * W + x], m) << "pixel " << x << ", " << y;
        }
    EXPECT_GT(checked, 500);
}

// The picture comes from the build's own grid pass: one pass per build (the old pipeline loaded
// the stored graph into a Session and ran find_transitions again for the picture: two).
TEST_F(ServerGraphs, OneGridPassPerBuild) {
    auto c = server->client();
    json h0 = body_json(c.Get("/api/health"));
    auto r = c.Post("/api/graphs", R"({"datasets": ["walker"], "params": {"ratio": 0.3}})", "application/json");
    ASSERT_TRUE(r);
    ASSERT_EQ(r->status, 202) << r->body;
    std::string id = json::parse(r->body)["id"];
    ASSERT_EQ(wait_job(c, id)["state"], "done");
    json h1 = body_json(c.Get("/api/health"));
    EXPECT_EQ(h1["graph_builds"].get<int>() - h0["graph_builds"].get<int>(), 1);
    EXPECT_EQ(h1["grid_passes"].get<int>() - h0["grid_passes"].get<int>(), 1) << h1.dump();
    std::printf("grid passes: %d before, %d after one walker build\n", h0["grid_passes"].get<int>(), h1["grid_passes"].get<int>());
    EXPECT_EQ(c.Get(("/api/graphs/" + id + "/grid.png").c_str())->status, 200);
    // Reading the picture and the graph again computes nothing.
    EXPECT_EQ(c.Get(("/api/graphs/" + id + "/graph").c_str())->status, 200);
    EXPECT_EQ(body_json(c.Get("/api/health"))["grid_passes"], h1["grid_passes"]);
}

TEST_F(ServerGraphs, MotionIsTheViewerFrameLayoutOfTheGraphClip) {
    auto c = server->client();
    auto r = c.Get(("/api/graphs/" + graph_id + "/motion").c_str());
    ASSERT_EQ(r->status, 200) << r->body;
    EXPECT_EQ(r->body.substr(0, 4), "MGVF");
    mograph::ViewerFrames v = mograph::decode_viewer_frames(r->body);
    // The walker (20 s at 30 fps, both ends = 601 frames, 26 joints) resampled to the graph's 30 fps.
    mograph::Motion w = mograph::make_walker();
    EXPECT_EQ(v.frames, w.frames());
    EXPECT_EQ(v.joints, w.joints());
    EXPECT_EQ(r->body, mograph::encode_viewer_frames(w));
    EXPECT_EQ(c.Get(("/api/graphs/" + graph_id + "/motion?clip=0").c_str())->body, r->body);
    EXPECT_EQ(c.Get(("/api/graphs/" + graph_id + "/motion?clip=1").c_str())->status, 400);
    EXPECT_EQ(c.Get(("/api/graphs/" + graph_id + "/motion?clip=x").c_str())->status, 400);
}

TEST_F(ServerGraphs, PolicyTrainsOnceAndRollsOut) {
    auto c = server->client();
    const std::string body = R"({"schedule": "300:+x,300:+z", "mode": "paper", "seed": 3, "max_steps": 30})";
    std::string path = "/api/graphs/" + graph_id + "/policies";
    auto r = c.Post(path.c_str(), body, "application/json");
    ASSERT_TRUE(r);
    ASSERT_EQ(r->status, 202) << r->body;
    std::string pid = json::parse(r->body)["id"];
    ASSERT_EQ(wait_job(c, pid)["state"], "done");
    auto p = c.Get(("/api/policies/" + pid).c_str());
    ASSERT_EQ(p->status, 200);
    json pj = json::parse(p->body);
    EXPECT_EQ(pj["id"], pid);
    EXPECT_EQ(pj["graph"], graph_id);
    EXPECT_EQ(pj["learning_curve"].size(), 600u);  // one return per episode
    EXPECT_EQ(pj["episodes"], 600);
    mograph::Policy pol = mograph::policy_from_json(pj["policy"]);
    EXPECT_EQ(pj["q_hash"], mograph::q_table_hash(pol));  // the hash is of the table served
    ASSERT_EQ(pj["greedy"].size(), 2u);                   // two directions
    EXPECT_EQ(pj["greedy"][0].size(), size_t(pol.nodes));
    // Same request (schedule spelled differently) -> same id, no second training.
    auto again = c.Post(path.c_str(), R"({"schedule": "300:x,300:+z", "seed": 3, "max_steps": 30})", "application/json");
    EXPECT_EQ(again->status, 200);
    EXPECT_EQ(json::parse(again->body)["id"], pid);
    // Training is deterministic: a different seed is a different policy (id).
    auto other = c.Post(path.c_str(), R"({"schedule": "300:+x,300:+z", "seed": 4, "max_steps": 30})", "application/json");
    EXPECT_NE(json::parse(other->body)["id"], pid);

    auto ro = c.Get(("/api/policies/" + pid + "/rollout?schedule=20:%2Bx,20:%2Bz").c_str());
    ASSERT_EQ(ro->status, 200) << ro->body;
    json rj = json::parse(ro->body);
    EXPECT_EQ(rj["edges"].size(), 40u);
    EXPECT_EQ(rj["segments"].size(), 2u);
    auto frames = c.Get(("/api/policies/" + pid + "/rollout?schedule=20:%2Bx&format=frames").c_str());
    ASSERT_EQ(frames->status, 200);
    EXPECT_GT(mograph::decode_viewer_frames(frames->body).frames, 20);
    // Bad rollouts.
    EXPECT_EQ(c.Get(("/api/policies/" + pid + "/rollout").c_str())->status, 400);
    EXPECT_EQ(c.Get(("/api/policies/" + pid + "/rollout?schedule=20:%2Bq").c_str())->status, 400);
    EXPECT_EQ(c.Get(("/api/policies/" + pid + "/rollout?schedule=20:-x").c_str())->status, 400);  // not trained on -x
}

// The old parameter names still work for one release: the same normalized request (so the same
// content id), with a deprecation line in the reply; the new names give none.
TEST_F(ServerGraphs, OldParameterNamesGetTheSameIdAndADeprecationLine) {
    auto c = server->client();
    for (const char* key : {"window", "window_seconds"}) {
        json body = {{"datasets", {"walker"}}, {"params", {{key, 1.0 / 3.0}, {"blend", 0.0}}}};
        auto r = c.Post("/api/graphs", body.dump(), "application/json");
        ASSERT_EQ(r->status, 200) << r->body;  // stored already: the fixture's graph
        json j = json::parse(r->body);
        EXPECT_EQ(j["id"], graph_id) << key;
        json want = std::string(key) == "window" ? json({"'window' is now 'window_seconds'", "'blend' is now 'blend_seconds'"})
                                                 : json({"'blend' is now 'blend_seconds'"});
        EXPECT_EQ(j["deprecated"], want) << key;
    }
    EXPECT_FALSE(json::parse(c.Post("/api/graphs", R"({"datasets": ["walker"], "params": {"window_seconds": 0.3333333333333333}})",
                                    "application/json")->body).contains("deprecated"));
    EXPECT_EQ(c.Post("/api/graphs", R"({"datasets": ["walker"], "params": {"window": 0.3, "window_seconds": 0.3}})", "application/json")->status, 400);

    // The training spec: flat with mu, or the old nested params with learning_rate.
    const std::string path = "/api/graphs/" + graph_id + "/policies";
    auto flat = c.Post(path.c_str(), R"({"schedule": "100:+x", "seed": 5, "max_steps": 20, "mu": 0.2})", "application/json");
    ASSERT_TRUE(flat->status == 200 || flat->status == 202) << flat->body;
    json f = json::parse(flat->body);
    EXPECT_FALSE(f.contains("deprecated"));
    auto nested = c.Post(path.c_str(), R"({"schedule": "100:+x", "seed": 5, "params": {"max_steps": 20, "learning_rate": 0.2}})", "application/json");
    ASSERT_TRUE(nested->status == 200 || nested->status == 202) << nested->body;
    json n = json::parse(nested->body);
    EXPECT_EQ(n["id"], f["id"]);
    ASSERT_EQ(n["deprecated"].size(), 2u) << n.dump();
    EXPECT_NE(n["deprecated"][0].get<std::string>().find("'params' is gone"), std::string::npos);
    EXPECT_EQ(n["deprecated"][1], "'learning_rate' is now 'mu'");
    ASSERT_EQ(wait_job(c, f["id"])["state"], "done");
    json stored = body_json(c.Get(("/api/policies/" + f["id"].get<std::string>()).c_str()));
    EXPECT_EQ(stored["request"]["mu"], 0.2);
    EXPECT_EQ(stored["request"]["max_steps"], 20);
    EXPECT_FALSE(stored["request"].contains("params"));
}

TEST_F(ServerGraphs, BadPolicyRequestsAre400) {
    auto c = server->client();
    std::string path = "/api/graphs/" + graph_id + "/policies";
    for (const char* body : {"{", R"({"schedule": 5})", R"({"schedule": "10:+q"})", R"({"mode": "sideways"})",
                             R"({"params": {"gamma": 1.5}})", R"({"params": {"gamma": "x"}})", R"({"seed": -1})",
                             R"({"params": {"episodes": 0.5}})", R"({"episodes": 0.5})", R"({"unknown": 1})",
                             R"({"mu": 0.1, "learning_rate": 0.1})", R"({"start": "now"})"}) {
        auto r = c.Post(path.c_str(), body, "application/json");
        ASSERT_TRUE(r);
        EXPECT_EQ(r->status, 400) << body << " -> " << r->body;
        EXPECT_TRUE(json::parse(r->body, nullptr, false).contains("error")) << body;
    }
}

TEST_F(ServerGraphs, UploadedBvhBuildsItsOwnGraph) {
    auto c = server->client();
    mograph::WalkerOptions wo;
    wo.seconds = 8;
    wo.seed = 5;
    auto up = c.Post("/api/motions?name=w.bvh", mograph::write_bvh(mograph::make_walker(wo)), "application/octet-stream");
    ASSERT_EQ(up->status, 201) << up->body;
    std::string ds = json::parse(up->body)["id"];
    auto r = c.Post("/api/graphs", json({{"datasets", {ds}}}).dump(), "application/json");
    ASSERT_EQ(r->status, 202) << r->body;
    std::string id = json::parse(r->body)["id"];
    EXPECT_NE(id, graph_id);
    json st = wait_job(c, id);
    ASSERT_EQ(st["state"], "done") << st.dump();
    EXPECT_EQ(body_json(c.Get(("/api/graphs/" + id).c_str()))["datasets"], json({ds}));
}

TEST_F(ServerGraphs, RelativeModePolicySteersTowardAnyDirection) {
    auto c = server->client();
    std::string path = "/api/graphs/" + graph_id + "/policies";
    auto r = c.Post(path.c_str(), R"({"schedule": "400:+x", "mode": "relative", "seed": 2, "bins": 8, "max_steps": 30})", "application/json");
    ASSERT_TRUE(r);
    ASSERT_TRUE(r->status == 202 || r->status == 200) << r->body;
    std::string pid = json::parse(r->body)["id"];
    ASSERT_EQ(wait_job(c, pid)["state"], "done");
    json pj = body_json(c.Get(("/api/policies/" + pid).c_str()));
    EXPECT_EQ(pj["mode"], "relative");
    EXPECT_EQ(pj["greedy"].size(), 8u);  // one row per bin
    EXPECT_EQ(pj["request"]["bins"], 8);
    // One relative policy serves directions it was never trained on.
    auto ro = c.Get(("/api/policies/" + pid + "/rollout?schedule=15:-z,15:45deg&seed=9").c_str());
    ASSERT_EQ(ro->status, 200) << ro->body;
    json rj = json::parse(ro->body);
    EXPECT_EQ(rj["edges"].size(), 30u);
    // Rollouts are deterministic: the same query gives the same bytes.
    EXPECT_EQ(c.Get(("/api/policies/" + pid + "/rollout?schedule=15:-z,15:45deg&seed=9").c_str())->body, ro->body);
}
