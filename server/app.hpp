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
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "access.hpp"
#include "client_limits.hpp"
#include "datasets.hpp"
#include "jobs.hpp"
#include "mpi_build.hpp"
#include "mograph/motion_graph.hpp"
#include "quota.hpp"
#include "store.hpp"

namespace httplib { class Server; struct Request; struct Response; }

namespace mograph::server {

class RequestServer;   // connections.hpp
class ConnectionLoop;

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

    // Who may write (access.hpp). The defaults let anyone on the listening address write.
    std::string write_token;                // "" = no token needed
    bool read_only = false;                 // serve the store as it is; every POST 403
    std::vector<std::string> allow_origins; // foreign page origins that may write
    // Store limits (quota.hpp); 0 = none.
    uint64_t store_max_bytes = 0;
    uint64_t uploads_max = 0;
    // Per-client limits (client_limits.hpp); 0 = none.
    double client_rps = 0, client_burst = 0;
    int client_jobs = 0;
    // Connections (connections.hpp).
    int max_connections = 768;              // open at once (more wait in the kernel's queue)
    double header_timeout = 60;             // s for a request head to arrive (else 408)
    // Graph builds as MPI jobs (mpi_build.hpp): the launcher's command line, split into words
    // without a shell ("" = build in process), and the mograph CLI its ranks run ("" = the one
    // next to this server's executable).
    std::string mpi;
    std::string mograph;
};

class App {
public:
    explicit App(ServerOptions options);
    ~App();
    void install(httplib::Server& srv);

    const ServerOptions& options() const { return opt_; }
    Store& store() { return store_; }
    nlohmann::json health() const;  // the counters, plus the access and limit settings when set

    // Counters the tests read through /api/health.
    uint64_t graph_builds() const { return graph_builds_; }
    uint64_t policy_trains() const { return policy_trains_; }
    Quota& quota() { return quota_; }

private:
    // Before routing: the per-client request rate, CORS headers for allowed foreign origins and,
    // for writes, the access checks. false: answered here (refused).
    bool admit(const httplib::Request&, httplib::Response&);
    nlohmann::json health_counters() const;
    void preflight(const httplib::Request&, httplib::Response&);
    void forget_artifact(const std::string& kind, const std::string& id);  // removed by the quota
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
    // A new job holds `slot` (the client's job count) and `pin` (the artifacts it needs) until
    // it ends.
    void answer_job(const httplib::Request& req, httplib::Response& res, const std::string& id, const std::string& kind,
                    const std::string& url, bool stored, const std::vector<std::string>& deprecated,
                    Quota::Pin pin, std::function<void(Job&)> work);
    std::string graph_summary(const std::string& id);  // "" when the graph is not stored
    std::shared_ptr<const MotionGraph> loaded_graph(const std::string& id);  // throws NotFound

    ServerOptions opt_;
    AccessControl access_;
    ClientLimits limits_;
    Store store_;
    Quota quota_;
    Datasets datasets_;
    std::optional<MpiLauncher> mpi_;  // set: graph builds are MPI jobs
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
    std::unique_ptr<RequestServer> srv_;
    std::unique_ptr<ConnectionLoop> loop_;
    std::thread thread_;
    int port_ = 0;
};

}  // namespace mograph::server
