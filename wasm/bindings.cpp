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

#include "mograph/error.hpp"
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
    return val::global("JSON").call<val>("parse", j.dump());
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
    val motions() { return guarded([&] { return json_val(s_.motions_json()); }); }
    val motionFrames(int i) { return guarded([&] { return frames_val(s_.motion_frames(i)); }); }

    // ---- graph ----
    // progress: a JS function (stage, fraction) or null; called synchronously from the build.
    val buildGraph(const std::string& params, val progress) {
        return guarded([&] {
            mograph::Progress p;
            if (progress.typeOf().as<std::string>() == "function")
                p = [&progress](const std::string& stage, double f) { progress(stage, f); };
            return json_val(s_.build_graph(parse(params), p));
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
    val graphSummary() { return guarded([&] { return json_val(s_.graph_summary()); }); }
    val graphJson() { return guarded([&] { return val(s_.graph_json()); }); }
    val loadGraph(const std::string& bytes, const std::string& name) {
        return guarded([&] { return json_val(s_.load_graph(bytes, name)); });
    }

    // ---- learning ----
    val startTraining(const std::string& spec) {
        return guarded([&] { return json_val(s_.start_training(parse(spec))); });
    }
    val trainChunk(int n) { return guarded([&] { return json_val(s_.train_chunk(n)); }); }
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
            mograph::Progress p;
            if (progress.typeOf().as<std::string>() == "function")
                p = [&progress](const std::string& stage, double f) { progress(stage, f); };
            return json_val(s_.run_experiments(parse(options), p));
        });
    }

private:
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
        .function("motions", &JsSession::motions)
        .function("motionFrames", &JsSession::motionFrames)
        .function("startTraining", &JsSession::startTraining)
        .function("trainChunk", &JsSession::trainChunk)
        .function("qHash", &JsSession::qHash)
        .function("loadPolicy", &JsSession::loadPolicy)
        .function("valueIteration", &JsSession::valueIteration)
        .function("buildGraph", &JsSession::buildGraph)
        .function("gridImage", &JsSession::gridImage)
        .function("graphSummary", &JsSession::graphSummary)
        .function("graphJson", &JsSession::graphJson)
        .function("loadGraph", &JsSession::loadGraph)
        .function("rollout", &JsSession::rollout)
        .function("exportBvh", &JsSession::exportBvh)
        .function("steerReset", &JsSession::steerReset)
        .function("steerStep", &JsSession::steerStep)
        .function("trainingEpisode", &JsSession::trainingEpisode)
        .function("nodeQ", &JsSession::nodeQ)
        .function("transitionPreview", &JsSession::transitionPreview)
        .function("runExperiments", &JsSession::runExperiments);
}
