// 200 concurrent mixed requests on loopback: no errors, identical ids for identical requests,
// exactly one build per distinct request (counted by the server, read from /api/health).
#include "server_test_support.hpp"

#include <atomic>
#include <mutex>
#include <set>

using nlohmann::json;
using namespace mograph::test;

namespace {

struct Req {
    std::string method, path, body;
    std::string cls;       // requests of one class must all get the same id
    std::set<int> ok;      // statuses that count as success
};

struct Outcome {
    std::atomic<int> errors{0};
    std::mutex mutex;
    std::map<std::string, std::set<std::string>> ids;  // class -> ids seen
    std::vector<std::string> messages;
};

// Runs `reqs` from `threads` client threads; each request must finish within the client timeout.
void run_all(int port, const std::vector<Req>& reqs, int threads, Outcome& out) {
    std::atomic<size_t> next{0};
    std::vector<std::thread> pool;
    for (int t = 0; t < threads; ++t)
        pool.emplace_back([&] {
            httplib::Client c("127.0.0.1", port);
            c.set_connection_timeout(10);
            c.set_read_timeout(30);
            for (size_t i; (i = next++) < reqs.size();) {
                const Req& q = reqs[i];
                auto t0 = std::chrono::steady_clock::now();
                auto r = q.method == "GET" ? c.Get(q.path.c_str()) : c.Post(q.path.c_str(), q.body, "application/json");
                double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
                std::lock_guard<std::mutex> lock(out.mutex);
                if (!r || !q.ok.count(r->status)) {
                    ++out.errors;
                    out.messages.push_back(q.method + " " + q.path + " -> " + (r ? std::to_string(r->status) + " " + r->body : httplib::to_string(r.error())) +
                                           " after " + std::to_string(ms) + " ms");
                    continue;
                }
                if (!q.cls.empty()) out.ids[q.cls].insert(json::parse(r->body).value("id", "?"));
            }
        });
    for (auto& t : pool) t.join();
}

}  // namespace

TEST(ServerConcurrency, TwoHundredMixedRequestsOneBuildPerDistinctRequest) {
    TempDir tmp;
    write_text(tmp.path / "web/index.html", "<!doctype html>");
    write_text(tmp.path / "web/main.js", "export {};");
    mograph::server::ServerOptions o;
    o.web_dir = (tmp.path / "web").string();
    o.store_dir = (tmp.path / "store").string();
    o.workers = 2;
    LocalServer s(o);

    // Three graph requests, two of them the same graph spelled differently ({} = the defaults).
    const std::string A1 = R"({"datasets": ["walker"]})";
    const std::string A2 = R"({"datasets": ["walker"], "params": {"ratio": 0.2, "fps": 30}})";
    const std::string B = R"({"datasets": ["walker"], "params": {"ratio": 0.5}})";
    std::vector<Req> reqs;
    for (int i = 0; i < 200; ++i) {
        switch (i % 8) {
            case 0: reqs.push_back({"POST", "/api/graphs", A1, "A", {200, 202}}); break;
            case 1: reqs.push_back({"POST", "/api/graphs", A2, "A", {200, 202}}); break;
            case 2: reqs.push_back({"POST", "/api/graphs", B, "B", {200, 202}}); break;
            case 3: reqs.push_back({"GET", "/api/health", "", "", {200}}); break;
            case 4: reqs.push_back({"GET", "/api/datasets", "", "", {200}}); break;
            case 5: reqs.push_back({"GET", "/index.html", "", "", {200}}); break;
            case 6: reqs.push_back({"GET", "/main.js", "", "", {200}}); break;
            case 7: reqs.push_back({"GET", "/api/graphs/00000000000000aa", "", "", {404}}); break;
        }
    }
    auto t0 = std::chrono::steady_clock::now();
    Outcome out;
    run_all(s.port, reqs, 16, out);
    double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_EQ(out.errors, 0) << (out.messages.empty() ? "" : out.messages[0]);
    EXPECT_LT(secs, 30.0);
    ASSERT_EQ(out.ids["A"].size(), 1u);
    ASSERT_EQ(out.ids["B"].size(), 1u);
    std::string a = *out.ids["A"].begin(), b = *out.ids["B"].begin();
    EXPECT_NE(a, b);

    auto c = s.client();
    EXPECT_EQ(wait_job(c, a)["state"], "done");
    EXPECT_EQ(wait_job(c, b)["state"], "done");
    json h = body_json(c.Get("/api/health"));
    EXPECT_EQ(h["graph_builds"], 2);
    EXPECT_EQ(h["jobs"]["failed"], 0);

    // Second wave once built: graph summaries, identical POSTs (200, no build), one policy
    // requested 60 times (one training).
    const std::string P = R"({"schedule": "200:+x", "mode": "paper", "seed": 7, "params": {"max_steps": 20}})";
    std::vector<Req> wave;
    for (int i = 0; i < 200; ++i) {
        switch (i % 4) {
            case 0: wave.push_back({"GET", "/api/graphs/" + a, "", "", {200}}); break;
            case 1: wave.push_back({"POST", "/api/graphs", i % 8 == 1 ? A1 : B, i % 8 == 1 ? "A" : "B", {200}}); break;
            case 2: wave.push_back({"POST", "/api/graphs/" + a + "/policies", P, "P", {200, 202}}); break;
            case 3: wave.push_back({"GET", "/api/graphs/" + b + "/motion", "", "", {200}}); break;
        }
    }
    Outcome out2;
    t0 = std::chrono::steady_clock::now();
    run_all(s.port, wave, 16, out2);
    secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_EQ(out2.errors, 0) << (out2.messages.empty() ? "" : out2.messages[0]);
    EXPECT_LT(secs, 30.0);
    EXPECT_EQ(out2.ids["A"], std::set<std::string>{a});
    EXPECT_EQ(out2.ids["B"], std::set<std::string>{b});
    ASSERT_EQ(out2.ids["P"].size(), 1u);
    EXPECT_EQ(wait_job(c, *out2.ids["P"].begin())["state"], "done");
    h = body_json(c.Get("/api/health"));
    EXPECT_EQ(h["graph_builds"], 2);   // never rebuilt
    EXPECT_EQ(h["policy_trains"], 1);
    EXPECT_EQ(h["builds_started"], 3);
}
