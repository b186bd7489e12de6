#include "mograph/graph_files.hpp"

#include <utility>

#include "mograph/error.hpp"
#include "mograph/graph_build.hpp"
#include "mograph/graph_io.hpp"
#include "mograph/grid_image.hpp"
#include "mograph/json_text.hpp"
#include "mograph/synthetic.hpp"
#include "mograph/viewer_frames.hpp"

using nlohmann::json;

namespace mograph {

// The datasets' motions, loaded with the request's options (the walker is built in).
static std::vector<Motion> load_datasets(const std::vector<GraphDataset>& datasets, const LoadOptions& lo) {
    std::vector<Motion> clips;
    for (const auto& d : datasets) {
        if (d.walker) {
            clips.push_back(make_walker());
            continue;
        }
        for (auto& m : load_motions_from_bytes(d.files, lo)) clips.push_back(std::move(m));
    }
    if (clips.empty()) throw InputError("the datasets hold no motion");
    return clips;
}

std::vector<GraphFile> build_graph_files(const std::vector<GraphDataset>& datasets, const GraphRequest& request,
                                         int grid_size, const Progress& progress, const ShardExchange* shard,
                                         GraphBuildReport* report_out) {
    std::vector<Motion> clips = load_datasets(datasets, request.load);
    if (progress) progress("load", 1.0);
    GraphBuildReport report;
    GridPainter grid(grid_size);  // painted from the build's own grid pass
    MotionGraph g = build_motion_graph(std::move(clips), request.graph, progress, &report, &grid, shard);
    if (report_out) *report_out = report;
    if (shard && shard->shard.index != 0) return {};  // rank 0 holds the graph and the picture
    if (g.node_count() == 0 || g.edge_count() == 0)
        throw InputError("no motion graph: " + (report.message.empty() ? std::string("no transitions survived") : report.message));

    std::vector<GraphFile> files;
    for (size_t i = 0; i < g.clips.size(); ++i)  // what the 3D view plays (viewer_frames.hpp)
        files.push_back({"clip" + std::to_string(i) + ".mgvf", encode_viewer_frames(g.clips[i])});
    files.push_back({"graph", graph_to_binary(g)});
    files.push_back({"png", encode_png(grid.image())});
    const std::vector<float>& d = grid.image().distance;  // little-endian float32, row-major
    files.push_back({"grid.f32", std::string(reinterpret_cast<const char*>(d.data()), d.size() * sizeof(float))});
    json summary = graph_summary_json(g, &report, &grid.image());
    summary["request"] = graph_request_json(request);
    json ids = json::array();
    for (const auto& ds : datasets) ids.push_back(ds.id);
    summary["datasets"] = ids;
    files.push_back({"json", dump_json(summary)});  // last: the commit marker
    return files;
}

// ---- the job folder ----------------------------------------------------------------------------

static const char* const kJobFormat = "mograph-graph-job";
constexpr int kJobVersion = 1;

std::string graph_job_input(size_t dataset, size_t file) {
    return "in/" + std::to_string(dataset) + "-" + std::to_string(file);
}

json graph_job_json(const GraphJob& job) {
    json datasets = json::array();
    for (size_t d = 0; d < job.datasets.size(); ++d) {
        const GraphDataset& ds = job.datasets[d];
        json files = json::array();
        for (size_t f = 0; f < ds.files.size(); ++f) files.push_back({{"name", ds.files[f].name}, {"path", graph_job_input(d, f)}});
        datasets.push_back({{"id", ds.id}, {"walker", ds.walker}, {"files", files}});
    }
    return {{"format", kJobFormat}, {"version", kJobVersion}, {"request", graph_request_json(job.request)},
            {"grid_size", job.grid_size}, {"datasets", datasets}};
}

// j[key] of the wanted JSON type, or InputError naming the file and the field.
static const json& field(const json& j, const char* key, json::value_t type, const std::string& where,
                         const std::string& path) {
    const std::string name = path.empty() ? key : path + "." + key;
    if (!j.is_object() || !j.contains(key)) throw InputError(where + ": no field '" + name + "'");
    const json& v = j.at(key);
    const bool ok = type == json::value_t::number_integer ? v.is_number_integer() : v.type() == type;
    if (!ok) throw InputError(where + ": field '" + name + "' has the wrong type");
    return v;
}

GraphJob graph_job_from_json(const json& j, const std::string& where) {
    if (!j.is_object() || j.value("format", "") != kJobFormat)
        throw InputError(where + ": not a graph job (no \"format\": \"" + kJobFormat + "\")");
    if (field(j, "version", json::value_t::number_integer, where, "").get<int>() != kJobVersion)
        throw InputError(where + ": graph job version " + j["version"].dump() + ", this mograph reads version " +
                         std::to_string(kJobVersion));
    GraphJob job;
    job.request = graph_request_from_json(field(j, "request", json::value_t::object, where, ""));
    job.grid_size = field(j, "grid_size", json::value_t::number_integer, where, "").get<int>();
    if (job.grid_size < 1 || job.grid_size > 8192) throw InputError(where + ": field 'grid_size' must be from 1 to 8192");
    const json& datasets = field(j, "datasets", json::value_t::array, where, "");
    for (size_t d = 0; d < datasets.size(); ++d) {
        const std::string at = "datasets[" + std::to_string(d) + "]";
        GraphDataset ds;
        ds.id = field(datasets[d], "id", json::value_t::string, where, at).get<std::string>();
        ds.walker = field(datasets[d], "walker", json::value_t::boolean, where, at).get<bool>();
        const json& files = field(datasets[d], "files", json::value_t::array, where, at);
        for (size_t f = 0; f < files.size(); ++f) {
            const std::string fat = at + ".files[" + std::to_string(f) + "]";
            const std::string path = field(files[f], "path", json::value_t::string, where, fat).get<std::string>();
            if (path != graph_job_input(d, f))  // a job names only its own input files, never another path
                throw InputError(where + ": field '" + fat + ".path' must be \"" + graph_job_input(d, f) + "\"");
            ds.files.push_back({field(files[f], "name", json::value_t::string, where, fat).get<std::string>(), ""});
        }
        if (ds.walker != ds.files.empty()) throw InputError(where + ": " + at + " must be the walker or have files, not both");
        job.datasets.push_back(std::move(ds));
    }
    if (job.datasets.empty()) throw InputError(where + ": field 'datasets' is empty");
    return job;
}

json graph_job_done_json(const std::vector<GraphFile>& files) {
    json names = json::array();
    for (const auto& f : files) names.push_back(f.suffix);
    return {{"format", kJobFormat}, {"files", names}};
}

std::vector<std::string> graph_job_done_from_json(const json& j, const std::string& where) {
    std::vector<std::string> out;
    for (const json& name : field(j, "files", json::value_t::array, where, "")) {
        const std::string s = name.is_string() ? name.get<std::string>() : "";
        if (s.empty() || s[0] == '.' || s.find('/') != std::string::npos || s.find('\\') != std::string::npos)
            throw InputError(where + ": bad file name " + name.dump() + " in 'files'");
        out.push_back(s);
    }
    if (out.empty() || out.back() != "json") throw InputError(where + ": 'files' must end with the summary, \"json\"");
    return out;
}

}  // namespace mograph
