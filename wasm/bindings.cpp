// embind bindings: a thin JavaScript face of mograph::Session (core/include/mograph/session.hpp).
// Structured results are JSON strings; frames come back as typed arrays (copies, so they survive
// memory growth). Every call catches core errors and returns {error: "..."} instead, so the page
// can show the sentence and keep working.
#include <emscripten/bind.h>
#include <emscripten/val.h>

#include <cmath>
#include <exception>
#include <string>
#include <vector>

#include "mograph/json_text.hpp"
#include "mograph/error.hpp"
#include "mograph/grid_digest.hpp"
#include "mograph/grid_image.hpp"
#include "mograph/params_json.hpp"
#include "mograph/session.hpp"

using emscripten::val;
using nlohmann::json;

namespace {

template <class T> val typed_copy(const char* type, const std::vector<T>& v) {
    return val::global(type).new_(emscripten::typed_memory_view(v.size(), v.data()));
}

val error_val(const std::string& message) {
    val o = val::object();
    o.set("error", message);
    return o;
}

val frames_val(const mograph::ViewerFrames& f) {
    val o = val::object();
    o.set("joints", f.joints);
    o.set("frames", f.frames);
    o.set("fps", f.fps);
    o.set("markers", f.markers);
    o.set("parents", typed_copy("Int32Array", f.parents));
    o.set("xyz", typed_copy("Float32Array", f.xyz));
    val names = val::array();
    for (const auto& n : f.names) names.call<void>("push", n);
    o.set("names", names);
    return o;
}

// Runs f, turning any exception into {error}.
template <class F> val guarded(F&& f) {
    try {
        return f();
    } catch (const std::exception& e) {
        return error_val(e.what());
    } catch (...) {
        return error_val("unknown error");
    }
}

val json_val(const json& j) {  // parsed by JSON.parse on the JS side: cheap and exact
    return val::global("JSON").call<val>("parse", mograph::dump_json(j));
}

// progress: a JS function (stage, fraction), called synchronously from the core, or null.
mograph::Progress js_progress(const val& progress) {
    if (progress.typeOf().as<std::string>() != "function") return {};
    return [&progress](const std::string& stage, double f) { progress(stage, f); };
}

class JsSession {
public:
    val loadWalker() { return guarded([&] { return json_val({{"motions", s_.load_walker()}}); }); }

    // addFile(name, Uint8Array) stages a file; loadStaged() loads all staged files at once (an
    // ASF must come before its AMCs) and clears the stage, also on error.
    void addFile(const std::string& name, const std::string& bytes) { staged_.push_back({name, bytes}); }
    val loadStaged(const std::string& options_json) {
        std::vector<mograph::NamedBytes> files;
        files.swap(staged_);
        return guarded([&] {
            const mograph::LoadOptions o = mograph::load_options_from_json(parse(options_json));
            return json_val({{"motions", s_.load_files(files, o)}});
        });
    }
    // addMotion(layoutJson, rootPosition Float64Array(frames*3), rotation Float64Array(frames*joints*4,
    // x y z w)) stages a motion the page sampled from a glTF/FBX clip with three.js (anim-motion.js:
    // {name, format, unit, unitScale, fps, joints: [{name, parent, offset, endSite}]});
    // loadStagedMotions() makes them the session's motions and clears the stage, also on error.
    void addMotion(const std::string& layout, val root, val rotation) {
        staged_motions_.push_back({layout, emscripten::convertJSArrayToNumberVector<double>(root),
                                   emscripten::convertJSArrayToNumberVector<double>(rotation)});
    }
    val loadStagedMotions() {
        std::vector<StagedMotion> staged;
        staged.swap(staged_motions_);
        return guarded([&] {
            std::vector<mograph::Motion> motions;
            for (const StagedMotion& sm : staged) motions.push_back(motion_from_layout(sm));
            return json_val({{"motions", s_.load_motions(std::move(motions))}});
        });
    }
    // checkFile(name, Uint8Array): what the core's own reader (tinygltf for glTF/GLB) makes of a
    // file, without touching the session: {motions: [{name, frames, fps, joints}]} or {error}
    // naming the file and field. The page asks it before trusting three.js's loaders.
    val checkFile(const std::string& name, const std::string& bytes) {
        return guarded([&] {
            json a = json::array();
            for (const mograph::Motion& m : mograph::load_motions_from_bytes({{name, bytes}}))
                a.push_back({{"name", m.name}, {"frames", m.frames()}, {"fps", m.fps}, {"joints", m.joints()}});
            return json_val({{"motions", a}});
        });
    }
    val motions() { return guarded([&] { return json_val(s_.motions_json()); }); }
    val motionFrames(int i) { return guarded([&] { return frames_val(s_.motion_frames(i)); }); }

    // ---- graph ----
    // progress: a JS function (stage, fraction) or null; called synchronously from the build.
    val buildGraph(const std::string& params, val progress) {
        return guarded([&] {
            const mograph::Progress p = js_progress(progress);
            return json_val(s_.build_graph(parse(params), p));
        });
    }
    // The same build, its summary without nodes and edges plus "columns": those as typed arrays
    // (params_json.hpp's GraphColumns; web/graph-columns.js makes the summary's objects again).
    // What the worker calls: the page's first build spent a sixth of its time on their JSON.
    val buildGraphColumns(const std::string& params, val progress) {
        return guarded([&] {
            const mograph::Progress p = js_progress(progress);
            val o = json_val(s_.build_graph(parse(params), p, 512, /*elements=*/false));
            const mograph::GraphColumns c = s_.graph_columns();
            val cols = val::object();
            for (const auto& [name, v] : {std::pair{"node_clip", &c.node_clip}, {"node_frame", &c.node_frame},
                                          {"from", &c.from}, {"to", &c.to}, {"kind", &c.kind}, {"clip_a", &c.clip_a},
                                          {"a_first", &c.a_first}, {"a_last", &c.a_last}, {"clip_b", &c.clip_b},
                                          {"b_first", &c.b_first}, {"b_last", &c.b_last}, {"frames", &c.frames}})
                cols.set(name, typed_copy("Int32Array", *v));
            for (const auto& [name, v] : {std::pair{"duration", &c.duration}, {"dx", &c.dx}, {"dz", &c.dz},
                                          {"dyaw", &c.dyaw}, {"distance", &c.distance}})
                cols.set(name, typed_copy("Float64Array", *v));
            o.set("columns", cols);
            return o;
        });
    }
    // The picture the last buildGraph painted from its own grid pass: grid_json's fields plus
    // png (Uint8Array) and distances (Float32Array, per pixel: its block's minimum).
    val gridImage() {
        return guarded([&] {
            const mograph::GridImage& g = s_.grid_image();
            val o = json_val(mograph::grid_json(g));
            const std::string png = mograph::encode_png(g);
            o.set("png", typed_copy("Uint8Array", std::vector<uint8_t>(png.begin(), png.end())));
            o.set("distances", typed_copy("Float32Array", g.distance));
            return o;
        });
    }
    // The same picture with its colours as raw RGB (Uint8Array, height x width x 3, top row first)
    // instead of PNG bytes: what the page draws, without deflating a PNG here and inflating it
    // there (a fifth of the page's first build, run by V8's baseline code).
    val gridPixels() {
        return guarded([&] {
            const mograph::GridImage& g = s_.grid_image();
            val o = json_val(mograph::grid_json(g));
            o.set("rgb", typed_copy("Uint8Array", g.rgb));
            o.set("distances", typed_copy("Float32Array", g.distance));
            return o;
        });
    }
    // Grid and transition fingerprints of the loaded motions (core/grid_digest.hpp), to compare
    // with the native build and to time the grid; request {threads, tiles, graph, repeat, walker_frames}.
    val gridDigest(const std::string& request) {
        return guarded([&] {
            std::vector<mograph::Motion> m;
            for (int i = 0; i < s_.motion_count(); ++i) m.push_back(s_.motion(i));
            return json_val(mograph::grid_digest_json(m, parse(request)));
        });
    }
    val graphSummary() { return guarded([&] { return json_val(s_.graph_summary()); }); }
    val graphJson() { return guarded([&] { return val(s_.graph_json()); }); }
    val loadGraph(const std::string& bytes, const std::string& name) {
        return guarded([&] { return json_val(s_.load_graph(bytes, name)); });
    }

    // ---- learning ----
    val startTraining(const std::string& spec) {
        return guarded([&] { return json_val(s_.start_training(parse(spec))); });
    }
    // train_chunk's fields, made here from plain data rather than through json: the threaded
    // module's exceptions are JavaScript ones, and every json value cost a call out and back.
    val trainChunk(int n) {
        return guarded([&] {
            const mograph::Session::Chunk c = s_.train_some(n);
            val o = val::object();
            o.set("done", double(c.done));
            o.set("total", double(c.total));
            o.set("finished", c.finished);
            o.set("steps", double(c.steps));
            o.set("returns", val::global("Array").call<val>("from", typed_copy("Float64Array", c.returns)));
            return o;
        });
    }
    std::string qHash() { return s_.q_hash(); }
    val loadPolicy(const std::string& policy) {
        return guarded([&] { return json_val(s_.load_policy(parse(policy))); });
    }
    val valueIteration() { return guarded([&] { return json_val(s_.value_iteration()); }); }

    // ---- replay, export, steering ----
    val rollout(const std::string& schedule, double seed) {
        return guarded([&] { return replay_val(s_.rollout(schedule, uint64_t(seed))); });
    }
    val exportBvh() { return guarded([&] { return val(s_.export_bvh()); }); }
    // The last rollout as a GLB (Uint8Array), written by the CLI's export-gltf writer.
    val exportGlb(bool body) {
        return guarded([&] {
            const std::string glb = s_.export_glb(body);
            return typed_copy("Uint8Array", std::vector<uint8_t>(glb.begin(), glb.end()));
        });
    }
    val steerReset() {
        return guarded([&] { s_.steer_reset(); return val(true); });
    }
    val steerStep(double angle) { return guarded([&] { return replay_val(s_.steer_step(angle)); }); }
    // "first" | "last": a training episode as motion, in the replay's shape.
    val trainingEpisode(const std::string& which) { return guarded([&] { return replay_val(s_.training_episode(which)); }); }

    // ---- looking inside ----
    val nodeQ(int node, const std::string& context) {
        return guarded([&] { return json_val(s_.node_q(node, parse(context))); });
    }
    val transitionPreview(int clip_a, int frame_a, int clip_b, int frame_b, int block) {
        return guarded([&] {
            const mograph::Session::Preview p = s_.transition_preview(clip_a, frame_a, clip_b, frame_b, block);
            val o = val::object();
            o.set("windowA", frames_val(p.window_a));
            o.set("windowB", frames_val(p.window_b));
            o.set("blended", frames_val(p.blended));
            o.set("info", json_val(p.info));
            return o;
        });
    }
    // progress: a JS function (stage, fraction) or null, called synchronously during the run.
    val runExperiments(const std::string& options, val progress) {
        return guarded([&] {
            const mograph::Progress p = js_progress(progress);
            return json_val(s_.run_experiments(parse(options), p));
        });
    }

private:
    struct StagedMotion {
        std::string layout;
        std::vector<double> root, rotation;
    };
    // The page's layout as a Motion; Session::load_motions checks its shape.
    static mograph::Motion motion_from_layout(const StagedMotion& sm) {
        const json l = parse(sm.layout);
        mograph::Motion m;
        try {
            m.name = l.at("name").get<std::string>();
            m.format = l.value("format", "gltf");
            m.unit = l.value("unit", "m");
            m.unit_scale = l.value("unitScale", 1.0);
            m.fps = l.at("fps").get<double>();
            for (const json& j : l.at("joints")) {
                mograph::Joint J;
                J.name = j.at("name").get<std::string>();
                J.parent = j.at("parent").get<int>();
                const auto o = j.at("offset").get<std::vector<double>>();
                if (o.size() != 3) throw mograph::InputError("joint '" + J.name + "': offset is not 3 numbers");
                J.offset = mograph::Vec3(o[0], o[1], o[2]);
                J.end_site = j.value("endSite", false);
                m.skeleton.joints.push_back(std::move(J));
            }
        } catch (const json::exception& e) {
            throw mograph::InputError("motion layout from the page: " + std::string(e.what()));
        }
        const size_t J = m.skeleton.joints.size(), F = sm.root.size() / 3;
        if (sm.root.size() != F * 3 || sm.rotation.size() != F * J * 4)
            throw mograph::InputError("motion '" + m.name + "': " + std::to_string(sm.root.size()) + " root values and " +
                                      std::to_string(sm.rotation.size()) + " rotation values do not fit " + std::to_string(J) + " joints");
        for (size_t f = 0; f < F; ++f) m.root_position.emplace_back(sm.root[3 * f], sm.root[3 * f + 1], sm.root[3 * f + 2]);
        for (size_t i = 0; i < F * J; ++i)  // Eigen's constructor takes (w, x, y, z)
            m.rotation.emplace_back(sm.rotation[4 * i + 3], sm.rotation[4 * i], sm.rotation[4 * i + 1], sm.rotation[4 * i + 2]);
        return m;
    }

    static val replay_val(const mograph::Session::Replay& r) {
        val o = val::object();
        o.set("frames", frames_val(r.frames));
        o.set("trajectory", typed_copy("Float32Array", r.trajectory));
        o.set("edge", typed_copy("Int32Array", r.edge));
        o.set("target", typed_copy("Float32Array", r.target));
        o.set("segment", typed_copy("Int32Array", r.segment));
        val labels = val::array();
        for (const auto& l : r.labels) labels.call<void>("push", l);
        o.set("labels", labels);
        o.set("angles", typed_copy("Float64Array", r.angles));
        o.set("metrics", json_val(r.metrics));
        o.set("meanReward", r.mean_reward);
        o.set("steps", r.steps);
        return o;
    }

    static json parse(const std::string& text) {
        try {
            return text.empty() ? json::object() : json::parse(text);
        } catch (const json::exception& e) {
            throw mograph::InputError(std::string("malformed JSON from the page: ") + e.what());
        }
    }

    mograph::Session s_;
    std::vector<mograph::NamedBytes> staged_;
    std::vector<StagedMotion> staged_motions_;
};

// Grid passes made by this module (one per buildGraph): the page's appStatus.gridPasses.
double grid_passes_js() { return double(mograph::grid_passes()); }

}  // namespace

EMSCRIPTEN_BINDINGS(mograph) {
    emscripten::function("gridPasses", &grid_passes_js);
    emscripten::class_<JsSession>("Session")
        .constructor<>()
        .function("loadWalker", &JsSession::loadWalker)
        .function("addFile", &JsSession::addFile)
        .function("loadStaged", &JsSession::loadStaged)
        .function("addMotion", &JsSession::addMotion)
        .function("loadStagedMotions", &JsSession::loadStagedMotions)
        .function("checkFile", &JsSession::checkFile)
        .function("motions", &JsSession::motions)
        .function("motionFrames", &JsSession::motionFrames)
        .function("startTraining", &JsSession::startTraining)
        .function("trainChunk", &JsSession::trainChunk)
        .function("qHash", &JsSession::qHash)
        .function("loadPolicy", &JsSession::loadPolicy)
        .function("valueIteration", &JsSession::valueIteration)
        .function("buildGraph", &JsSession::buildGraph)
        .function("buildGraphColumns", &JsSession::buildGraphColumns)
        .function("gridImage", &JsSession::gridImage)
        .function("gridPixels", &JsSession::gridPixels)
        .function("gridDigest", &JsSession::gridDigest)
        .function("graphSummary", &JsSession::graphSummary)
        .function("graphJson", &JsSession::graphJson)
        .function("loadGraph", &JsSession::loadGraph)
        .function("rollout", &JsSession::rollout)
        .function("exportBvh", &JsSession::exportBvh)
        .function("exportGlb", &JsSession::exportGlb)
        .function("steerReset", &JsSession::steerReset)
        .function("steerStep", &JsSession::steerStep)
        .function("trainingEpisode", &JsSession::trainingEpisode)
        .function("nodeQ", &JsSession::nodeQ)
        .function("transitionPreview", &JsSession::transitionPreview)
        .function("runExperiments", &JsSession::runExperiments);
}
