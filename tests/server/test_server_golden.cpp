// Golden replies of mograph-server (tests/golden.hpp) for one fixed script of requests over real
// HTTP: health, datasets, a walker graph (build, job, summary, files), two policies (paper and
// relative, one in each spelling of the training parameters), rollouts and a few errors. Recorded
// before the issue-10 refactor; the replies must stay the same (renamed fields excepted, each
// listed in the commit that re-records them).
//
// Bodies pass through golden::without_varying_fields (timings, poll counters, pending job
// states), content ids become placeholders ("<graph walker>") listed once under "ids", and long
// arrays are hashed in place with their field names kept (golden::with_long_arrays_hashed).
#include "server_test_support.hpp"

#include <utility>
#include <vector>

#include "golden.hpp"

using nlohmann::json;
using namespace mograph::test;

namespace {

struct Step {
    std::string request;   // "GET /api/health"
    int status = 0;
    std::string type;      // Content-Type
    json body;             // parsed JSON, or the bytes' digest
};

struct Script {
    httplib::Client& c;
    std::vector<Step> steps;
    std::vector<std::pair<std::string, std::string>> ids;  // placeholder name, id

    const Step& record(const std::string& request, const httplib::Result& r) {
        Step s;
        s.request = request;
        if (!r) {
            s.status = -1;
        } else {
            s.status = r->status;
            s.type = r->get_header_value("Content-Type");
            if (s.type.rfind("application/json", 0) == 0)
                s.body = json::parse(r->body, nullptr, false);
            else
                s.body = golden::bytes_digest(r->body);
        }
        steps.push_back(s);
        return steps.back();
    }
    const Step& get(const std::string& path) { return record("GET " + path, c.Get(path.c_str())); }
    const Step& post(const std::string& path, const std::string& body) {
        return record("POST " + path + " " + body, c.Post(path.c_str(), body, "application/json"));
    }
    // Polls until the job is done; records only the final status.
    const Step& finish(const std::string& id) {
        json st = wait_job(c, id);
        Step s;
        s.request = "GET /api/jobs/" + id + " (polled until done)";
        s.status = 200;
        s.type = "application/json; charset=utf-8";
        s.body = st;
        steps.push_back(s);
        return steps.back();
    }
    std::string name(const std::string& placeholder, const Step& s) {
        std::string id = s.body.value("id", std::string());
        ids.emplace_back(placeholder, id);
        return id;
    }

    std::string placeholders(std::string text) const {
        for (const auto& [name, id] : ids) {
            if (id.empty()) continue;
            for (size_t at = text.find(id); at != std::string::npos; at = text.find(id, at))
                text.replace(at, id.size(), "<" + name + ">");
        }
        return text;
    }
    json with_placeholders(const json& j) const {
        if (j.is_string()) return placeholders(j.get<std::string>());
        if (j.is_object()) {
            json out = json::object();
            for (auto it = j.begin(); it != j.end(); ++it) out[placeholders(it.key())] = with_placeholders(*it);
            return out;
        }
        if (j.is_array()) {
            json out = json::array();
            for (const auto& v : j) out.push_back(with_placeholders(v));
            return out;
        }
        return j;
    }
    json transcript() const {
        json out = json::object();
        json id_list = json::object();
        for (const auto& [name, id] : ids) id_list[name] = id;
        out["ids"] = id_list;
        for (size_t i = 0; i < steps.size(); ++i) {
            char n[8];
            std::snprintf(n, sizeof n, "%02zu", i + 1);
            const Step& s = steps[i];
            json body = golden::with_long_arrays_hashed(with_placeholders(golden::without_varying_fields(s.body)));
            out[std::string(n) + " " + placeholders(s.request)] = {{"status", s.status}, {"type", s.type}, {"body", body}};
        }
        return out;
    }
};

}  // namespace

TEST(ServerGolden, FixedScriptOfRequests) {
    TempDir tmp;
    mograph::server::ServerOptions o;
    o.store_dir = (tmp.path / "store").string();
    o.data_dir = test_data("asf_amc");   // two small committed files: a stable dataset list
    o.debug_build_delay_ms = 400;        // every new job is still pending when its POST is answered
    LocalServer server(o);
    auto c = server.client();
    Script s{c};

    s.get("/api/health");
    s.get("/api/datasets");
    // The walker graph with default parameters: 202, its job, the summary and its files.
    std::string g = s.name("graph walker", s.post("/api/graphs", R"({"datasets": ["walker"]})"));
    ASSERT_EQ(g.size(), 16u) << s.steps.back().body.dump();
    ASSERT_EQ(s.finish(g).body.value("state", ""), "done");
    s.get("/api/graphs/" + g);
    s.get("/api/graphs/" + g + "/graph");
    s.get("/api/graphs/" + g + "/motion");
    s.get("/api/graphs/" + g + "/grid.png");
    s.post("/api/graphs", R"({"datasets": ["walker"], "params": {}})");  // stored: 200, same id
    // Every graph parameter spelled out (the request dialect's names).
    std::string g2 = s.name("graph walker params", s.post("/api/graphs", R"({"datasets": ["walker"], "params": {"fps": 30, "window": 0.4, "blend": 0.3, "ratio": 0.25, "threshold": 0, "min_clip_gap_frames": 12}})"));
    ASSERT_EQ(s.finish(g2).body.value("state", ""), "done");
    s.get("/api/graphs/" + g2);

    // A paper-mode policy (nested params) and a relative-mode one (learning_rate spelling).
    std::string p = s.name("policy paper", s.post("/api/graphs/" + g + "/policies",
                                                  R"({"schedule": "300:+x,300:+z", "mode": "paper", "seed": 3, "params": {"max_steps": 30}})"));
    ASSERT_EQ(s.finish(p).body.value("state", ""), "done");
    s.get("/api/policies/" + p);
    s.get("/api/policies/" + p + "/rollout?schedule=20:%2Bx,20:%2Bz");
    s.get("/api/policies/" + p + "/rollout?schedule=20:%2Bx&format=frames");
    std::string pr = s.name("policy relative", s.post("/api/graphs/" + g + "/policies",
                                                      R"({"schedule": "400:+x", "mode": "relative", "seed": 2, "params": {"bins": 8, "max_steps": 30, "learning_rate": 0.5}})"));
    ASSERT_EQ(s.finish(pr).body.value("state", ""), "done");
    s.get("/api/policies/" + pr);
    s.get("/api/policies/" + pr + "/rollout?schedule=15:-z,15:45deg&seed=9");

    // Errors.
    const std::string unknown = "0123456789abcdef";
    s.post("/api/graphs", "{");
    s.post("/api/graphs", R"({"datasets": ["walker"], "params": {"ratio": 2}})");
    s.post("/api/graphs", R"({"datasets": ["walker"], "params": {"speed": 2}})");
    s.post("/api/graphs", R"({"datasets": ["nowhere"]})");
    s.get("/api/graphs/" + unknown);
    s.get("/api/policies/" + unknown);
    s.get("/api/jobs/" + unknown);
    s.post("/api/graphs/" + unknown + "/policies", "{}");
    s.post("/api/graphs/" + g + "/policies", R"({"schedule": "10:+q"})");
    s.post("/api/graphs/" + g + "/policies", R"({"params": {"gamma": 1.5}})");
    s.get("/api/policies/" + p + "/rollout");
    s.get("/api/policies/" + p + "/rollout?schedule=20:-x");  // not a direction it was trained for
    s.get("/api/graphs/" + g + "/motion?clip=1");
    s.get("/api/nothing-here");
    s.get("/api/health");

    golden::expect_matches_golden("server_script", s.transcript());
}
