// The one JSON dialect (params_json.hpp): defaults against the structs' own, round trips, every
// range check naming its field, the old names with their deprecation lines, and the summary's
// shape against a hand-made graph.
#include <gtest/gtest.h>

#include <cmath>

#include "mograph/error.hpp"
#include "mograph/graph_build.hpp"
#include "mograph/params_json.hpp"
#include "mograph/training_spec.hpp"

using namespace mograph;
using nlohmann::json;

namespace {
std::string error_of(const std::function<void()>& f) {
    try {
        f();
    } catch (const InputError& e) {
        return e.what();
    } catch (const std::exception& e) {
        return std::string("WRONG TYPE: ") + e.what();
    }
    return "NO ERROR";
}
}  // namespace

TEST(ParamsJson, GraphParamsDefaultsAndRoundTrip) {
    const GraphParams d;
    const GraphParams p = graph_params_from_json(json::object());
    EXPECT_EQ(p.fps, d.fps);
    EXPECT_EQ(p.window_seconds, 1.0 / 3.0);
    EXPECT_EQ(p.blend_seconds, 0.0);
    EXPECT_EQ(p.ratio, 0.2);
    EXPECT_EQ(p.threshold, 0.0);
    EXPECT_EQ(p.min_clip_gap_frames, 0);
    GraphParams q;
    q.fps = 24;
    q.window_seconds = 0.5;
    q.blend_seconds = 0.25;
    q.ratio = 0.5;
    q.threshold = 3.5;
    q.min_clip_gap_frames = 40;
    const json j = graph_params_json(q);
    EXPECT_EQ(j, json::parse(R"({"fps": 24.0, "window_seconds": 0.5, "blend_seconds": 0.25, "ratio": 0.5,
                                 "threshold": 3.5, "min_clip_gap_frames": 40})"));
    EXPECT_EQ(graph_params_json(graph_params_from_json(j)), j);
    // The server's request: graph params and load options side by side.
    const GraphRequest r = graph_request_from_json({{"amc_fps", 60}, {"drop_tpose", true}, {"ratio", 0.25}});
    EXPECT_EQ(r.load.amc_fps, 60.0);
    EXPECT_TRUE(r.load.drop_tpose);
    EXPECT_EQ(r.graph.ratio, 0.25);
    EXPECT_EQ(graph_request_json(r).size(), 9u);
    EXPECT_EQ(graph_request_from_json(graph_request_json(r)).load.amc_fps, 60.0);
}

TEST(ParamsJson, EveryRangeAndTypeErrorNamesItsField) {
    const std::pair<const char*, const char*> cases[] = {
        {R"({"fps": 0})", "params.fps must be in (0, 1000]"},
        {R"({"fps": 1001})", "params.fps must be in (0, 1000]"},
        {R"({"fps": "fast"})", "params.fps must be a number"},
        {R"({"window_seconds": 0})", "params.window_seconds must be in (0, 10]"},
        {R"({"window_seconds": 11})", "params.window_seconds must be in (0, 10]"},
        {R"({"blend_seconds": -1})", "params.blend_seconds must be in [0, 10]"},
        {R"({"ratio": 0})", "params.ratio must be in (0, 1]"},
        {R"({"ratio": 1.5})", "params.ratio must be in (0, 1]"},
        {R"({"threshold": -2})", "params.threshold must be >= 0"},
        {R"({"min_clip_gap_frames": -1})", "params.min_clip_gap_frames must be in [0, 1000000]"},
        {R"({"min_clip_gap_frames": 2.5})", "params.min_clip_gap_frames must be a whole number"},
        {R"({"speed": 2})", "unknown field params.speed (expected blend_seconds, fps, min_clip_gap_frames, ratio, threshold, window_seconds)"},
        {R"({"window": 0.3, "window_seconds": 0.3})", "give params.window_seconds or its old name params.window, not both"},
        {R"([1, 2])", "params must be a JSON object"},
    };
    for (const auto& [text, want] : cases)
        EXPECT_NE(error_of([&] { graph_params_from_json(json::parse(text)); }).find(want), std::string::npos)
            << text << " -> " << error_of([&] { graph_params_from_json(json::parse(text)); });
    EXPECT_NE(error_of([&] { load_options_from_json({{"amc_fps", 0}}); }).find("params.amc_fps must be in [1, 10000] Hz"), std::string::npos);
    EXPECT_NE(error_of([&] { load_options_from_json({{"bvh_unit_scale", -1}}); }).find("bvh_unit_scale must be >= 0"), std::string::npos);
    EXPECT_NE(error_of([&] { load_options_from_json({{"drop_tpose", 1}}); }).find("options.drop_tpose must be true or false"), std::string::npos);
    // build_motion_graph checks with the same function.
    GraphParams bad;
    bad.ratio = 0;
    EXPECT_NE(error_of([&] { check_params(bad); }).find("params.ratio"), std::string::npos);
    bad = GraphParams{};
    bad.fps = std::nan("");
    EXPECT_NE(error_of([&] { check_params(bad); }).find("params.fps"), std::string::npos);
}

TEST(ParamsJson, OldGraphNamesAreReadWithADeprecationLine) {
    Deprecations d;
    const GraphParams p = graph_params_from_json({{"window", 0.5}, {"blend", 0.2}}, &d);
    EXPECT_EQ(p.window_seconds, 0.5);
    EXPECT_EQ(p.blend_seconds, 0.2);
    EXPECT_EQ(d, (Deprecations{"'window' is now 'window_seconds'", "'blend' is now 'blend_seconds'"}));
    Deprecations none;
    graph_params_from_json({{"window_seconds", 0.5}}, &none);
    EXPECT_TRUE(none.empty());
    graph_params_from_json({{"window", 0.5}});  // no list given: still read
}

TEST(ParamsJson, TrainingSpecFlatWithTheModeDefaultsFilledIn) {
    const TrainingSpec paper = training_spec_from_json(json::object());
    EXPECT_EQ(paper.schedule.text(), "10000:+x");  // exp1
    EXPECT_EQ(paper.env.mode, StateMode::Paper);
    EXPECT_EQ(paper.q.mu, 0.1);       // q_learning.hpp: paper mode's defaults
    EXPECT_EQ(paper.q.epsilon, 0.1);
    EXPECT_EQ(paper.q.gamma, 0.9);
    EXPECT_EQ(paper.q.max_steps, 50);
    EXPECT_EQ(paper.q.seed, 1u);
    const TrainingSpec rel = training_spec_from_json({{"mode", "relative"}, {"schedule", "exp2-2"}, {"episodes", 400},
                                                      {"bins", 8}, {"seed", 9}, {"gamma_per_second", true}});
    EXPECT_EQ(rel.q.mu, 1.0);
    EXPECT_EQ(rel.q.epsilon, 0.5);
    EXPECT_EQ(rel.schedule.text(), "100:+x,100:+z,100:-x,100:-z");  // exp2-2 scaled to 400 episodes
    EXPECT_EQ(rel.env.bins, 8);
    const json j = training_spec_json(rel);
    EXPECT_EQ(j, json::parse(R"({"schedule": "100:+x,100:+z,100:-x,100:-z", "mode": "relative", "seed": 9, "max_steps": 50,
                                 "mu": 1.0, "gamma": 0.9, "epsilon": 0.5, "gamma_per_second": true, "bins": 8})"));
    EXPECT_EQ(training_spec_json(training_spec_from_json(j)), j);  // normalized is a fixed point
    EXPECT_FALSE(training_spec_json(paper).contains("bins"));     // paper mode has none
    EXPECT_EQ(training_spec_json(training_spec_from_json({{"reward_joint", "LeftFoot"}}))["reward_joint"], "LeftFoot");
}

TEST(ParamsJson, TrainingSpecErrorsAndOldSpellings) {
    const std::pair<const char*, const char*> cases[] = {
        {R"({"schedule": "10:+q"})", "+q"},
        {R"({"schedule": 5})", "schedule must be a string"},
        {R"({"mode": "sideways"})", "sideways"},
        {R"({"seed": -1})", "seed must be a non-negative whole number"},
        {R"({"episodes": 0.5})", "episodes must be a whole number"},
        {R"({"episodes": -3})", "episodes must be in [0, "},
        {R"({"gamma": 1.5})", "gamma (discount) must be in [0, 1)"},
        {R"({"mu": 0})", "mu (learning rate) must be in (0, 1]"},
        {R"({"max_steps": 0})", "steps per episode must be in [1, "},
        {R"({"mode": "relative", "bins": 1})", "bins must be in [2, 4096]"},
        {R"({"episodes": 100000000, "max_steps": 1000})", "episodes x max_steps is too large"},
        {R"({"mu": 0.1, "learning_rate": 0.1})", "give mu or its old name learning_rate, not both"},
        {R"({"params": {"mu": 0.1}, "mu": 0.2})", "give mu at the top level or in params, not both"},
        {R"({"start": "sideways"})", "sideways"},
        {R"({"start": "fixed:-2"})", "fixed:-2"},
        {R"({"seeds": 5})", "unknown field seeds"},
        {R"({"unknown": 1})", "unknown field unknown (expected "},
    };
    for (const auto& [text, want] : cases)
        EXPECT_NE(error_of([&] { training_spec_from_json(json::parse(text)); }).find(want), std::string::npos)
            << text << " -> " << error_of([&] { training_spec_from_json(json::parse(text)); });
    Deprecations d;
    const TrainingSpec old = training_spec_from_json(json::parse(R"({"mode": "relative", "params": {"bins": 8, "learning_rate": 0.5}})"), &d);
    EXPECT_EQ(old.q.mu, 0.5);
    EXPECT_EQ(old.env.bins, 8);
    ASSERT_EQ(d.size(), 2u);
    EXPECT_EQ(d[1], "'learning_rate' is now 'mu'");
    EXPECT_EQ(training_spec_json(old), training_spec_json(training_spec_from_json({{"mode", "relative"}, {"bins", 8}, {"mu", 0.5}})));
}

// The start protocol (q_learning.hpp): read into QParams::start, written only when fixed, so a
// random-start request keeps the JSON (and the server's content id) it had before.
TEST(ParamsJson, TrainingSpecStart) {
    const TrainingSpec fixed = training_spec_from_json({{"start", "fixed:3"}});
    EXPECT_TRUE(fixed.q.start.fixed());
    EXPECT_EQ(fixed.q.start.node, 3);
    EXPECT_EQ(training_spec_json(fixed)["start"], "fixed:3");
    EXPECT_EQ(training_spec_json(training_spec_from_json(training_spec_json(fixed))), training_spec_json(fixed));
    EXPECT_TRUE(training_spec_from_json({{"start", "fixed"}}).q.start.fixed());
    EXPECT_EQ(training_spec_from_json({{"start", "fixed"}}).q.start.node, -1);
    const TrainingSpec random = training_spec_from_json({{"start", "random"}});
    EXPECT_FALSE(random.q.start.fixed());
    EXPECT_FALSE(training_spec_json(random).contains("start"));
    EXPECT_EQ(training_spec_json(random), training_spec_json(training_spec_from_json(json::object())));
}

// The summary of a hand-made graph: counts computed by hand from its nodes and edges.
TEST(ParamsJson, SummaryShapeOfAHandMadeGraph) {
    // One 31-frame clip "a", nodes at frames 0, 10 and 30; originals 0-10 and 10-30, and a
    // transition from frame 30 back to frame 10: 3 nodes, 3 edges, 1 transition, 10 + 20 frames.
    MotionGraph g;
    Motion a;
    a.name = "a";
    a.fps = 30;
    a.root_position.assign(31, Vec3::Zero());
    g.clips = {a};
    g.nodes = {{0, 0}, {0, 10}, {0, 30}};
    GraphEdge e01, e12, t21;
    e01.from = 0, e01.to = 1, e01.a_first = 0, e01.a_last = 10, e01.dx = 0.25;
    e12.from = 1, e12.to = 2, e12.a_first = 10, e12.a_last = 30;
    t21.from = 2, t21.to = 1, t21.kind = EdgeKind::Transition, t21.a_first = 21, t21.a_last = 30, t21.clip_b = 0;
    t21.align.theta = 0.5;
    g.edges = {e01, e12, t21};
    const json s = graph_summary_json(g);
    EXPECT_EQ(s["node_count"], 3);
    EXPECT_EQ(s["edge_count"], 3);
    EXPECT_EQ(s["transition_count"], 1);
    EXPECT_EQ(s["frames_in_original_edges"], 30);
    EXPECT_EQ(s["clip_count"], 1);
    // kept_frames: the originals 0-10 and 10-30 meet at frame 10, so the clip is kept whole.
    EXPECT_EQ(s["clips"], json::parse(R"([{"name": "a", "frames": 31, "fps": 30.0, "kept_frames": [[0, 30]]}])"));
    EXPECT_EQ(s["nodes"][2], json::parse(R"({"clip": 0, "frame": 30})"));
    EXPECT_EQ(s["edges"][2]["kind"], "transition");
    EXPECT_EQ(s["params"], graph_params_json(g.params));
    ASSERT_EQ(s["edges"].size(), size_t(g.edge_count()));
    EXPECT_EQ(s["edges"][0]["from"], g.edges[0].from);
    EXPECT_EQ(s["edges"][0]["dx"].get<double>(), g.edges[0].dx);
    EXPECT_FALSE(s["edges"][0].contains("align"));
    EXPECT_FALSE(s.contains("report"));
    EXPECT_FALSE(s.contains("grid"));
    GraphBuildReport r;
    r.selected = 7;
    r.stage_seconds = {{"grid", 0.5}};
    const json with = graph_summary_json(g, &r);
    EXPECT_EQ(with["report"]["selected"], 7);
    EXPECT_EQ(with["report"]["stage_seconds"]["grid"], 0.5);
}

// Issue 11's load options: how BVH position channels combine with OFFSET, and the ground joint.
// Written only when given, so a request without them keeps its content id.
TEST(ParamsJson, BvhPositionsAndRootJoint) {
    const GraphRequest r = graph_request_from_json({{"bvh_positions", "replace"}, {"root_joint", "Hips"}});
    EXPECT_EQ(r.load.bvh_positions, BvhPositions::Replace);
    EXPECT_EQ(r.load.root_joint, "Hips");
    const json j = graph_request_json(r);
    EXPECT_EQ(j.at("bvh_positions"), "replace");
    EXPECT_EQ(j.at("root_joint"), "Hips");
    const GraphRequest back = graph_request_from_json(j);
    EXPECT_EQ(back.load.bvh_positions, BvhPositions::Replace);
    EXPECT_EQ(back.load.root_joint, "Hips");
    const json plain = graph_request_json(GraphRequest{});
    EXPECT_FALSE(plain.contains("bvh_positions"));
    EXPECT_FALSE(plain.contains("root_joint"));
    EXPECT_EQ(load_options_from_json({{"bvh_positions", "add"}}).bvh_positions, BvhPositions::Add);
    EXPECT_NE(error_of([&] { load_options_from_json({{"bvh_positions", "sum"}}); })
                  .find("params.bvh_positions must be \"add\", \"replace\" or \"auto\", got \"sum\""), std::string::npos);
    EXPECT_NE(error_of([&] { load_options_from_json({{"root_joint", 3}}); }).find("options.root_joint must be a string"),
              std::string::npos);
}
