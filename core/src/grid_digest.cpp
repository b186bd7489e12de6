#include "mograph/grid_digest.hpp"

#include <algorithm>
#include <cstring>

#include "mograph/error.hpp"
#include "mograph/graph_build.hpp"
#include "mograph/graph_io.hpp"
#include "mograph/hash.hpp"
#include "mograph/kinematics.hpp"
#include "mograph/params_json.hpp"
#include "mograph/policy.hpp"
#include "mograph/q_learning.hpp"
#include "mograph/training_spec.hpp"
#include "mograph/point_clouds.hpp"
#include "mograph/synthetic.hpp"
#include "mograph/transitions.hpp"

namespace mograph {

namespace {

std::vector<PointClouds> clouds_of(const std::vector<Motion>& clips, double fps) {
    std::vector<PointClouds> out;
    for (const Motion& m : clips) out.push_back(motion_points(m.fps == fps ? m : resample(m, fps)));
    return out;
}

std::string hash_transitions(const std::vector<Transition>& v) {
    Hasher h;
    for (const Transition& t : v) {
        for (int x : {t.clip_a, t.frame_a, t.clip_b, t.frame_b}) h.value(int32_t(x));
        for (double x : {t.distance, t.align.theta, t.align.x0, t.align.z0}) h.value(x);
    }
    return h.hex();
}

std::string hash_clouds(const std::vector<PointClouds>& clouds) {
    Hasher h;
    for (const PointClouds& c : clouds) {
        h.value(int32_t(c.frames)).value(int32_t(c.points));
        h.bytes(c.xyz.data(), sizeof(float) * c.xyz.size());
    }
    return h.hex();
}

// The graph's bytes and, when a training spec is given, the Q-table trained on it.
void digest_graph(const std::vector<Motion>& clips, const GraphParams& params, const GridDigestOptions& o,
                  GridDigest& d) {
    const MotionGraph g = build_motion_graph(clips, params);
    d.graph = Hasher().text(graph_to_binary(g)).hex();
    if (o.train.is_null()) return;
    if (g.edge_count() == 0) {  // a clip too short for any transition (09_01, 09_06): nothing to learn
        d.q_hash = "empty graph";
        return;
    }
    const TrainingSpec spec = training_spec_from_json(o.train);
    const Environment env(g, spec.env);
    QLearner learner(env, spec.schedule, spec.q);
    learner.train();
    d.q_hash = q_table_hash(learner.policy());
}

}  // namespace

GridDigest grid_digest(const std::vector<Motion>& clips_in, const GraphParams& params, const GridDigestOptions& o) {
    if (o.repeat < 1) throw InputError("grid digest: repeat must be at least 1");
    std::vector<Motion> walker;
    if (o.walker_frames > 0) {
        WalkerOptions w;
        w.fps = params.fps;
        w.seconds = (o.walker_frames - 1) / w.fps;
        walker.push_back(make_walker(w));
    }
    const std::vector<Motion>& clips = o.walker_frames > 0 ? walker : clips_in;
    if (clips.empty()) throw InputError("grid digest: no motions");
    MotionGraph shape;
    shape.params = params;
    const std::vector<PointClouds> clouds = clouds_of(clips, params.fps);
    TransitionOptions t;
    t.window = shape.window_frames();
    t.ratio = params.ratio;
    t.threshold = params.threshold;
    t.min_gap = params.min_clip_gap_frames;
    t.threads = o.threads;

    GridDigest d;
    TransitionSearch s;
    for (int r = 0; r < o.repeat; ++r) {
        Hasher tiles;
        TileVisitor hash_tile;
        if (o.tiles)
            hash_tile = [&tiles](const GridTile& g) {
                tiles.value(int32_t(g.clip_a)).value(int32_t(g.clip_b)).value(int32_t(g.core_i0)).value(int32_t(g.core_j0));
                for (int i = g.core_i0; i < g.core_i0 + g.core_rows; ++i)
                    tiles.bytes(g.distance + size_t(i - g.i0) * g.cols + (g.core_j0 - g.j0), sizeof(float) * g.core_cols);
            };
        s = find_transitions(clouds, t, {}, hash_tile);
        d.seconds = r == 0 ? s.seconds : std::min(d.seconds, s.seconds);
        if (r == 0) d.first_seconds = s.seconds;
        if (o.tiles) d.tiles = tiles.hex();
    }
    d.kernel = s.grid.kernel;
    d.threads = s.grid.threads;
    d.clips = int(clouds.size());
    for (const PointClouds& c : clouds) d.frames += c.frames;
    d.pairs = s.pairs;
    d.minima = s.minima;
    d.selected = int64_t(s.selected.size());
    d.transitions = hash_transitions(s.selected);
    d.clouds = hash_clouds(clouds);
    if (o.graph || !o.train.is_null()) digest_graph(clips, params, o, d);
    return d;
}

nlohmann::json grid_digest_json(const std::vector<Motion>& clips, const nlohmann::json& q) {
    GridDigestOptions o;
    try {
        o.threads = q.value("threads", 0);
        o.tiles = q.value("tiles", true);
        o.graph = q.value("graph", false);
        o.repeat = q.value("repeat", 1);
        o.walker_frames = q.value("walker_frames", 0);
        if (q.contains("train")) o.train = q.at("train");
    } catch (const nlohmann::json::exception& e) {
        throw InputError(std::string("grid digest: bad request: ") + e.what());
    }
    const GridDigest d = grid_digest(clips, GraphParams{}, o);
    return {{"kernel", d.kernel}, {"threads", d.threads}, {"clips", d.clips}, {"frames", d.frames},
            {"pairs", d.pairs}, {"minima", d.minima}, {"selected", d.selected}, {"clouds", d.clouds}, {"tiles", d.tiles},
            {"transitions", d.transitions}, {"graph", d.graph}, {"q_hash", d.q_hash}, {"seconds", d.seconds},
            {"first_seconds", d.first_seconds}};
}

}  // namespace mograph
