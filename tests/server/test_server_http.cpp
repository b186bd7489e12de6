// mograph-server over real HTTP, infrastructure: health, static files (MIME, cache headers,
// COOP/COEP), path traversal, JSON errors (400/404/413/422), uploads, datasets.
#include "server_test_support.hpp"

#include "mograph/bvh.hpp"
#include "mograph/synthetic.hpp"

using nlohmann::json;
using namespace mograph::test;
namespace fs = std::filesystem;

namespace {

// A web root with known files, and a secret file NEXT TO it that must never be served.
struct ServerHttp : ::testing::Test {
    TempDir tmp;
    std::unique_ptr<LocalServer> server;
    std::string web() const { return (tmp.path / "web").string(); }
    void SetUp() override {
        write_text(tmp.path / "web/index.html", "<!doctype html><title>mograph</title>");
        write_text(tmp.path / "web/main.js", "export const x = 1;\n");
        write_text(tmp.path / "web/wasm/mograph.mjs", "export default 1;\n");
        write_text(tmp.path / "web/wasm/mograph.wasm", std::string("\0asm\1\0\0\0", 8));
        write_text(tmp.path / "web/vendor/three/three.module.js", "export {};\n");
        write_text(tmp.path / "web/sub/index.html", "<p>sub</p>");
        write_text(tmp.path / "web/.hidden", "hidden");
        write_text(tmp.path / "secret.txt", "TOP-SECRET-OUTSIDE-WEB-ROOT");
        write_text(tmp.path / "websecret/x.txt", "TOP-SECRET-SIBLING");
        mograph::server::ServerOptions o;
        o.web_dir = web();
        o.store_dir = (tmp.path / "store").string();
        o.max_upload = 1 << 20;
        o.max_json = 64 << 10;
        server = std::make_unique<LocalServer>(o);
    }
};

bool is_json_error(const std::string& body) {
    json j = json::parse(body, nullptr, false);
    return j.is_object() && j.contains("error") && j["error"].is_string() && !j["error"].get<std::string>().empty();
}

}  // namespace

TEST_F(ServerHttp, HealthIsJsonWithIsolationHeaders) {
    auto c = server->client();
    auto r = c.Get("/api/health");
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 200);
    EXPECT_EQ(r->get_header_value("Content-Type"), "application/json; charset=utf-8");
    EXPECT_EQ(r->get_header_value("Cross-Origin-Opener-Policy"), "same-origin");
    EXPECT_EQ(r->get_header_value("Cross-Origin-Embedder-Policy"), "require-corp");
    json j = json::parse(r->body);
    EXPECT_EQ(j["status"], "ok");
    EXPECT_EQ(j["builds_started"], 0);
    EXPECT_EQ(j["workers"], 2);
}

TEST_F(ServerHttp, StaticFilesMimeTypesAndCacheHeaders) {
    auto c = server->client();
    c.set_decompress(false);
    // Browsers ask for br; JavaScript must come back as is (not recompressed on every request).
    httplib::Headers br = {{"Accept-Encoding", "gzip, deflate, br"}};
    auto idx = server->client().Get("/", br);  // HTML may be compressed: this client decodes it
    ASSERT_TRUE(idx);
    EXPECT_EQ(idx->status, 200);
    EXPECT_EQ(idx->body, "<!doctype html><title>mograph</title>");
    EXPECT_EQ(idx->get_header_value("Content-Type"), "text/html; charset=utf-8");
    EXPECT_EQ(idx->get_header_value("Cache-Control"), "no-cache");
    EXPECT_EQ(idx->get_header_value("Cross-Origin-Embedder-Policy"), "require-corp");
    EXPECT_EQ(c.Get("/index.html")->body, idx->body);
    EXPECT_EQ(c.Get("/sub/")->body, "<p>sub</p>");
    EXPECT_EQ(c.Get("/sub")->body, "<p>sub</p>");

    auto js = c.Get("/main.js", br);
    ASSERT_TRUE(js);
    EXPECT_EQ(js->status, 200);
    EXPECT_EQ(js->get_header_value("Content-Type"), "application/javascript; charset=utf-8");
    EXPECT_EQ(js->get_header_value("Content-Encoding"), "");
    EXPECT_EQ(js->body, "export const x = 1;\n");
    EXPECT_EQ(c.Get("/wasm/mograph.mjs")->get_header_value("Content-Type"), "application/javascript; charset=utf-8");
    auto wasm = c.Get("/wasm/mograph.wasm");
    EXPECT_EQ(wasm->get_header_value("Content-Type"), "application/wasm");
    EXPECT_EQ(wasm->body.size(), 8u);
    EXPECT_EQ(c.Get("/vendor/three/three.module.js")->get_header_value("Cache-Control"), "public, max-age=3600");

    // Revalidation: the ETag comes back as 304 with no body.
    std::string etag = js->get_header_value("ETag");
    ASSERT_FALSE(etag.empty());
    auto again = c.Get("/main.js", {{"If-None-Match", etag}});
    EXPECT_EQ(again->status, 304);
    EXPECT_TRUE(again->body.empty());
    // HEAD gives the headers without the body.
    auto head = c.Head("/main.js");
    EXPECT_EQ(head->status, 200);
    EXPECT_TRUE(head->body.empty());
}

TEST_F(ServerHttp, MissingFilesAndDotFilesAre404Json) {
    auto c = server->client();
    for (const char* p : {"/nope.js", "/.hidden", "/sub/nothing", "/api/nope", "/api", "/api/graphs/zz"}) {
        auto r = c.Get(p);
        ASSERT_TRUE(r) << p;
        EXPECT_EQ(r->status, 404) << p;
        EXPECT_TRUE(is_json_error(r->body)) << p << ": " << r->body;
    }
    auto r = c.Post("/nowhere", "x", "text/plain");
    EXPECT_EQ(r->status, 404);
    EXPECT_TRUE(is_json_error(r->body));
}

TEST_F(ServerHttp, PathTraversalNeverLeavesTheWebRoot) {
    std::string abs_secret = (tmp.path / "secret.txt").string();
    std::vector<std::string> attacks = {
        "/../secret.txt", "/../../../../etc/passwd", "/sub/../../secret.txt", "/./../secret.txt",
        "/%2e%2e/secret.txt", "/%2E%2E/secret.txt", "/.%2e/secret.txt", "/%2e./secret.txt",
        "/%2e%2e%2fsecret.txt", "/..%2fsecret.txt", "/..%2Fsecret.txt", "/sub/%2e%2e/%2e%2e/secret.txt",
        "/%252e%252e/secret.txt", "/..%5csecret.txt", "/..\\secret.txt", "/%5c..%5csecret.txt",
        "//etc/passwd", "/etc/passwd", "/%2fetc%2fpasswd", "/" + abs_secret, "//" + abs_secret,
        "/%2f" + abs_secret.substr(1), "/../websecret/x.txt", "/%2e%2e/websecret/x.txt",
        "/secret.txt%00.html", "/..;/secret.txt", "/%c0%ae%c0%ae/secret.txt", "/..%00/secret.txt",
    };
    for (const auto& a : attacks) {
        RawResponse r = raw_request(server->port, "GET", a);
        EXPECT_TRUE(r.status == 400 || r.status == 404) << a << " -> " << r.status;
        EXPECT_EQ(r.body.find("TOP-SECRET"), std::string::npos) << a;
        EXPECT_EQ(r.body.find("root:"), std::string::npos) << a;
        if (r.status == 404) EXPECT_TRUE(is_json_error(r.body)) << a << ": " << r.body;
    }
    // The same paths through a client library (which may normalise or encode them).
    auto c = server->client();
    for (const auto& a : attacks) {
        auto r = c.Get(a.c_str());
        if (!r) continue;
        EXPECT_NE(r->status, 200) << a;
        EXPECT_EQ(r->body.find("TOP-SECRET"), std::string::npos) << a;
    }
    // A sanity check that the raw path works for a legal file.
    EXPECT_EQ(raw_request(server->port, "GET", "/main.js").status, 200);
    EXPECT_EQ(raw_request(server->port, "GET", "/%6dain.js").status, 200);  // %6d = 'm'
}

TEST_F(ServerHttp, MalformedJsonAndBadParamsAre400) {
    auto c = server->client();
    struct Case { std::string body; int status; };
    std::vector<Case> cases = {
        {"{", 400}, {"not json", 400}, {"[1,2]", 400}, {"\"walker\"", 400}, {"{}", 400},
        {R"({"datasets": "walker"})", 400}, {R"({"datasets": []})", 400}, {R"({"datasets": [1]})", 400},
        {R"({"datasets": ["walker"], "oops": 1})", 400},
        {R"({"datasets": ["walker"], "params": {"ratio": 2}})", 400},
        {R"({"datasets": ["walker"], "params": {"ratio": "high"}})", 400},
        {R"({"datasets": ["walker"], "params": {"rattio": 0.2}})", 400},
        {R"({"datasets": ["walker"], "params": {"fps": -1}})", 400},
        {R"({"datasets": ["walker"], "params": [1]})", 400},
        {R"({"datasets": ["no-such-dataset"]})", 404},
        {R"({"datasets": ["upload:0123456789abcdef"]})", 404},
    };
    for (const auto& k : cases) {
        auto r = c.Post("/api/graphs", k.body, "application/json");
        ASSERT_TRUE(r) << k.body;
        EXPECT_EQ(r->status, k.status) << k.body << " -> " << r->body;
        EXPECT_TRUE(is_json_error(r->body)) << k.body << ": " << r->body;
    }
    auto r = c.Post("/api/graphs", "{\"datasets\":[\"walker\"]" + std::string(100, ' '), "application/json");
    EXPECT_EQ(r->status, 400);
    EXPECT_NE(json::parse(r->body)["error"].get<std::string>().find("malformed JSON"), std::string::npos);
}

TEST_F(ServerHttp, UnknownIdsAre404) {
    auto c = server->client();
    for (const char* p : {"/api/graphs/0123456789abcdef", "/api/graphs/0123456789abcdef/grid.png",
                          "/api/graphs/0123456789abcdef/motion", "/api/policies/0123456789abcdef",
                          "/api/policies/0123456789abcdef/rollout?schedule=10:%2Bx", "/api/jobs/0123456789abcdef",
                          "/api/graphs/0123456789ABCDEF", "/api/graphs/0123"}) {
        auto r = c.Get(p);
        ASSERT_TRUE(r) << p;
        EXPECT_EQ(r->status, 404) << p;
        EXPECT_TRUE(is_json_error(r->body)) << p;
    }
    auto r = c.Post("/api/graphs/0123456789abcdef/policies", "{}", "application/json");
    EXPECT_EQ(r->status, 404);
    EXPECT_TRUE(is_json_error(r->body));
}

TEST_F(ServerHttp, OversizedBodiesAre413) {
    auto c = server->client();
    std::string big(2 << 20, 'x');  // the server takes 1 MiB uploads
    auto r = c.Post("/api/motions?name=big.bvh", big, "application/octet-stream");
    ASSERT_TRUE(r) << httplib::to_string(r.error());
    EXPECT_EQ(r->status, 413);
    EXPECT_TRUE(is_json_error(r->body)) << r->body;
    // JSON bodies have a smaller limit (64 KiB here).
    std::string padded = R"({"datasets": ["walker"], "params": {}})" + std::string(100 << 10, ' ');
    r = c.Post("/api/graphs", padded, "application/json");
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 413);
    EXPECT_TRUE(is_json_error(r->body));
    // The server is still fine afterwards.
    EXPECT_EQ(c.Get("/api/health")->status, 200);
}

TEST_F(ServerHttp, UploadsAreParsedStoredAndListed) {
    auto c = server->client();
    mograph::WalkerOptions wo;
    wo.seconds = 2;
    std::string bvh = mograph::write_bvh(mograph::make_walker(wo));
    auto r = c.Post("/api/motions?name=walk.bvh", bvh, "application/octet-stream");
    ASSERT_TRUE(r);
    ASSERT_EQ(r->status, 201) << r->body;
    json j = json::parse(r->body);
    std::string id = j["id"];
    EXPECT_EQ(id.rfind("upload:", 0), 0u);
    EXPECT_EQ(j["format"], "bvh");
    ASSERT_EQ(j["motions"].size(), 1u);
    EXPECT_EQ(j["motions"][0]["frames"], 61);  // 2 s at 30 fps, both ends
    // Same bytes again: same id, nothing new stored.
    auto again = c.Post("/api/motions?name=walk.bvh", bvh, "application/octet-stream");
    EXPECT_EQ(again->status, 200);
    EXPECT_EQ(json::parse(again->body)["id"], id);
    // Listed.
    json ds = json::parse(c.Get("/api/datasets")->body)["datasets"];
    bool listed = false;
    for (const auto& d : ds) listed = listed || d["id"] == id;
    EXPECT_TRUE(listed);
    EXPECT_EQ(ds[0]["id"], "walker");
}

TEST_F(ServerHttp, BadUploadsAre422WithTheParseError) {
    auto c = server->client();
    auto r = c.Post("/api/motions?name=broken.bvh", "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 zero 0\n", "application/octet-stream");
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 422);
    ASSERT_TRUE(is_json_error(r->body));
    std::string err = json::parse(r->body)["error"];
    EXPECT_EQ(err.rfind("broken.bvh:", 0), 0u) << err;  // names the file (and the line)

    r = c.Post("/api/motions?name=notes.txt", "just text", "application/octet-stream");  // text/plain: 415 (test_server_access)
    EXPECT_EQ(r->status, 422);
    EXPECT_TRUE(is_json_error(r->body));
    r = c.Post("/api/motions?name=x.c3d", std::string(100, '\0'), "application/octet-stream");
    EXPECT_EQ(r->status, 422);
    EXPECT_TRUE(is_json_error(r->body));
    r = c.Post("/api/motions", "HIERARCHY", "application/octet-stream");  // no name
    EXPECT_EQ(r->status, 400);
    EXPECT_TRUE(is_json_error(r->body));
    r = c.Post("/api/motions?name=e.bvh", "", "application/octet-stream");
    EXPECT_EQ(r->status, 422);
    r = c.Post("/api/motions?name=t.amc", ":FULLY-SPECIFIED\n1\nroot 0 0 0 0 0 0\n", "application/octet-stream");
    EXPECT_EQ(r->status, 400);  // an AMC needs ?skeleton=<uploaded ASF>
    EXPECT_TRUE(is_json_error(r->body));
    // Nothing was stored.
    EXPECT_EQ(json::parse(c.Get("/api/datasets")->body)["datasets"].size(), 1u);
}

TEST(ServerDatasets, DataFolderIsGroupedAsfWithItsAmcs) {
    TempDir tmp;
    write_text(tmp.path / "data/a/walk.bvh", "x");
    write_text(tmp.path / "data/a/run.C3D", "x");
    write_text(tmp.path / "data/s/07.asf", "x");
    write_text(tmp.path / "data/s/07_01.amc", "x");
    write_text(tmp.path / "data/s/07_02.amc", "x");
    write_text(tmp.path / "data/s/08.asf", "x");
    write_text(tmp.path / "data/s/08_01.amc", "x");
    write_text(tmp.path / "data/readme.txt", "x");
    mograph::server::ServerOptions o;
    o.data_dir = (tmp.path / "data").string();
    o.store_dir = (tmp.path / "store").string();
    LocalServer s(o);
    auto c = s.client();
    json ds = json::parse(c.Get("/api/datasets")->body)["datasets"];
    std::map<std::string, json> by_id;
    for (const auto& d : ds) by_id[d["id"]] = d;
    ASSERT_EQ(ds.size(), 5u) << ds.dump(1);  // walker, walk.bvh, run.C3D, 07.asf group, 08.asf group
    EXPECT_TRUE(by_id.count("walker"));
    EXPECT_EQ(by_id["data:a/walk.bvh"]["format"], "bvh");
    EXPECT_EQ(by_id["data:a/run.C3D"]["format"], "c3d");
    json g7 = by_id["data:s/07.asf"];
    EXPECT_EQ(g7["format"], "asf/amc");
    EXPECT_EQ(g7["files"], json({"s/07.asf", "s/07_01.amc", "s/07_02.amc"}));
    ASSERT_EQ(g7["motions"].size(), 2u);
    EXPECT_EQ(g7["motions"][0]["id"], "data:s/07_01.amc");
    EXPECT_EQ(by_id["data:s/08.asf"]["files"], json({"s/08.asf", "s/08_01.amc"}));
    // The bytes of data files are not valid motions: a graph over one is refused with 422
    // (or queued and failed, naming the file).
}

TEST(ServerDatasets, RealMocapFolderListsEveryFile) {
    MOGRAPH_REQUIRE_MOCAP("cmu/asf_amc/16.asf");
    TempDir tmp;
    mograph::server::ServerOptions o;
    o.data_dir = data_dir();
    o.store_dir = (tmp.path / "store").string();
    LocalServer s(o);
    auto c = s.client();
    json ds = json::parse(c.Get("/api/datasets")->body)["datasets"];
    int bvh = 0, c3d = 0, groups = 0;
    size_t amcs = 0;
    for (const auto& d : ds) {
        if (d["format"] == "bvh") ++bvh;
        if (d["format"] == "c3d") ++c3d;
        if (d["format"] == "asf/amc") { ++groups; amcs += d["motions"].size(); }
    }
    // Count the folder independently.
    int want_bvh = 0, want_c3d = 0, want_amc = 0;
    for (auto& e : fs::recursive_directory_iterator(data_dir())) {
        auto ext = e.path().extension().string();
        want_bvh += ext == ".bvh";
        want_c3d += ext == ".c3d";
        want_amc += ext == ".amc";
    }
    EXPECT_EQ(bvh, want_bvh);
    EXPECT_EQ(c3d, want_c3d);
    EXPECT_EQ(groups, 1);
    EXPECT_EQ(int(amcs), want_amc);
}

TEST(ServerDatasets, AGraphOverABrokenDataFileFailsItsJobAndAnswers422) {
    TempDir tmp;
    write_text(tmp.path / "data/bad.bvh", "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n  CHANNELS 3 Xposition\n");
    mograph::server::ServerOptions o;
    o.data_dir = (tmp.path / "data").string();
    o.store_dir = (tmp.path / "store").string();
    LocalServer s(o);
    auto c = s.client();
    auto r = c.Post("/api/graphs", R"({"datasets": ["data:bad.bvh"]})", "application/json");
    ASSERT_EQ(r->status, 202) << r->body;
    std::string id = json::parse(r->body)["id"];
    json st = wait_job(c, id);
    EXPECT_EQ(st["state"], "failed");
    std::string err = st.value("error", "");
    EXPECT_EQ(err.rfind("bad.bvh:", 0), 0u) << err;  // the loader's message: file and line
    auto g = c.Get(("/api/graphs/" + id).c_str());
    EXPECT_EQ(g->status, 422);
    EXPECT_EQ(json::parse(g->body)["error"].get<std::string>().find("bad.bvh:") != std::string::npos, true);
    EXPECT_EQ(body_json(c.Get("/api/health"))["jobs"]["failed"], 1);
}
