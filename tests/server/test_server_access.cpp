// Who may write (server/access.hpp), over real HTTP: the write token (401 / 403, GET stays open),
// --read-only (403 for every POST, the store served as it is), the Content-Type of writes (415)
// and their Origin and Host (403; --allow-origin and CORS preflights). Every refusal is checked
// with its exact status and JSON error. The token never appears in the server's output.
#include "server_test_support.hpp"

#include "access.hpp"
#include "mograph/bvh.hpp"
#include "mograph/synthetic.hpp"

using nlohmann::json;
using namespace mograph::test;
namespace fs = std::filesystem;

namespace {

const std::string kToken = "s3cret-Token-for-class-4b";

std::string error_of(const httplib::Result& r) {
    json j = body_json(r);
    return j.is_object() && j.contains("error") && j["error"].is_string() ? j["error"].get<std::string>() : "<no JSON error: " + (r ? r->body : std::string("no reply")) + ">";
}

std::string small_bvh(double seconds = 1) {
    mograph::WalkerOptions wo;
    wo.seconds = seconds;
    return mograph::write_bvh(mograph::make_walker(wo));
}

struct TokenServer : ::testing::Test {
    TempDir tmp;
    std::unique_ptr<LocalServer> server;
    void SetUp() override {
        mograph::server::ServerOptions o;
        o.store_dir = (tmp.path / "store").string();
        o.write_token = kToken;
        server = std::make_unique<LocalServer>(o);
    }
    httplib::Headers bearer(const std::string& t = kToken) const { return {{"Authorization", "Bearer " + t}}; }
};

}  // namespace

TEST(ServerAccess, ConstantTimeEqualIsPlainEquality) {
    using mograph::server::constant_time_equal;
    EXPECT_TRUE(constant_time_equal("", ""));
    EXPECT_TRUE(constant_time_equal(kToken, kToken));
    EXPECT_FALSE(constant_time_equal(kToken, kToken.substr(0, kToken.size() - 1)));  // a prefix
    EXPECT_FALSE(constant_time_equal(kToken, kToken + "x"));                         // longer
    EXPECT_FALSE(constant_time_equal("", "a"));
    std::string last = kToken;
    last.back() ^= 1;
    EXPECT_FALSE(constant_time_equal(kToken, last));  // differs in the last byte only
    std::string zero(4, '\0');
    EXPECT_FALSE(constant_time_equal(zero, std::string(3, '\0')));  // length alone differs
}

TEST_F(TokenServer, PostsWithoutTheTokenAre401WithABearerChallenge) {
    auto c = server->client();
    const std::string want = "this server needs its write token to POST: send the header 'Authorization: Bearer <token>'";
    struct Case { const char* path; std::string body; const char* type; };
    for (const Case& k : {Case{"/api/graphs", R"({"datasets": ["walker"]})", "application/json"},
                          Case{"/api/motions?name=w.bvh", small_bvh(), "application/octet-stream"},
                          Case{"/api/graphs/0123456789abcdef/policies", "{}", "application/json"}}) {
        auto r = c.Post(k.path, k.body, k.type);
        ASSERT_TRUE(r) << k.path;
        EXPECT_EQ(r->status, 401) << k.path;
        EXPECT_EQ(r->get_header_value("WWW-Authenticate"), "Bearer realm=\"mograph\"") << k.path;
        EXPECT_EQ(error_of(r), want) << k.path;
        // Another scheme, or "Bearer" with nothing after it, is no token either.
        for (const char* auth : {"Basic dXNlcjpwYXNz", "Bearer", "Bearer ", kToken.c_str()}) {
            auto r2 = c.Post(k.path, {{"Authorization", auth}}, k.body, k.type);
            EXPECT_EQ(r2->status, 401) << k.path << " with " << auth;
            EXPECT_EQ(error_of(r2), want);
        }
    }
    // Nothing was built or stored.
    json h = body_json(c.Get("/api/health"));
    EXPECT_EQ(h["builds_started"], 0);
    EXPECT_EQ(h["store"]["artifacts"], 0);
}

TEST_F(TokenServer, AWrongTokenIs403AndTheRightOneWrites) {
    auto c = server->client();
    std::string near = kToken;
    near.back() = 'c';
    for (const std::string& wrong : {near, kToken.substr(1), kToken + "x", std::string("x")}) {
        auto r = c.Post("/api/graphs", bearer(wrong), R"({"datasets": ["walker"]})", "application/json");
        ASSERT_TRUE(r);
        EXPECT_EQ(r->status, 403) << wrong;
        EXPECT_EQ(error_of(r), "the write token is wrong");
        EXPECT_EQ(r->body.find(wrong), std::string::npos) << "the reply must not echo the token";
    }
    // The scheme's case does not matter (RFC 7235); the token's does.
    std::string upper = kToken;
    for (char& ch : upper) ch = char(std::toupper(static_cast<unsigned char>(ch)));
    EXPECT_EQ(c.Post("/api/graphs", bearer(upper), R"({"datasets": ["walker"]})", "application/json")->status, 403);

    auto up = c.Post("/api/motions?name=w.bvh", {{"Authorization", "bearer " + kToken}}, small_bvh(), "application/octet-stream");
    ASSERT_EQ(up->status, 201) << up->body;
    auto g = c.Post("/api/graphs", bearer(), R"({"datasets": ["walker"]})", "application/json");
    ASSERT_EQ(g->status, 202) << g->body;
    std::string id = json::parse(g->body)["id"];
    EXPECT_EQ(wait_job(c, id)["state"], "done");
    auto p = c.Post(("/api/graphs/" + id + "/policies").c_str(), bearer(), R"({"schedule": "200:+x", "max_steps": 20})", "application/json");
    ASSERT_EQ(p->status, 202) << p->body;
    EXPECT_EQ(wait_job(c, json::parse(p->body)["id"])["state"], "done");
}

TEST_F(TokenServer, ReadsStayOpenAndHealthSaysWritesNeedTheToken) {
    auto c = server->client();
    auto g = c.Post("/api/graphs", bearer(), R"({"datasets": ["walker"]})", "application/json");
    std::string id = json::parse(g->body)["id"];
    ASSERT_EQ(wait_job(c, id)["state"], "done");
    for (const std::string& path : std::vector<std::string>{"/api/health", "/api/datasets", "/api/graphs/" + id, "/api/graphs/" + id + "/graph",
                                    "/api/graphs/" + id + "/grid.png", "/api/jobs/" + id}) {
        auto r = c.Get(path.c_str());
        ASSERT_TRUE(r) << path;
        EXPECT_EQ(r->status, 200) << path;
    }
    EXPECT_EQ(body_json(c.Get("/api/health"))["writes"], "token");
}

TEST(ServerAccess, TheDefaultServerSaysNothingAboutWritesInItsHealth) {
    TempDir tmp;
    mograph::server::ServerOptions o;
    o.store_dir = (tmp.path / "store").string();
    LocalServer s(o);
    json h = body_json(s.client().Get("/api/health"));
    EXPECT_EQ(h["status"], "ok");
    EXPECT_FALSE(h.contains("writes")) << "absent = anyone may write (the reply of the golden script)";
    EXPECT_FALSE(h.contains("limits"));
    EXPECT_FALSE(h["store"].contains("max_bytes"));
}

TEST(ServerAccess, ReadOnlyServesTheStoreAndRefusesEveryPost) {
    TempDir tmp;
    const std::string store = (tmp.path / "store").string();
    std::string graph, policy, upload;
    {
        mograph::server::ServerOptions o;
        o.store_dir = store;
        LocalServer writer(o);
        auto c = writer.client();
        upload = json::parse(c.Post("/api/motions?name=w.bvh", small_bvh(), "application/octet-stream")->body)["id"];
        graph = json::parse(c.Post("/api/graphs", R"({"datasets": ["walker"]})", "application/json")->body)["id"];
        ASSERT_EQ(wait_job(c, graph)["state"], "done");
        policy = json::parse(c.Post(("/api/graphs/" + graph + "/policies").c_str(), R"({"schedule": "200:+x"})", "application/json")->body)["id"];
        ASSERT_EQ(wait_job(c, policy)["state"], "done");
    }
    // What a writer killed mid-write leaves: the read-only server neither shows nor deletes it.
    write_text(fs::path(store) / "graphs" / "fedcba9876543210.graph", "half a graph");
    write_text(fs::path(store) / "policies" / (policy + ".json.tmp.777"), "{\"half");
    auto files_before = std::distance(fs::recursive_directory_iterator(store), fs::recursive_directory_iterator());

    mograph::server::ServerOptions o;
    o.store_dir = store;
    o.read_only = true;
    o.write_token = kToken;  // read-only wins even with the right token
    LocalServer ro(o);
    auto c = ro.client();
    const std::string want = "this server is read-only (--read-only): it serves the graphs and policies in its store; "
                             "uploads, builds and training are off";
    httplib::Headers auth = {{"Authorization", "Bearer " + kToken}};
    struct Case { std::string path, body, type; };
    for (const Case& k : {Case{"/api/graphs", R"({"datasets": ["walker"]})", "application/json"},
                          Case{"/api/graphs", R"({"datasets": ["walker"], "params": {"ratio": 0.3}})", "application/json"},
                          Case{"/api/motions?name=w2.bvh", small_bvh(2), "application/octet-stream"},
                          Case{"/api/graphs/" + graph + "/policies", R"({"schedule": "300:+z"})", "application/json"}}) {
        for (bool with_token : {false, true}) {
            auto r = with_token ? c.Post(k.path.c_str(), auth, k.body, k.type.c_str()) : c.Post(k.path.c_str(), k.body, k.type.c_str());
            ASSERT_TRUE(r) << k.path;
            EXPECT_EQ(r->status, 403) << k.path;
            EXPECT_EQ(error_of(r), want) << k.path;
        }
    }
    // Everything stored is served.
    EXPECT_EQ(c.Get(("/api/graphs/" + graph).c_str())->status, 200);
    EXPECT_EQ(c.Get(("/api/graphs/" + graph + "/graph").c_str())->status, 200);
    EXPECT_EQ(c.Get(("/api/policies/" + policy).c_str())->status, 200);
    EXPECT_EQ(c.Get(("/api/policies/" + policy + "/rollout?schedule=20:%2Bx").c_str())->status, 200);
    EXPECT_EQ(c.Get("/api/graphs/fedcba9876543210")->status, 404);
    json ds = body_json(c.Get("/api/datasets"))["datasets"];
    bool listed = false;
    for (const auto& d : ds) listed = listed || d["id"] == upload;
    EXPECT_TRUE(listed);
    json h = body_json(c.Get("/api/health"));
    EXPECT_EQ(h["writes"], "read-only");
    EXPECT_EQ(h["builds_started"], 0);
    EXPECT_EQ(h["store"]["stray_files_removed"], 0);
    // Not a file changed.
    EXPECT_EQ(std::distance(fs::recursive_directory_iterator(store), fs::recursive_directory_iterator()), files_before);
    EXPECT_TRUE(fs::exists(fs::path(store) / "policies" / (policy + ".json.tmp.777")));
}

TEST(ServerAccess, WritesNeedAJsonOrOctetStreamContentType) {
    TempDir tmp;
    mograph::server::ServerOptions o;
    o.store_dir = (tmp.path / "store").string();
    LocalServer s(o);
    auto c = s.client();
    const std::string body = R"({"datasets": ["walker"]})";
    // What a page on another site may send without a preflight: text/plain, a form, multipart.
    for (const char* type : {"text/plain", "text/plain;charset=UTF-8", "application/x-www-form-urlencoded",
                             "multipart/form-data; boundary=xyz", "application/octet-stream", "application/jsonp"}) {
        auto r = c.Post("/api/graphs", body, type);
        ASSERT_TRUE(r) << type;
        EXPECT_EQ(r->status, 415) << type;
        EXPECT_EQ(error_of(r), std::string("POST /api/graphs needs Content-Type: application/json (got '") + type + "')");
    }
    auto r = c.Post("/api/graphs/0123456789abcdef/policies", "{}", "text/plain");
    EXPECT_EQ(r->status, 415);
    EXPECT_EQ(error_of(r), "POST /api/graphs/0123456789abcdef/policies needs Content-Type: application/json (got 'text/plain')");
    for (const char* type : {"text/plain", "application/json", "multipart/form-data; boundary=xyz"}) {
        auto u = c.Post("/api/motions?name=w.bvh", small_bvh(), type);
        EXPECT_EQ(u->status, 415) << type;
        EXPECT_EQ(error_of(u), std::string("POST /api/motions needs Content-Type: application/octet-stream, the file's bytes (got '") + type + "')");
    }
    // No Content-Type at all (raw request: client libraries add one).
    RawResponse none = parse_raw(raw_exchange(s.port, "POST /api/graphs HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n"
                                                      "Content-Length: " + std::to_string(body.size()) + "\r\n\r\n" + body));
    EXPECT_EQ(none.status, 415);
    EXPECT_EQ(json::parse(none.body)["error"], "POST /api/graphs needs Content-Type: application/json (none given)");
    EXPECT_EQ(body_json(c.Get("/api/health"))["builds_started"], 0);
    EXPECT_EQ(body_json(c.Get("/api/health"))["store"]["artifacts"], 0);
    // Parameters and case do not matter.
    EXPECT_EQ(c.Post("/api/graphs", body, "Application/JSON; charset=utf-8")->status, 202);
    EXPECT_EQ(c.Post("/api/motions?name=w.bvh", small_bvh(), "application/octet-stream")->status, 201);
    // POSTs outside the API are still plain 404s.
    EXPECT_EQ(c.Post("/nowhere", "x", "text/plain")->status, 404);
}

TEST(ServerAccess, CrossOriginWritesAre403UnlessAllowed) {
    TempDir tmp;
    mograph::server::ServerOptions o;
    o.store_dir = (tmp.path / "store").string();
    o.allow_origins = {"http://lab-pc:9000/"};
    LocalServer s(o);
    auto c = s.client();
    const std::string body = R"({"datasets": ["walker"]})";
    for (const char* origin : {"http://evil.example", "http://127.0.0.1:1", "https://127.0.0.1", "null", "http://lab-pc:9001"}) {
        auto r = c.Post("/api/graphs", {{"Origin", origin}}, body, "application/json");
        ASSERT_TRUE(r) << origin;
        EXPECT_EQ(r->status, 403) << origin;
        EXPECT_EQ(error_of(r), std::string("cross-origin write refused: a page from ") + origin +
                                   " may not write to this server (start it with --allow-origin " + origin + " to allow that origin)");
        EXPECT_EQ(r->get_header_value("Access-Control-Allow-Origin"), "");
    }
    EXPECT_EQ(body_json(c.Get("/api/health"))["builds_started"], 0);
    // The server's own origin (what its page sends) and the listed one may write; the listed one
    // gets CORS headers so that its page can read the reply.
    const std::string own = "http://127.0.0.1:" + std::to_string(s.port);
    auto r = c.Post("/api/graphs", {{"Origin", own}}, body, "application/json");
    EXPECT_EQ(r->status, 202) << r->body;
    EXPECT_EQ(r->get_header_value("Access-Control-Allow-Origin"), "");
    r = c.Post("/api/graphs", {{"Origin", "http://LAB-PC:9000"}}, R"({"datasets": ["walker"], "params": {"ratio": 0.3}})", "application/json");
    EXPECT_EQ(r->status, 202) << r->body;
    EXPECT_EQ(r->get_header_value("Access-Control-Allow-Origin"), "http://LAB-PC:9000");
    EXPECT_EQ(r->get_header_value("Vary"), "Origin");
    // Reads from any origin are answered (the browser keeps foreign pages from reading them).
    EXPECT_EQ(c.Get("/api/health", {{"Origin", "http://evil.example"}})->status, 200);
}

TEST(ServerAccess, PreflightsAnswerOnlyAllowedOrigins) {
    TempDir tmp;
    mograph::server::ServerOptions o;
    o.store_dir = (tmp.path / "store").string();
    o.allow_origins = {"http://lab-pc:9000"};
    LocalServer s(o);
    auto preflight = [&](const std::string& origin) {
        return parse_raw(raw_exchange(s.port, "OPTIONS /api/graphs HTTP/1.1\r\nHost: 127.0.0.1\r\nOrigin: " + origin +
                                                  "\r\nAccess-Control-Request-Method: POST\r\nAccess-Control-Request-Headers: content-type\r\n"
                                                  "Connection: close\r\n\r\n"));
    };
    RawResponse ok = preflight("http://lab-pc:9000");
    EXPECT_EQ(ok.status, 204);
    EXPECT_NE(ok.head.find("Access-Control-Allow-Origin: http://lab-pc:9000"), std::string::npos) << ok.head;
    EXPECT_NE(ok.head.find("Access-Control-Allow-Methods: GET, POST"), std::string::npos);
    EXPECT_NE(ok.head.find("Access-Control-Allow-Headers: Authorization, Content-Type"), std::string::npos);
    RawResponse no = preflight("http://evil.example");
    EXPECT_EQ(no.status, 403);
    EXPECT_EQ(json::parse(no.body)["error"], "cross-origin request refused: a page from http://evil.example may not call this "
                                             "server (start it with --allow-origin ORIGIN to allow one)");
    EXPECT_EQ(no.head.find("Access-Control-Allow-Origin"), std::string::npos);
}

TEST(ServerAccess, ALoopbackServerRefusesWritesForAnotherHostName) {
    TempDir tmp;
    mograph::server::ServerOptions o;
    o.store_dir = (tmp.path / "store").string();
    LocalServer s(o);
    const std::string body = R"({"datasets": ["walker"]})";
    auto post = [&](const std::string& host, const std::string& extra = "") {
        return parse_raw(raw_exchange(s.port, "POST /api/graphs HTTP/1.1\r\nHost: " + host + "\r\n" + extra +
                                                  "Content-Type: application/json\r\nContent-Length: " + std::to_string(body.size()) +
                                                  "\r\nConnection: close\r\n\r\n" + body));
    };
    const std::string port = std::to_string(s.port);
    // A page at http://evil.example:PORT whose name now resolves to 127.0.0.1 (DNS rebinding)
    // is same-origin with itself: Origin and Host agree, only the name gives it away.
    RawResponse r = post("evil.example:" + port, "Origin: http://evil.example:" + port + "\r\n");
    EXPECT_EQ(r.status, 403);
    EXPECT_EQ(json::parse(r.body)["error"], "write refused: the Host header 'evil.example:" + port +
                                                "' does not name this loopback server (127.0.0.1); a page may have pointed another name at it");
    EXPECT_EQ(post("evil.example:" + port).status, 403);
    EXPECT_EQ(post("localhost:" + port).status, 202);
    int same = post("127.0.0.1:" + port, "Origin: http://127.0.0.1:" + port + "\r\n").status;  // the same graph:
    EXPECT_TRUE(same == 200 || same == 202) << same;                                           // done, or its job
}

TEST(ServerAccess, ChecksRunInOrderOriginReadOnlyTokenType) {
    TempDir tmp;
    mograph::server::ServerOptions o;
    o.store_dir = (tmp.path / "store").string();
    o.write_token = kToken;
    LocalServer s(o);
    auto c = s.client();
    // Foreign origin first (even with the token), then the token (even with a bad type), then the type.
    EXPECT_EQ(c.Post("/api/graphs", {{"Origin", "http://evil.example"}, {"Authorization", "Bearer " + kToken}}, "{}", "application/json")->status, 403);
    EXPECT_EQ(c.Post("/api/graphs", "{}", "text/plain")->status, 401);
    EXPECT_EQ(c.Post("/api/graphs", {{"Authorization", "Bearer wrong-token"}}, "{}", "text/plain")->status, 403);
    EXPECT_EQ(c.Post("/api/graphs", {{"Authorization", "Bearer " + kToken}}, "{}", "text/plain")->status, 415);
    EXPECT_EQ(c.Post("/api/graphs", {{"Authorization", "Bearer " + kToken}}, "{}", "application/json")->status, 400);  // no datasets
}

TEST(ServerAccess, TheTokenIsNeverLoggedAndBadTokenFilesAreRefused) {
    TempDir tmp;
    write_text(tmp.path / "token", kToken + "\n");
    const std::string log = (tmp.path / "stderr.txt").string();
    const std::string wrong = "wrong-token-from-a-student-42";
    std::string out;
    for (int variant = 0; variant < 2; ++variant) {  // --write-token FILE, then $MOGRAPH_WRITE_TOKEN
        std::vector<std::string> args = {"--port", "0", "--store", (tmp.path / "store").string()};
        std::vector<std::pair<std::string, std::string>> env;
        if (variant == 0) args.insert(args.end(), {"--write-token", (tmp.path / "token").string()});
        else env.emplace_back("MOGRAPH_WRITE_TOKEN", kToken);
        SpawnedServer s(args, env, log);
        ASSERT_GT(s.port, 0);
        auto c = s.client();
        EXPECT_EQ(c.Post("/api/graphs", R"({"datasets": ["walker"]})", "application/json")->status, 401);
        EXPECT_EQ(c.Post("/api/graphs", {{"Authorization", "Bearer " + wrong}}, R"({"datasets": ["walker"]})", "application/json")->status, 403);
        auto ok = c.Post("/api/graphs", {{"Authorization", "Bearer " + kToken}}, R"({"datasets": ["walker"], "params": {"ratio": 0.5}})", "application/json");
        EXPECT_TRUE(ok->status == 202 || ok->status == 200) << ok->body;
        EXPECT_EQ(c.Post("/api/motions?name=x.bvh", {{"Authorization", "Bearer " + kToken}}, "HIERARCHY broken", "application/octet-stream")->status, 422);
        s.kill9();
        out += s.first_line + s.rest_of_stdout() + read_file_text(log);
    }
    EXPECT_EQ(out.find(kToken), std::string::npos) << out;
    EXPECT_EQ(out.find(wrong), std::string::npos) << out;

    // A token file that is missing, empty or too short: exit 2, the file named, its text not shown.
    write_text(tmp.path / "short", "abc12\n");
    write_text(tmp.path / "empty", "\n");
    for (const std::string& f : {std::string("short"), std::string("empty"), std::string("missing")}) {
        SpawnedServer bad({"--port", "0", "--store", (tmp.path / "store").string(), "--write-token", (tmp.path / f).string()}, {}, log);
        EXPECT_EQ(bad.port, 0);
        EXPECT_EQ(bad.wait_exit(), 2) << f;
        std::string err = read_file_text(log);
        EXPECT_NE(err.find((tmp.path / f).string()), std::string::npos) << err;
        EXPECT_EQ(err.find("abc12"), std::string::npos) << err;
    }
}
