// How much one server holds and serves (server/quota.hpp, server/client_limits.hpp), over real
// HTTP: --uploads-max and --store-max-bytes remove the least recently used artifacts first and
// never one a running job needs (507 with a JSON error when nothing can go); per-client request
// rates and jobs in flight answer 429 with Retry-After, each client (remote address) on its own.
#include "server_test_support.hpp"

#include <set>

#include "mograph/bvh.hpp"
#include "mograph/synthetic.hpp"

using nlohmann::json;
using namespace mograph::test;
namespace fs = std::filesystem;

namespace {

std::string error_of(const httplib::Result& r) {
    json j = body_json(r);
    return j.is_object() && j.contains("error") && j["error"].is_string() ? j["error"].get<std::string>()
                                                                          : "<no JSON error: " + (r ? r->body : std::string("no reply")) + ">";
}

// Distinct walkers (their length changes the bytes, so the content ids differ).
std::string walker_bvh(double seconds) {
    mograph::WalkerOptions wo;
    wo.seconds = seconds;
    return mograph::write_bvh(mograph::make_walker(wo));
}

std::string upload(httplib::Client& c, const std::string& name, const std::string& bytes, int want = 201) {
    auto r = c.Post(("/api/motions?name=" + name).c_str(), bytes, "application/octet-stream");
    EXPECT_TRUE(r && r->status == want) << name << ": " << (r ? r->body : "no reply");
    return body_json(r).value("id", "");
}

std::set<std::string> listed_uploads(httplib::Client& c) {
    std::set<std::string> ids;
    json d = body_json(c.Get("/api/datasets"));
    for (const auto& e : d["datasets"])
        if (e.value("id", "").rfind("upload:", 0) == 0) ids.insert(e["id"].get<std::string>());
    return ids;
}

bool upload_file_exists(const fs::path& store, const std::string& id) {
    return fs::exists(store / "motions" / (id.substr(7) + ".upload"));
}

// A raw POST from another loopback address (another client for the per-address limits).
RawResponse post_from(int port, const std::string& source, const std::string& path, const std::string& body) {
    std::string req = "POST " + path + " HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\nContent-Type: application/json\r\n"
                      "Content-Length: " + std::to_string(body.size()) + "\r\n\r\n" + body;
    return parse_raw(raw_exchange(port, req, source));
}

RawResponse get_from(int port, const std::string& source, const std::string& path) {
    return parse_raw(raw_exchange(port, "GET " + path + " HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n", source));
}

mograph::server::ServerOptions options(const TempDir& tmp) {
    mograph::server::ServerOptions o;
    o.store_dir = (tmp.path / "store").string();
    return o;
}

}  // namespace

TEST(ServerQuota, UploadsMaxRemovesTheLeastRecentlyUsedUpload) {
    TempDir tmp;
    auto o = options(tmp);
    o.uploads_max = 2;
    LocalServer server(o);
    auto c = server.client();
    const fs::path store = tmp.path / "store";
    std::string a = upload(c, "a.bvh", walker_bvh(5.0));
    std::string b = upload(c, "b.bvh", walker_bvh(5.2));
    // A graph from a makes a the most recently used upload: b is now the oldest.
    auto g = c.Post("/api/graphs", json{{"datasets", {a}}}.dump(), "application/json");
    ASSERT_TRUE(g && g->status == 202) << (g ? g->body : "");
    json st = wait_job(c, body_json(g)["id"]);
    EXPECT_EQ(st["state"], "done") << st.dump();
    std::string d = upload(c, "d.bvh", walker_bvh(5.4));
    EXPECT_EQ(listed_uploads(c), (std::set<std::string>{a, d}));
    EXPECT_FALSE(upload_file_exists(store, b));
    EXPECT_TRUE(upload_file_exists(store, a));
    json h = body_json(c.Get("/api/health"));
    EXPECT_EQ(h["store"]["uploads"], 2);
    EXPECT_EQ(h["store"]["max_uploads"], 2);
    EXPECT_EQ(h["store"]["evicted"], 1);
    // The removed upload is gone for good: a graph from it is 404, uploading it again is 201.
    EXPECT_EQ(c.Post("/api/graphs", json{{"datasets", {b}}}.dump(), "application/json")->status, 404);
    EXPECT_EQ(upload(c, "b.bvh", walker_bvh(5.2)), b);
}

TEST(ServerQuota, AnUploadARunningJobNeedsStaysAndTheNextIs507) {
    TempDir tmp;
    auto o = options(tmp);
    o.uploads_max = 1;
    o.debug_build_delay_ms = 1500;  // the build holds its upload this long
    LocalServer server(o);
    auto c = server.client();
    std::string a = upload(c, "a.bvh", walker_bvh(5.0));
    auto g = c.Post("/api/graphs", json{{"datasets", {a}}}.dump(), "application/json");
    ASSERT_TRUE(g && g->status == 202);
    auto r = c.Post("/api/motions?name=b.bvh", walker_bvh(5.2), "application/octet-stream");
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 507);
    EXPECT_EQ(r->get_header_value("Content-Type").rfind("application/json", 0), 0u);
    EXPECT_EQ(error_of(r), "insufficient storage: the store holds its limit of 1 uploads (--uploads-max) and every one is in use by a queued or running job");
    EXPECT_TRUE(upload_file_exists(tmp.path / "store", a));
    // Once the build has finished, the upload may go.
    EXPECT_EQ(wait_job(c, body_json(g)["id"])["state"], "done");
    std::string b = upload(c, "b.bvh", walker_bvh(5.2));
    EXPECT_EQ(listed_uploads(c), (std::set<std::string>{b}));
}

TEST(ServerQuota, StoreMaxBytesRemovesOldArtifactsAndRefusesWhatCanNeverFit) {
    TempDir tmp;
    auto o = options(tmp);
    const std::string one = walker_bvh(5.0), two = walker_bvh(5.2), three = walker_bvh(5.4);
    // Room for two of the uploads (each record: a metadata line + the file), not for three.
    o.store_max_bytes = uint64_t(one.size() + two.size() + three.size()) * 3 / 4 + 2048;
    LocalServer server(o);
    auto c = server.client();
    std::string a = upload(c, "a.bvh", one);
    std::string b = upload(c, "b.bvh", two);
    std::string d = upload(c, "d.bvh", three);
    EXPECT_EQ(listed_uploads(c), (std::set<std::string>{b, d}));  // a, the oldest, went
    json h = body_json(c.Get("/api/health"));
    EXPECT_LE(h["store"]["bytes"].get<uint64_t>(), o.store_max_bytes);
    EXPECT_EQ(h["store"]["evicted"], 1);
    // Larger than the whole store: nothing is removed, 507.
    std::string big = walker_bvh(40.0);
    ASSERT_GT(big.size(), o.store_max_bytes);
    auto r = c.Post("/api/motions?name=big.bvh", big, "application/octet-stream");
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 507);
    std::string err = error_of(r);
    EXPECT_EQ(err.rfind("insufficient storage: the upload (", 0), 0u) << err;
    EXPECT_NE(err.find("is larger than the whole store (--store-max-bytes " + std::to_string(o.store_max_bytes) + ")"), std::string::npos) << err;
    EXPECT_EQ(listed_uploads(c), (std::set<std::string>{b, d}));
}

TEST(ServerQuota, EvictionOrderSurvivesARestart) {
    TempDir tmp;
    auto o = options(tmp);
    o.uploads_max = 2;
    std::string a, b;
    {
        LocalServer server(o);
        auto c = server.client();
        a = upload(c, "a.bvh", walker_bvh(5.0));
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
        b = upload(c, "b.bvh", walker_bvh(5.2));
    }
    // The file times carry the order: after a restart a (older) goes first.
    fs::last_write_time(tmp.path / "store" / "motions" / (a.substr(7) + ".upload"), fs::file_time_type::clock::now() - std::chrono::hours(2));
    LocalServer server(o);
    auto c = server.client();
    EXPECT_EQ(body_json(c.Get("/api/health"))["store"]["uploads"], 2);
    std::string d = upload(c, "d.bvh", walker_bvh(5.4));
    EXPECT_EQ(listed_uploads(c), (std::set<std::string>{b, d}));
}

TEST(ServerLimits, RequestsPerSecondAre429WithRetryAfterPerClient) {
    TempDir tmp;
    auto o = options(tmp);
    o.client_rps = 0.5;  // a token every 2 s: the test cannot refill by accident
    o.client_burst = 3;
    LocalServer server(o);
    for (int i = 0; i < 3; ++i) EXPECT_EQ(get_from(server.port, "127.0.0.1", "/api/health").status, 200) << i;
    RawResponse r = get_from(server.port, "127.0.0.1", "/api/health");
    EXPECT_EQ(r.status, 429);
    EXPECT_NE(r.head.find("Retry-After: 2"), std::string::npos) << r.head;
    EXPECT_EQ(json::parse(r.body, nullptr, false)["error"],
              "too many requests from 127.0.0.1: at most 0.5 a second (bursts of 3); retry in 2 s");
    // Another address has its own bucket.
    EXPECT_EQ(get_from(server.port, "127.0.0.2", "/api/health").status, 200);
}

TEST(ServerLimits, JobsInFlightPerClientAre429UntilOneEnds) {
    TempDir tmp;
    auto o = options(tmp);
    o.client_jobs = 1;
    o.debug_build_delay_ms = 1500;
    LocalServer server(o);
    auto c = server.client();
    const std::string first = R"({"datasets": ["walker"], "params": {"ratio": 0.3}})";
    const std::string second = R"({"datasets": ["walker"], "params": {"ratio": 0.25}})";
    RawResponse r1 = post_from(server.port, "127.0.0.1", "/api/graphs", first);
    ASSERT_EQ(r1.status, 202) << r1.body;
    // Joining the same job is no new job: allowed.
    EXPECT_EQ(post_from(server.port, "127.0.0.1", "/api/graphs", first).status, 202);
    RawResponse r2 = post_from(server.port, "127.0.0.1", "/api/graphs", second);
    EXPECT_EQ(r2.status, 429);
    EXPECT_NE(r2.head.find("Retry-After: 2"), std::string::npos) << r2.head;
    EXPECT_EQ(json::parse(r2.body, nullptr, false)["error"],
              "too many jobs in flight from 127.0.0.1: at most 1 builds or training runs at once; retry when one has finished (GET /api/jobs/{id})");
    // Another client may start its own.
    RawResponse other = post_from(server.port, "127.0.0.2", "/api/graphs", second);
    EXPECT_EQ(other.status, 202) << other.body;
    EXPECT_EQ(wait_job(c, json::parse(r1.body)["id"])["state"], "done");
    const std::string third = R"({"datasets": ["walker"], "params": {"ratio": 0.2}})";
    EXPECT_EQ(post_from(server.port, "127.0.0.1", "/api/graphs", third).status, 202);
    json h = body_json(c.Get("/api/health"));
    EXPECT_EQ(h["limits"]["jobs_per_client"], 1);
    EXPECT_EQ(h["limits"]["refused_jobs"], 1);
}
