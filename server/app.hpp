// mograph-server's routes: the REST API under /api/ and the web app as static files.
// An App owns the store, the datasets, the job pool; install() puts its routes on an
// httplib::Server. HttpServer runs one on a port (main.cpp, and the tests in-process).
#pragma once
#include <atomic>
#include <chrono>
#include <cstdint>
#include <list>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "datasets.hpp"
#include "jobs.hpp"
#include "mograph/motion_graph.hpp"
#include "store.hpp"

namespace httplib { class Server; struct Request; struct Response; }

namespace mograph::server {

struct ServerOptions {
    std::string host = "127.0.0.1";
    int port = 8080;                        // 0 = any free port
    std::string web_dir;                    // "" = no static files
    std::string data_dir;                   // "" = no data folder
    std::string store_dir = "mograph-data";
    int workers = 2;                        // build / training threads
    int http_threads = 32;                  // connections served at once
    uint64_t max_upload = 64ull << 20;      // bytes; larger bodies get 413
    uint64_t max_json = 1ull << 20;         // bytes of a JSON request body
    size_t max_queued_jobs = 64;            // more waiting builds get 503
    int debug_build_delay_ms = 0;           // test hook: sleep inside each build before storing it
};

class App {
public:
    explicit App(ServerOptions options);
    ~App();
    void install(httplib::Server& srv);

    const ServerOptions& options() const { return opt_; }
    Store& store() { return store_; }
    nlohmann::json health() const;

    // Counters the tests read through /api/health.
    uint64_t graph_builds() const { return graph_builds_; }
    uint64_t policy_trains() const { return policy_trains_; }

private:
    void post_motion(const httplib::Request&, httplib::Response&);
    void post_graph(const httplib::Request&, httplib::Response&);
    void build_graph(Job& job, const std::string& id, const std::vector<std::string>& datasets,
                     const nlohmann::json& params);
    void get_graph(const httplib::Request&, httplib::Response&, const std::string& part);
    void post_policy(const httplib::Request&, httplib::Response&);
    void get_policy(const httplib::Request&, httplib::Response&);
    void get_rollout(const httplib::Request&, httplib::Response&);
    void get_job(const httplib::Request&, httplib::Response&);

    // 200 + the artifact's url when it is stored; else a job (202 + status url), or 503. The
    // reply lists `deprecated` parameter names the request used.
    void answer_job(httplib::Response& res, const std::string& id, const std::string& kind,
                    const std::string& url, bool stored, const std::vector<std::string>& deprecated,
                    std::function<void(Job&)> work);
    std::string graph_summary(const std::string& id);  // "" when the graph is not stored
    std::shared_ptr<const MotionGraph> loaded_graph(const std::string& id);  // throws NotFound

    ServerOptions opt_;
    Store store_;
    Datasets datasets_;
    std::atomic<uint64_t> graph_builds_{0}, policy_trains_{0}, requests_{0};
    std::chrono::steady_clock::time_point started_;
    std::mutex cache_mutex_;
    std::map<std::string, std::string> summary_cache_;  // graph id -> summary JSON (small)
    std::list<std::pair<std::string, std::shared_ptr<const MotionGraph>>> graph_cache_;  // newest first
    JobPool jobs_;  // last: its workers stop before the rest goes away
};

// An httplib::Server with an App on it, listening on its own thread.
class HttpServer {
public:
    explicit HttpServer(ServerOptions options);
    ~HttpServer();                 // stops and joins
    int start();                   // binds (port 0 = any free one), returns the port; throws on failure
    void run();                    // binds and serves on this thread until stop()
    void stop();
    int port() const { return port_; }
    App& app() { return *app_; }

private:
    std::unique_ptr<App> app_;
    std::unique_ptr<httplib::Server> srv_;
    std::thread thread_;
    int port_ = 0;
    bool bound_ = false;
};

}  // namespace mograph::server
