#include "app.hpp"

#include <httplib.h>
#undef _res  // httplib.h pulls in <resolv.h>, whose _res macro breaks Eigen's headers

#include <cstdio>

#include "connections.hpp"
#include "http_error.hpp"
#include "mograph/json_text.hpp"
#include "mograph/error.hpp"
#include "mograph/grid_image.hpp"
#include "mograph/hash.hpp"
#include "mograph/motion_graph.hpp"
#include "pipeline.hpp"
#include "static_files.hpp"

using nlohmann::json;

namespace mograph::server {

// "application/json" is on Debian httplib's brotli list (compressed anew on every request);
// the charset parameter keeps replies uncompressed and cheap.
static const char* const kJson = "application/json; charset=utf-8";
static const char* const kHexId = "([0-9a-f]{16})";

static void send_json(httplib::Response& res, int status, const json& j) {
    res.status = status;
    // replace: request paths and file names may hold bytes that are not UTF-8
    res.set_content(dump_json(j), kJson);
}

static void send_error(httplib::Response& res, int status, const std::string& message) {
    send_json(res, status, {{"error", message}});
}

static void send_error(httplib::Response& res, const HttpError& e) {
    for (const auto& [name, value] : e.headers) res.set_header(name, value);
    send_error(res, e.status, e.what());
}

static const char* status_sentence(int status) {
    switch (status) {
        case 400: return "bad request";
        case 404: return "not found";
        case 405: return "method not allowed";
        case 413: return "request body too large";
        case 414: return "request URI too long";
        case 416: return "range not satisfiable";
        case 422: return "unprocessable data";
        case 503: return "busy, retry later";
        case 507: return "insufficient storage";
        default: return status >= 500 ? "internal server error" : "error";
    }
}

// A JSON request body over its limit (uploads are limited by httplib itself).
struct TooLarge : std::runtime_error {
    using std::runtime_error::runtime_error;
};

// Every handler's exceptions become JSON errors: unknown ids 404, bad data 422, bad requests 400.
template <class F>
static httplib::Server::Handler guarded(F f) {
    return [f](const httplib::Request& req, httplib::Response& res) {
        try {
            f(req, res);
        } catch (const HttpError& e) {
            send_error(res, e);
        } catch (const NotFound& e) {
            send_error(res, 404, e.what());
        } catch (const TooLarge& e) {
            send_error(res, 413, e.what());
        } catch (const ParseError& e) {
            send_error(res, 422, e.what());
        } catch (const InputError& e) {
            send_error(res, 400, e.what());
        } catch (const json::exception& e) {
            send_error(res, 400, std::string("malformed JSON: ") + e.what());
        } catch (const std::exception& e) {
            send_error(res, 500, e.what());
        }
    };
}

static json parse_body(const httplib::Request& req, uint64_t limit) {
    if (req.body.size() > limit)  // JSON bodies have their own, smaller limit than uploads
        throw TooLarge("request body too large (JSON bodies up to " + std::to_string(limit) + " bytes)");
    if (req.body.empty()) return json::object();
    json j = json::parse(req.body);  // json::parse_error -> 400 "malformed JSON"
    if (!j.is_object()) throw InputError("the request body must be a JSON object");
    return j;
}

static AccessOptions access_options(const ServerOptions& o) {
    AccessOptions a;
    a.write_token = o.write_token;
    a.read_only = o.read_only;
    a.allow_origins = o.allow_origins;
    a.listen_host = o.host;
    return a;
}

App::App(ServerOptions options)
    : opt_(std::move(options)),
      access_(access_options(opt_)),
      limits_({opt_.client_rps, opt_.client_burst, opt_.client_jobs}),
      store_(opt_.store_dir, opt_.read_only),
      quota_(store_, {opt_.store_max_bytes, opt_.uploads_max},
             [this](const std::string& kind, const std::string& id) { forget_artifact(kind, id); }),
      datasets_(opt_.data_dir, store_, &quota_),
      started_(std::chrono::steady_clock::now()),
      jobs_(opt_.workers, opt_.max_queued_jobs) {
    if (!opt_.mpi.empty()) mpi_ = make_mpi_launcher(opt_.mpi, opt_.mograph, this_executable());
    // A graph is visible only with its summary (written last); parts of a build that was killed
    // before the summary are removed, so a rebuild starts clean. (A read-only server leaves
    // them: they stay invisible.)
    std::set<std::string> committed;
    for (const auto& name : store_.list("graphs"))
        if (name.size() == 21 && name.substr(16) == ".json") committed.insert(name.substr(0, 16));
    if (!opt_.read_only)
        for (const auto& name : store_.list("graphs"))
            if (!committed.count(name.substr(0, 16))) store_.remove("graphs", name);
    quota_.rebuild();
}

// The quota removed an artifact: nothing may still point at it.
void App::forget_artifact(const std::string& kind, const std::string& id) {
    if (kind == "graphs") {
        std::lock_guard<std::mutex> lock(cache_mutex_);
        summary_cache_.erase(id);
        graph_cache_.remove_if([&](const auto& entry) { return entry.first == id; });
    }
    if (kind != "motions") jobs_.forget(id);
}

App::~App() = default;

// What the default configuration (anyone may write, no limits) does not need to say: the
// fields appear only when set, so its reply stays as it was.
static void add_settings(json& h, const AccessControl& access, const ClientLimits& limits, const Quota& quota) {
    if (std::string(access.writes()) != "open") h["writes"] = access.writes();  // "token" | "read-only"
    if (quota.active()) {
        const json q = quota.status();
        for (auto it = q.begin(); it != q.end(); ++it) h["store"][it.key()] = *it;
    }
    if (limits.active())
        h["limits"] = {{"requests_per_second", limits.options().rate}, {"burst", limits.options().burst},
                       {"jobs_per_client", limits.options().jobs}, {"refused_requests", limits.refused_requests()},
                       {"refused_jobs", limits.refused_jobs()}};
}

json App::health() const {
    json h = health_counters();
    add_settings(h, access_, limits_, quota_);
    return h;
}

json App::health_counters() const {
    auto uptime = std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count();
    return {{"status", "ok"},
            {"graph_format_version", MotionGraph::kFormatVersion},
            {"artifact_version", kArtifactVersion},
            {"workers", jobs_.workers()},
            {"builds_started", uint64_t(graph_builds_ + policy_trains_)},
            {"graph_builds", uint64_t(graph_builds_)},
            {"grid_passes", grid_passes()},  // the core's count in this process: one per graph build
            {"policy_trains", uint64_t(policy_trains_)},
            {"jobs", {{"queued", jobs_.queued()}, {"started", jobs_.started()},
                      {"succeeded", jobs_.succeeded()}, {"failed", jobs_.failed()}}},
            {"store", {{"artifacts", store_.artifact_count()}, {"stray_files_removed", store_.stray_files_removed()}}},
            {"requests", uint64_t(requests_)},
            {"uptime_seconds", uptime}};
}

void App::answer_job(const httplib::Request& req, httplib::Response& res, const std::string& id, const std::string& kind,
                     const std::string& url, bool stored, const std::vector<std::string>& deprecated,
                     Quota::Pin pin, std::function<void(Job&)> work) {
    if (stored) {
        json out = {{"id", id}, {"state", "done"}, {"url", url}};
        if (!deprecated.empty()) out["deprecated"] = deprecated;
        send_json(res, 200, out);
        return;
    }
    // A new job counts against its client and needs room; joining a running one does not.
    ClientLimits::JobSlot slot;
    auto running = jobs_.find(id);
    if (!running || running->state() == JobState::Failed) {
        quota_.check_room(kind == "graph" ? "graphs" : "policies");
        slot = limits_.take_job_slot(req.remote_addr);
    }
    auto sub = jobs_.submit(id, kind, url, [slot, pin, work = std::move(work)](Job& job) { work(job); });
    if (!sub.job) {
        send_error(res, 503, "too many builds are waiting; retry later");
        return;
    }
    json st = sub.job->status_json();
    std::string status_url = "/api/jobs/" + id;
    json out = {{"id", id}, {"state", st["state"]}, {"url", url}, {"status_url", status_url}};
    if (!deprecated.empty()) out["deprecated"] = deprecated;  // old parameter names, still read
    res.set_header("Location", status_url);
    send_json(res, st["state"] == "done" ? 200 : 202, out);
}

void App::post_motion(const httplib::Request& req, httplib::Response& res) {
    if (!req.has_param("name") || req.get_param_value("name").empty())
        throw InputError("POST /api/motions needs ?name=<file name> (its extension picks the format)");
    if (req.body.empty()) throw ParseError(req.get_param_value("name"), 0, "empty file");
    auto r = datasets_.upload(req.get_param_value("name"), req.body, req.get_param_value("skeleton"));
    quota_.touch("motions", r.id.substr(7));
    send_json(res, r.created ? 201 : 200, r.info);
}

void App::post_graph(const httplib::Request& req, httplib::Response& res) {
    json body = parse_body(req, opt_.max_json);
    for (auto it = body.begin(); it != body.end(); ++it)
        if (it.key() != "datasets" && it.key() != "params") throw InputError("unknown field '" + it.key() + "' (expected datasets, params)");
    if (!body.contains("datasets") || !body["datasets"].is_array() || body["datasets"].empty() || body["datasets"].size() > 256)
        throw InputError("'datasets' must be a list of 1 to 256 dataset ids (GET /api/datasets)");
    std::vector<std::string> ids;
    for (const auto& d : body["datasets"]) {
        if (!d.is_string()) throw InputError("'datasets' must hold dataset id strings");
        ids.push_back(d.get<std::string>());
    }
    const Normalized normalized = normalize_graph_params(body.value("params", json::object()));
    const json& params = normalized.value;
    // The uploads it is built from stay while the job waits and runs (and count as used).
    std::vector<ArtifactRef> uploads;
    for (const auto& d : ids)
        if (d.rfind("upload:", 0) == 0) uploads.push_back({"motions", d.substr(7)}), quota_.touch("motions", d.substr(7));
    Quota::Pin pin = quota_.pin(uploads);
    // Content id: what the graph is made of (bytes via their hashes, params, format versions).
    Hasher h;
    h.text("mograph-graph").value(kArtifactVersion).value(MotionGraph::kFormatVersion).text(dump_json(params));
    for (const auto& d : ids) h.text(datasets_.content_hash(d));
    std::string id = h.hex();
    bool stored = store_.has("graphs", id + ".json");
    if (stored) quota_.touch("graphs", id);
    answer_job(req, res, id, "graph", "/api/graphs/" + id, stored, normalized.deprecated, pin,
               [this, id, ids, params](Job& job) { build_graph(job, id, ids, params); });
}

// A graph job: build the files, then store them in order, the summary (the commit marker) last.
void App::build_graph(Job& job, const std::string& id, const std::vector<std::string>& ids, const json& params) {
    if (store_.has("graphs", id + ".json")) return;  // built by an earlier attempt or process
    ++graph_builds_;
    std::vector<DatasetInput> inputs;
    for (const auto& d : ids) inputs.push_back(datasets_.resolve(d));
    const std::vector<GraphDataset> datasets = graph_datasets(std::move(inputs));
    const Progress progress = [&job](const std::string& s, double f) { job.progress(s, f); };
    auto files = mpi_ ? build_graph_with_mpi(*mpi_, store_, datasets, params, kGridImageSize, progress,
                                             [&job] { return job.cancelled(); })
                      : build_graph_in_process(datasets, params, progress);
    uint64_t total = 0;
    for (const auto& f : files) total += f.bytes.size();
    Quota::Reservation room = quota_.reserve({"graphs", id}, total + 512);  // + the urls the summary gets
    for (size_t i = 0; i < files.size(); ++i) {
        if (i + 1 == files.size() && opt_.debug_build_delay_ms > 0) {
            // Test hook: a window in which the process can be killed with some files written
            // and the commit marker not yet.
            job.progress("storing", 0.5);
            std::this_thread::sleep_for(std::chrono::milliseconds(opt_.debug_build_delay_ms));
        }
        if (files[i].suffix == "json") {  // the summary names itself and its parts
            json s = json::parse(files[i].bytes);
            s["id"] = id;
            std::string base = "/api/graphs/" + id;
            s["urls"] = {{"summary", base}, {"grid", base + "/grid.png"}, {"grid_distances", base + "/grid.f32"},
                         {"motion", base + "/motion?clip=0"}, {"graph", base + "/graph"}, {"policies", base + "/policies"}};
            files[i].bytes = dump_json(s);
        }
        store_.write("graphs", id + "." + files[i].suffix, files[i].bytes);
    }
    room.commit();
}

std::string App::graph_summary(const std::string& id) {
    {
        std::lock_guard<std::mutex> lock(cache_mutex_);
        auto it = summary_cache_.find(id);
        if (it != summary_cache_.end()) return it->second;
    }
    auto s = store_.read("graphs", id + ".json");
    if (!s) return "";
    std::lock_guard<std::mutex> lock(cache_mutex_);
    if (summary_cache_.size() > 256) summary_cache_.clear();  // bounded; rereading is cheap
    summary_cache_[id] = *s;
    return *s;
}

std::shared_ptr<const MotionGraph> App::loaded_graph(const std::string& id) {
    {
        std::lock_guard<std::mutex> lock(cache_mutex_);
        for (const auto& [gid, g] : graph_cache_)
            if (gid == id) return g;
    }
    auto bytes = store_.read("graphs", id + ".graph");
    if (!bytes) throw NotFound("graph " + id + " is not stored");
    auto g = load_graph_file(*bytes);
    std::lock_guard<std::mutex> lock(cache_mutex_);
    graph_cache_.emplace_front(id, g);
    if (graph_cache_.size() > 4) graph_cache_.pop_back();  // decoded graphs hold every clip: keep few
    return g;
}

// Immutable content-addressed bytes: cache forever, revalidate by id.
static bool not_modified(const httplib::Request& req, httplib::Response& res, const std::string& etag) {
    res.set_header("ETag", etag);
    res.set_header("Cache-Control", "public, max-age=31536000, immutable");
    if (req.get_header_value("If-None-Match") == etag) {
        res.status = 304;
        return true;
    }
    return false;
}

void App::get_graph(const httplib::Request& req, httplib::Response& res, const std::string& part) {
    std::string id = req.matches[1];
    std::string summary = graph_summary(id);
    if (summary.empty()) {
        if (auto job = jobs_.find(id)) {
            json st = job->status_json();
            if (st["state"] == "failed") return send_error(res, job->error_status(), "the build of graph " + id + " failed: " + st["error"].get<std::string>());
            st["status_url"] = "/api/jobs/" + id;
            return send_json(res, 202, st);
        }
        throw NotFound("unknown graph '" + id + "'");
    }
    quota_.touch("graphs", id);
    std::string etag = "\"" + id + (part.empty() ? "" : "-" + part) + "\"";
    if (part.empty()) {
        if (not_modified(req, res, etag)) return;
        res.status = 200;
        res.set_content(summary, kJson);
        return;
    }
    std::string name, type;
    if (part == "grid.png") {
        name = id + ".png", type = "image/png";
    } else if (part == "grid.f32") {  // per-pixel block minima of the picture, little-endian float32
        name = id + ".grid.f32", type = "application/octet-stream";
    } else if (part == "graph") {  // the whole graph, clips included (graph_io binary)
        name = id + ".graph", type = "application/octet-stream";
    } else {  // motion
        int clips = json::parse(summary).value("clip_count", 0);
        std::string c = req.has_param("clip") ? req.get_param_value("clip") : "0";
        if (c.empty() || c.size() > 6 || c.find_first_not_of("0123456789") != std::string::npos || std::stoi(c) >= clips)
            throw InputError("clip must be a number from 0 to " + std::to_string(clips - 1));
        name = id + ".clip" + c + ".mgvf", type = "application/octet-stream";
        etag = "\"" + id + "-clip" + c + "\"";
    }
    if (not_modified(req, res, etag)) return;
    auto bytes = store_.read("graphs", name);
    if (!bytes) throw NotFound("graph " + id + " has no " + part);
    res.status = 200;
    res.set_content(std::move(*bytes), type.c_str());
}

void App::post_policy(const httplib::Request& req, httplib::Response& res) {
    std::string graph = req.matches[1];
    json body = parse_body(req, opt_.max_json);
    Quota::Pin pin = quota_.pin({{"graphs", graph}});  // the graph stays while its training waits and runs
    if (!store_.has("graphs", graph + ".json")) {
        if (auto job = jobs_.find(graph); job && job->state() != JobState::Failed)
            return send_error(res, 409, "graph " + graph + " is still being built (GET /api/jobs/" + graph + ")");
        throw NotFound("unknown graph '" + graph + "'");
    }
    const Normalized normalized = normalize_policy_spec(body);
    const json& spec = normalized.value;
    Hasher h;
    h.text("mograph-policy").value(kArtifactVersion).text(graph).text(dump_json(spec));
    std::string id = h.hex();
    bool stored = store_.has("policies", id + ".json");
    quota_.touch("graphs", graph);
    if (stored) quota_.touch("policies", id);
    answer_job(req, res, id, "policy", "/api/policies/" + id, stored, normalized.deprecated, pin, [this, id, graph, spec](Job& job) {
        if (store_.has("policies", id + ".json")) return;
        ++policy_trains_;
        auto graph_bytes = store_.read("graphs", graph + ".graph");
        if (!graph_bytes) throw InputError("graph " + graph + " has no stored graph file");
        std::string policy = train_policy_file(*graph_bytes, spec, [&job](const std::string& s, double f) { job.progress(s, f); });
        json p = json::parse(policy);
        p["id"] = id;
        p["graph"] = graph;
        p["request"] = spec;
        if (opt_.debug_build_delay_ms > 0) std::this_thread::sleep_for(std::chrono::milliseconds(opt_.debug_build_delay_ms));
        std::string bytes = dump_json(p);
        Quota::Reservation room = quota_.reserve({"policies", id}, bytes.size());
        store_.write("policies", id + ".json", bytes);
        room.commit({"graphs", graph});
    });
}

void App::get_policy(const httplib::Request& req, httplib::Response& res) {
    std::string id = req.matches[1];
    auto p = store_.read("policies", id + ".json");
    if (!p) {
        if (auto job = jobs_.find(id)) {
            json st = job->status_json();
            if (st["state"] == "failed") return send_error(res, job->error_status(), "training policy " + id + " failed: " + st["error"].get<std::string>());
            st["status_url"] = "/api/jobs/" + id;
            return send_json(res, 202, st);
        }
        throw NotFound("unknown policy '" + id + "'");
    }
    quota_.touch("policies", id);
    if (not_modified(req, res, "\"" + id + "\"")) return;
    res.status = 200;
    res.set_content(std::move(*p), kJson);
}

void App::get_rollout(const httplib::Request& req, httplib::Response& res) {
    std::string id = req.matches[1];
    auto p = store_.read("policies", id + ".json");
    if (!p) throw NotFound("unknown policy '" + id + "'");
    if (!req.has_param("schedule") || req.get_param_value("schedule").empty())
        throw InputError("rollout needs ?schedule=<steps>:<direction>,... e.g. 50:+x,50:+z");
    std::string schedule = req.get_param_value("schedule");
    uint64_t seed = 1;
    if (req.has_param("seed")) {
        std::string s = req.get_param_value("seed");
        if (s.empty() || s.size() > 19 || s.find_first_not_of("0123456789") != std::string::npos)
            throw InputError("seed must be a non-negative whole number");
        seed = std::stoull(s);
    }
    std::string format = req.has_param("format") ? req.get_param_value("format") : "json";
    if (format != "json" && format != "frames") throw InputError("format must be json or frames");
    std::string graph = json::parse(*p).at("graph").get<std::string>();
    quota_.touch("policies", id);
    quota_.touch("graphs", graph);
    std::string out = rollout_policy(*loaded_graph(graph), *p, schedule, seed, format == "frames");
    res.status = 200;
    res.set_content(std::move(out), format == "frames" ? "application/octet-stream" : kJson);
}

void App::get_job(const httplib::Request& req, httplib::Response& res) {
    std::string id = req.matches[1];
    if (auto job = jobs_.find(id)) return send_json(res, 200, job->status_json());
    // Finished in an earlier run of the server (or forgotten): the store knows.
    if (store_.has("graphs", id + ".json"))
        return send_json(res, 200, {{"id", id}, {"kind", "graph"}, {"state", "done"}, {"progress", 1.0}, {"result", "/api/graphs/" + id}});
    if (store_.has("policies", id + ".json"))
        return send_json(res, 200, {{"id", id}, {"kind", "policy"}, {"state", "done"}, {"progress", 1.0}, {"result", "/api/policies/" + id}});
    throw NotFound("unknown job '" + id + "'");
}

static bool is_write(const httplib::Request& req) {
    return req.method != "GET" && req.method != "HEAD" && req.method != "OPTIONS";
}

static void allow_cors(httplib::Response& res, const std::string& origin) {
    res.set_header("Access-Control-Allow-Origin", origin);
    res.set_header("Access-Control-Expose-Headers", "Location, Retry-After, WWW-Authenticate");
    res.set_header("Vary", "Origin");
}

bool App::admit(const httplib::Request& req, httplib::Response& res) {
    try {
        limits_.admit_request(req.remote_addr);
        std::string foreign = access_.allowed_foreign_origin(req);
        if (!foreign.empty()) allow_cors(res, foreign);
        // Writes are checked before their body is read: a refused upload costs no memory.
        if (is_write(req) && (req.path == "/api" || req.path.rfind("/api/", 0) == 0))
            access_.check_write(req, req.path == "/api/motions");
        return true;
    } catch (const HttpError& e) {
        send_error(res, e);
        return false;
    }
}

// A CORS preflight: only the origins of --allow-origin may go on to write (same-origin pages
// never ask).
void App::preflight(const httplib::Request& req, httplib::Response& res) {
    std::string foreign = access_.allowed_foreign_origin(req);
    if (foreign.empty())
        throw HttpError(403, "cross-origin request refused: " +
                             (req.has_header("Origin") ? "a page from " + req.get_header_value("Origin") : std::string("a request without Origin")) +
                             " may not call this server (start it with --allow-origin ORIGIN to allow one)");
    allow_cors(res, foreign);
    res.set_header("Access-Control-Allow-Methods", "GET, POST");
    res.set_header("Access-Control-Allow-Headers", "Authorization, Content-Type");
    res.set_header("Access-Control-Max-Age", "600");
    res.status = 204;
}

void App::install(httplib::Server& srv) {
    const std::string hex = kHexId;
    srv.Get("/api/health", guarded([this](const httplib::Request&, httplib::Response& res) { send_json(res, 200, health()); }));
    srv.Get("/api/datasets", guarded([this](const httplib::Request&, httplib::Response& res) { send_json(res, 200, datasets_.list_json()); }));
    srv.Post("/api/motions", guarded([this](const httplib::Request& q, httplib::Response& r) { post_motion(q, r); }));
    srv.Post("/api/graphs", guarded([this](const httplib::Request& q, httplib::Response& r) { post_graph(q, r); }));
    srv.Get("/api/graphs/" + hex, guarded([this](const httplib::Request& q, httplib::Response& r) { get_graph(q, r, ""); }));
    const std::pair<std::string, std::string> parts[] = {
        {"grid.png", "grid\\.png"}, {"grid.f32", "grid\\.f32"}, {"motion", "motion"}, {"graph", "graph"}};
    for (const auto& p : parts) {
        const std::string part = p.first;
        srv.Get("/api/graphs/" + hex + "/" + p.second, guarded([this, part](const httplib::Request& q, httplib::Response& r) { get_graph(q, r, part); }));
    }
    srv.Post("/api/graphs/" + hex + "/policies", guarded([this](const httplib::Request& q, httplib::Response& r) { post_policy(q, r); }));
    srv.Get("/api/policies/" + hex, guarded([this](const httplib::Request& q, httplib::Response& r) { get_policy(q, r); }));
    srv.Get("/api/policies/" + hex + "/rollout", guarded([this](const httplib::Request& q, httplib::Response& r) { get_rollout(q, r); }));
    srv.Get("/api/jobs/" + hex, guarded([this](const httplib::Request& q, httplib::Response& r) { get_job(q, r); }));
    // Everything else: the web app, or a JSON 404.
    srv.Get(".*", guarded([this](const httplib::Request& req, httplib::Response& res) {
        if (req.path == "/api" || req.path.rfind("/api/", 0) == 0) throw NotFound("no API route " + req.path);
        if (opt_.web_dir.empty() || !serve_static(opt_.web_dir, req, res)) throw NotFound("not found: " + req.path);
    }));

    srv.Options(".*", guarded([this](const httplib::Request& q, httplib::Response& r) { preflight(q, r); }));

    srv.set_pre_routing_handler([this](const httplib::Request& req, httplib::Response& res) {
        ++requests_;
        return admit(req, res) ? httplib::Server::HandlerResponse::Unhandled : httplib::Server::HandlerResponse::Handled;
    });
    // Errors httplib answers itself (413 over the payload limit, 404 for unrouted methods, 400
    // for broken requests) get a JSON body too.
    srv.set_error_handler(httplib::Server::HandlerWithResponse([this](const httplib::Request&, httplib::Response& res) {
        if (!res.body.empty()) return httplib::Server::HandlerResponse::Unhandled;
        std::string msg = status_sentence(res.status);
        if (res.status == 413) msg += " (uploads up to " + std::to_string(opt_.max_upload) + " bytes, JSON bodies up to " + std::to_string(opt_.max_json) + ")";
        send_error(res, res.status, msg);
        return httplib::Server::HandlerResponse::Handled;
    }));
}

// ---- HttpServer --------------------------------------------------------------------------------

static ConnectionOptions connection_options(const ServerOptions& o) {
    ConnectionOptions c;
    c.threads = std::max(2, o.http_threads);
    c.max_connections = o.max_connections;
    c.header_timeout = o.header_timeout;
    return c;
}

HttpServer::HttpServer(ServerOptions options)
    : app_(std::make_unique<App>(std::move(options))), srv_(std::make_unique<RequestServer>()) {
    const ServerOptions& o = app_->options();
    srv_->set_payload_max_length(size_t(o.max_upload));
    srv_->set_default_headers({{"Cross-Origin-Opener-Policy", "same-origin"},     // crossOriginIsolated:
                               {"Cross-Origin-Embedder-Policy", "require-corp"},  // wasm threads
                               {"Cross-Origin-Resource-Policy", "same-origin"},
                               {"X-Content-Type-Options", "nosniff"}});
    app_->install(*srv_);
    // Connections, keep-alive, TCP_NODELAY and timeouts are the loop's (connections.hpp), not httplib's.
    loop_ = std::make_unique<ConnectionLoop>(*srv_, connection_options(o));
}

HttpServer::~HttpServer() { stop(); }

int HttpServer::start() {
    const ServerOptions& o = app_->options();
    port_ = loop_->bind(o.host, o.port);
    thread_ = std::thread([this] { loop_->run(); });
    return port_;
}

void HttpServer::run() {
    const ServerOptions& o = app_->options();
    port_ = loop_->bind(o.host, o.port);
    std::printf("serving on http://%s:%d/\n", o.host.c_str(), port_);
    std::fflush(stdout);
    loop_->run();
}

void HttpServer::stop() {
    if (loop_) loop_->stop();
    if (thread_.joinable()) thread_.join();
}

}  // namespace mograph::server
