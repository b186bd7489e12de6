// Session (the glue the browser and the server share): the plain-data calls, natively (the same
// code runs in WASM, see tests/js/wasm.test.mjs).
#include <gtest/gtest.h>

#include <cmath>

#include "mograph/environment.hpp"
#include "mograph/error.hpp"
#include "mograph/experiment.hpp"
#include "mograph/graph_build.hpp"
#include "mograph/params_json.hpp"
#include "mograph/q_learning.hpp"
#include "mograph/session.hpp"
#include "mograph/synthesis.hpp"
#include "mograph/synthetic.hpp"
#include "mograph/training_spec.hpp"

using namespace mograph;

TEST(Session, WalkerGraphTrainReplayAndErrors) {
    Session s;
    EXPECT_THROW(s.build_graph(nlohmann::json::object()), InputError);  // nothing loaded
    EXPECT_EQ(s.load_walker()[0]["frames"], 601);
    EXPECT_THROW(s.start_training({{"schedule", "exp1"}}), InputError);  // no graph yet
    nlohmann::json g = s.build_graph({{"ratio", 0.2}});
    EXPECT_GT(g["node_count"].get<int>(), 10);
    EXPECT_EQ(g["nodes"].size(), g["node_count"].get<size_t>());  // the graph view's nodes and edges
    EXPECT_EQ(g["edges"].size(), g["edge_count"].get<size_t>());
    EXPECT_FALSE(g.contains("deprecated"));
    EXPECT_THROW(s.build_graph({{"ratio", "lots"}}), InputError);
    EXPECT_TRUE(s.has_graph());  // a failed rebuild keeps the old graph
    EXPECT_THROW(s.start_training({{"schedule", "12:+q"}}), InputError);
    EXPECT_EQ(s.start_training({{"schedule", "exp1"}, {"episodes", 300}, {"seed", 3}})["episodes"], 300);
    nlohmann::json r = s.train_chunk(1000);
    EXPECT_EQ(r["done"], 300);
    EXPECT_TRUE(r["finished"].get<bool>());
    EXPECT_EQ(r["returns"].size(), 300u);
    EXPECT_EQ(s.q_hash().size(), 16u);
    Session::Replay rep = s.rollout("20:+x");
    EXPECT_EQ(rep.steps, 20);
    EXPECT_EQ(rep.edge.size(), size_t(rep.frames.frames));
    EXPECT_EQ(rep.trajectory.size(), size_t(rep.frames.frames) * 3);
    EXPECT_EQ(s.export_bvh().rfind("HIERARCHY", 0), 0u);
    const GridImage& pic = s.grid_image();  // painted by the build, default 512 px at most
    EXPECT_LE(std::max(pic.width, pic.height), 512);
    EXPECT_EQ(encode_png(pic).substr(1, 3), "PNG");
    EXPECT_EQ(pic.distance.size(), size_t(pic.width) * pic.height);
    EXPECT_GT(pic.local_minima, 0);
}

// One dialect (params_json.hpp): the new names and the old ones give the same graph and learner;
// the old ones add a deprecation line to the reply.
TEST(Session, OldParameterNamesStillWorkWithADeprecationLine) {
    Session s;
    s.load_walker();
    nlohmann::json now = s.build_graph({{"window_seconds", 0.4}, {"blend_seconds", 0.3}, {"ratio", 0.25}});
    nlohmann::json old = s.build_graph({{"window", 0.4}, {"blend", 0.3}, {"ratio", 0.25}});
    EXPECT_FALSE(now.contains("deprecated"));
    ASSERT_TRUE(old.contains("deprecated"));
    EXPECT_EQ(old["deprecated"], nlohmann::json({"'window' is now 'window_seconds'", "'blend' is now 'blend_seconds'"}));
    EXPECT_EQ(old["params"], now["params"]);
    EXPECT_EQ(old["params"]["window_seconds"], 0.4);
    EXPECT_EQ(old["edges"], now["edges"]);
    EXPECT_EQ(old["report"]["window_frames"], 12);  // 0.4 s at 30 fps
    EXPECT_EQ(old["report"]["blend_frames"], 9);
    EXPECT_THROW(s.build_graph({{"window", 0.4}, {"window_seconds", 0.4}}), InputError);  // one or the other
    EXPECT_THROW(s.build_graph({{"speed", 2}}), InputError);                              // unknown field

    nlohmann::json t_now = s.start_training({{"schedule", "200:+x"}, {"mu", 0.3}, {"seed", 4}});
    s.train_chunk(1000);
    const std::string h_now = s.q_hash();
    nlohmann::json t_old = s.start_training({{"schedule", "200:+x"}, {"learning_rate", 0.3}, {"seed", 4}});
    s.train_chunk(1000);
    EXPECT_EQ(s.q_hash(), h_now);
    EXPECT_FALSE(t_now.contains("deprecated"));
    EXPECT_EQ(t_old["deprecated"], nlohmann::json({"'learning_rate' is now 'mu'"}));
    // The server's old nested form reads too.
    nlohmann::json t_nested = s.start_training({{"schedule", "200:+x"}, {"seed", 4}, {"params", {{"mu", 0.3}}}});
    s.train_chunk(1000);
    EXPECT_EQ(s.q_hash(), h_now);
    ASSERT_EQ(t_nested["deprecated"].size(), 1u);
    EXPECT_NE(t_nested["deprecated"][0].get<std::string>().find("'params' is gone"), std::string::npos);
}

// A policy trained from the fixed start (q_learning.hpp's start protocol) replays from there: the
// first trajectory point is the origin, where fixed-start episodes begin; a random-start policy
// replays from node 0's own pose in its clip, which is not the origin on the walker.
TEST(Session, FixedStartPoliciesReplayFromTheOrigin) {
    Session s;
    s.load_walker();
    s.build_graph({{"ratio", 0.2}});
    s.start_training({{"schedule", "exp1"}, {"episodes", 200}, {"start", "fixed"}});
    s.train_chunk(200);
    Session::Replay fixed = s.rollout("10:+x");
    ASSERT_GE(fixed.trajectory.size(), 3u);
    EXPECT_NEAR(fixed.trajectory[0], 0.0, 1e-9);
    EXPECT_NEAR(fixed.trajectory[2], 0.0, 1e-9);
    s.start_training({{"schedule", "exp1"}, {"episodes", 200}});
    s.train_chunk(200);
    Session::Replay random = s.rollout("10:+x");
    EXPECT_GT(std::hypot(random.trajectory[0], random.trajectory[2]), 0.1);
}

// Motions from outside the loaders (the page samples glTF/FBX with three.js): checked before the
// session changes, then they build a graph like loaded files; the replay exports as GLB.
TEST(Session, LoadMotionsChecksThemAndTheReplayExportsAsGlb) {
    Session s;
    s.load_walker();
    Motion walker = make_walker();
    Motion bad = walker;
    bad.skeleton.joints[2].parent = 5;  // a parent after its child
    EXPECT_THROW(s.load_motions({bad}), InputError);
    bad = walker;
    bad.rot(7, 3) = Quat(0.5, 0, 0, 0);  // not a unit quaternion
    try {
        s.load_motions({bad});
        FAIL() << "a non-unit rotation was accepted";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("frame 7"), std::string::npos) << e.what();
    }
    bad = walker;
    bad.rotation.pop_back();
    EXPECT_THROW(s.load_motions({bad}), InputError);
    EXPECT_THROW(s.load_motions({}), InputError);
    EXPECT_EQ(s.motions_json()[0]["name"], "walker");  // the failed loads changed nothing
    EXPECT_THROW(s.export_glb(), InputError);          // nothing replayed yet

    walker.name = "walker.glb#walk";
    EXPECT_EQ(s.load_motions({walker})[0]["name"], "walker.glb#walk");
    s.build_graph({{"ratio", 0.2}});
    s.start_training({{"schedule", "exp1"}, {"episodes", 200}, {"seed", 2}});
    s.train_chunk(200);
    s.rollout("20:+x");
#ifdef MOGRAPH_HAVE_GLTF
    const std::string glb = s.export_glb();
    EXPECT_EQ(glb.substr(0, 4), "glTF");
    EXPECT_LT(s.export_glb(false).size(), glb.size());  // without the body: smaller
#else
    EXPECT_THROW(s.export_glb(), InputError);
#endif
}

// ---- the page's classroom calls (issue 14) ----------------------------------------------------

namespace {

void load_walker_graph(Session& s) {
    s.load_walker();
    s.build_graph({{"ratio", 0.2}});
}

}  // namespace

// The summary without its elements plus the columns (what the browser's worker gets) hold
// exactly the full summary: every node and edge field, value for value, and nothing else differs.
TEST(Session, GraphColumnsHoldTheSummarysNodesAndEdges) {
    Session s;
    s.load_walker();
    const nlohmann::json built = s.build_graph({{"ratio", 0.2}}, {}, 512, /*elements=*/false);
    EXPECT_FALSE(built.contains("nodes") || built.contains("edges"));
    EXPECT_EQ(built["edge_count"].get<int>(), s.graph_summary()["edges"].size());
    const nlohmann::json full = s.graph_summary(), head = s.graph_summary(/*elements=*/false);
    const GraphColumns c = s.graph_columns();
    nlohmann::json rest = full;
    rest.erase("nodes");
    rest.erase("edges");
    EXPECT_EQ(head, rest);
    ASSERT_EQ(c.node_clip.size(), full["nodes"].size());
    ASSERT_EQ(c.from.size(), full["edges"].size());
    ASSERT_GT(c.from.size(), 100u);
    for (size_t n = 0; n < c.node_clip.size(); ++n) {
        EXPECT_EQ(full["nodes"][n], (nlohmann::json{{"clip", c.node_clip[n]}, {"frame", c.node_frame[n]}})) << n;
    }
    int transitions = 0;
    for (size_t e = 0; e < c.from.size(); ++e) {
        const nlohmann::json& ed = full["edges"][e];
        EXPECT_EQ(ed.size(), 15u);
        const nlohmann::json from_columns = {
            {"from", c.from[e]}, {"to", c.to[e]}, {"kind", c.kind[e] ? "transition" : "original"},
            {"clip_a", c.clip_a[e]}, {"a_first", c.a_first[e]}, {"a_last", c.a_last[e]}, {"clip_b", c.clip_b[e]},
            {"b_first", c.b_first[e]}, {"b_last", c.b_last[e]}, {"frames", c.frames[e]}, {"duration", c.duration[e]},
            {"dx", c.dx[e]}, {"dz", c.dz[e]}, {"dyaw", c.dyaw[e]}, {"distance", c.distance[e]}};
        EXPECT_EQ(ed, from_columns) << e;
        transitions += c.kind[e];
    }
    EXPECT_EQ(transitions, full["transition_count"].get<int>());
}

// The preview of every transition edge of the walker graph: the same entry, distance and
// alignment the build stored, the blended clip the graph plays; and the distance recomputed by
// hand from the two windows' drawn joints (b already moved onto a by the returned transform).
TEST(Session, TransitionPreviewShowsTheBuildsTransitions) {
    Session s;
    load_walker_graph(s);
    const nlohmann::json g = s.graph_summary();
    const MotionGraph built = build_motion_graph({make_walker()}, GraphParams{});
    int checked = 0;
    for (size_t e = 0; e < g["edges"].size(); e += 7) {
        const auto& ed = g["edges"][e];
        if (ed["kind"] != "transition") continue;
        const Session::Preview p = s.transition_preview(ed["clip_a"], ed["a_first"], ed["clip_b"], ed["b_last"]);
        EXPECT_EQ(p.info["edge"], int(e));
        EXPECT_EQ(p.info["distance"].get<double>(), ed["distance"].get<double>());
        EXPECT_EQ(p.info["theta"].get<double>(), built.edges[e].align.theta);
        EXPECT_EQ(p.info["x0"].get<double>(), built.edges[e].align.x0);
        EXPECT_EQ(p.info["z0"].get<double>(), built.edges[e].align.z0);
        const int k = p.info["window_frames"];
        ASSERT_EQ(p.window_a.frames, k);
        ASSERT_EQ(p.window_b.frames, k);
        double d = 0;  // Eq.1's residual: every joint and end site, weight 1
        for (size_t i = 0; i < p.window_a.xyz.size(); ++i) d += double(p.window_a.xyz[i] - p.window_b.xyz[i]) * (p.window_a.xyz[i] - p.window_b.xyz[i]);
        EXPECT_NEAR(d, p.info["distance"].get<double>(), 1e-4 * std::max(1.0, d));
        const ViewerFrames played = viewer_frames(edge_clip(built, int(e)));
        EXPECT_EQ(p.blended.xyz, played.xyz);  // Eq.2-3 as the graph plays it
        ++checked;
    }
    EXPECT_GT(checked, 3);
    // Any entry of the grid can be looked at, in the graph or not; outside the grid it is an error.
    const Session::Preview far = s.transition_preview(0, 0, 0, 300);
    EXPECT_EQ(far.info["edge"], -1);
    EXPECT_GT(far.info["distance"].get<double>(), 0.0);
    // A 2 x 2 block holding a transition edge: its entry is the block's smallest (a local minimum).
    const auto& t = g["edges"][size_t(s.transition_preview(0, 17, 0, 266).info["edge"].get<int>())];
    const Session::Preview blk = s.transition_preview(0, t["a_first"].get<int>() - 1, 0, t["b_last"].get<int>() - 1, 2);
    EXPECT_EQ(blk.info["frame_a"], t["a_first"]);
    EXPECT_EQ(blk.info["frame_b"], t["b_last"]);
    EXPECT_THROW(s.transition_preview(0, 0, 0, 300, 0), InputError);
    EXPECT_THROW(s.transition_preview(1, 0, 0, 300), InputError);    // no clip 1
    EXPECT_THROW(s.transition_preview(0, 595, 0, 300), InputError);  // a's window leaves the clip
    EXPECT_THROW(s.transition_preview(0, 0, 0, 3), InputError);      // b's window starts before frame 0
}

// Training episodes 1 and last, replayed as motion: they walk the poses the learner recorded
// (checked against a learner run here with the same spec: the environment's arithmetic, not
// synthesis), toward the episode's target.
TEST(Session, TrainingEpisodesWalkTheLearnersPoses) {
    Session s;
    load_walker_graph(s);
    EXPECT_THROW(s.training_episode("first"), InputError);  // nothing trained
    const nlohmann::json spec = {{"schedule", "exp2-2"}, {"episodes", 400}, {"mode", "paper"}, {"seed", 5}, {"start", "fixed"}};
    s.start_training(spec);
    s.train_chunk(100);
    EXPECT_NO_THROW(s.training_episode("first"));
    EXPECT_THROW(s.training_episode("last"), InputError);  // not run yet
    s.train_chunk(1000);
    EXPECT_THROW(s.training_episode("middle"), InputError);

    const MotionGraph g = build_motion_graph({make_walker()}, GraphParams{});
    const TrainingSpec t = training_spec_from_json(spec);
    Environment env(g, t.env);
    QLearner L(env, t.schedule, t.q);
    L.train();
    for (const char* which : {"first", "last"}) {
        const EpisodeTrace& tr = std::string(which) == "first" ? L.first_episode() : L.last_episode();
        const Session::Replay r = s.training_episode(which);
        EXPECT_EQ(r.steps, 50);
        EXPECT_EQ(r.metrics["episode"], tr.episode);
        EXPECT_EQ(r.labels, std::vector<std::string>{direction_label(tr.target_angle)});
        const size_t F = size_t(r.frames.frames);
        EXPECT_NEAR(r.trajectory[0], tr.poses.front().x, 1e-6);  // fixed start: the origin
        EXPECT_NEAR(r.trajectory[2], tr.poses.front().z, 1e-6);
        EXPECT_NEAR(r.trajectory[3 * (F - 1)], tr.poses.back().x, 1e-4);
        EXPECT_NEAR(r.trajectory[3 * (F - 1) + 2], tr.poses.back().z, 1e-4);
        double mean = 0;
        for (double x : tr.rewards) mean += x / tr.rewards.size();
        EXPECT_NEAR(r.mean_reward, mean, 1e-12);
    }
    EXPECT_EQ(s.training_episode("last").metrics["episode"], 399);
}

// A replay names its segments per frame, and its metrics are the experiments' (replay_metrics).
TEST(Session, ReplaySegmentsAndMetrics) {
    Session s;
    load_walker_graph(s);
    s.start_training({{"schedule", "exp2-2"}, {"episodes", 400}, {"mode", "relative"}});
    s.train_chunk(400);
    const Session::Replay r = s.rollout("20:+x,20:+z");
    EXPECT_EQ(r.labels, (std::vector<std::string>{"+x", "+z"}));
    ASSERT_EQ(r.angles.size(), 2u);
    EXPECT_NEAR(r.angles[1], det::kPi / 2, 1e-12);
    ASSERT_EQ(r.segment.size(), size_t(r.frames.frames));
    EXPECT_EQ(r.segment.front(), 0);
    EXPECT_EQ(r.segment.back(), 1);
    int changes = 0;
    for (size_t f = 1; f < r.segment.size(); ++f) changes += r.segment[f] != r.segment[f - 1];
    EXPECT_EQ(changes, 1);
    for (size_t f = 0; f < r.segment.size(); ++f)  // the target of segment 1 is +z: (0, 1)
        if (r.segment[f] == 1) ASSERT_NEAR(r.target[2 * f + 1], 1.0, 1e-6);
    EXPECT_EQ(r.metrics["steps"], 40);
    EXPECT_EQ(r.metrics["segments"].size(), 2u);
    EXPECT_NEAR(r.metrics["mean_reward"].get<double>(), r.mean_reward, 1e-15);
}

// Q-values for the graph view's hover: the greedy edge the table gives is the edge a replay takes
// from that node (paper mode: node 0 is where a random-start policy's replay starts).
TEST(Session, NodeQValuesAgreeWithTheReplaysChoice) {
    Session s;
    load_walker_graph(s);
    EXPECT_THROW(s.node_q(0, {{"target_angle", 0.0}}), InputError);  // no policy
    s.start_training({{"schedule", "exp2-2"}, {"episodes", 2000}, {"mode", "paper"}, {"seed", 2}});
    s.train_chunk(2000);
    for (const auto& [dir, angle] : std::vector<std::pair<std::string, double>>{{"+x", 0.0}, {"+z", det::kPi / 2}, {"-x", det::kPi}}) {
        const nlohmann::json q = s.node_q(0, {{"target_angle", angle}});
        EXPECT_EQ(q["context_label"], dir);
        const Session::Replay r = s.rollout("1:" + dir);
        EXPECT_EQ(q["greedy"], r.edge.front()) << dir;
        double best = -INFINITY;
        int arg = -1;
        for (const auto& e : q["edges"])
            if (e["q"].get<double>() > best) { best = e["q"]; arg = e["edge"]; }
        EXPECT_EQ(arg, q["greedy"].get<int>());
        EXPECT_EQ(q["edges"].size(), s.graph_summary()["edges"].size() > 0 ? q["edges"].size() : 0u);
    }
    EXPECT_THROW(s.node_q(-1, {{"target_angle", 0.0}}), InputError);
    EXPECT_THROW(s.node_q(0, {{"angle", 0.0}}), InputError);
    // Relative mode: the bin of the target seen from the node's own heading, and steer_edge's choice.
    s.start_training({{"schedule", "exp1"}, {"episodes", 2000}, {"mode", "relative"}, {"seed", 2}});
    s.train_chunk(2000);
    const nlohmann::json q = s.node_q(3, {{"target_angle", 0.0}, {"yaw", 0.0}});
    EXPECT_EQ(q["mode"], "relative");
    EXPECT_NEAR(q["rho"].get<double>(), 0.0, 1e-12);  // yaw 0 faces +z; +x is then at rho = 0
    EXPECT_EQ(q["context"], 0);
}

// The summary says which frames the SCC prune kept (the page greys the rest): on the walker the
// graph starts at frame 11 (no edge enters frame 0), and the ranges add up to the report's count.
TEST(Session, SummaryCarriesTheFramesKept) {
    Session s;
    load_walker_graph(s);
    const nlohmann::json g = s.graph_summary();
    const auto& kept = g["clips"][0]["kept_frames"];
    ASSERT_GE(kept.size(), 1u);
    EXPECT_EQ(kept[0][0], g["nodes"][0]["frame"]);
    EXPECT_GT(kept[0][0].get<int>(), 0);
    int frames = 0;
    for (const auto& r : kept) {
        EXPECT_LE(r[0].get<int>(), r[1].get<int>());
        frames += r[1].get<int>() - r[0].get<int>() + 1;
    }
    EXPECT_EQ(frames, g["report"]["frames_kept"].get<int>());
}

// The page's experiments call the CLI's core function: the same options give the same summary
// (timings aside) and table, plus plan-view lines for each configuration.
TEST(Session, RunExperimentsIsTheCoreFunction) {
    Session s;
    s.load_walker();
    const nlohmann::json opts = {{"ratios", {0.2}}, {"experiments", {"exp1", "exp2-2"}}, {"modes", {"paper"}},
                                 {"starts", {"fixed"}}, {"seeds", 2}, {"episodes", 300}};
    int ticks = 0;
    const nlohmann::json r = s.run_experiments(opts, [&](const std::string&, double) { ++ticks; });
    EXPECT_GT(ticks, 10);
    ExperimentOptions o = experiment_options_from_json(opts);
    o.label = "walker";
    ExperimentReport direct = run_paper_experiments({make_walker()}, o);
    nlohmann::json a = r["summary"], b = direct.summary;
    a.erase("timing");
    b.erase("timing");
    EXPECT_EQ(a, b);
    EXPECT_EQ(r["table"], paper_results_markdown({direct.summary}));
    ASSERT_EQ(r["configs"].size(), 2u);
    EXPECT_EQ(r["configs"][1]["id"], "exp2-2_r20_paper_fixed");
    const auto& h = r["configs"][1]["plan"]["horizon"];
    EXPECT_EQ(h["labels"], nlohmann::json({"+x", "+z", "-x", "-z"}));
    EXPECT_EQ(h["x"][0], 0.0);  // the fixed start state stands at the origin
    EXPECT_EQ(h["x"].size(), h["segment"].size());
    EXPECT_LE(h["x"].size(), 410u);
    EXPECT_EQ(h["segment"].back(), 3);
    EXPECT_EQ(r["configs"][0]["plan"]["first"]["labels"], nlohmann::json({"+x"}));
    EXPECT_FALSE(s.has_graph());  // the session's own graph is untouched
}

// The experiment options' JSON (params_json.hpp): defaults are the CLI's, the writer's output
// reads back to itself, and each bad field is named.
TEST(Session, ExperimentOptionsJson) {
    const ExperimentOptions d = experiment_options_from_json(nlohmann::json::object());
    EXPECT_EQ(d.ratios, (std::vector<double>{0.2, 0.25, 0.5}));
    EXPECT_EQ(d.seeds, 20);
    EXPECT_EQ(d.episodes, 10000);
    EXPECT_EQ(d.starts.size(), 2u);
    const nlohmann::json j = experiment_options_json(d);
    EXPECT_EQ(experiment_options_json(experiment_options_from_json(j)), j);
    EXPECT_FALSE(j.contains("mu"));  // each mode's own default
    const ExperimentOptions c = experiment_options_from_json(
        {{"starts", {"fixed:3"}}, {"modes", {"relative"}}, {"mu", 0.5}, {"steering", "bins"}, {"params", {{"fps", 24}}}});
    EXPECT_EQ(start_text(c.starts[0]), "fixed:3");
    EXPECT_EQ(c.q.mu, 0.5);
    EXPECT_EQ(c.graph.fps, 24);
    EXPECT_EQ(experiment_options_json(experiment_options_from_json(experiment_options_json(c))), experiment_options_json(c));
    auto message = [](const nlohmann::json& bad) {
        try {
            experiment_options_from_json(bad);
        } catch (const InputError& e) {
            return std::string(e.what());
        }
        return std::string("no error");
    };
    EXPECT_NE(message({{"ratios", {0.2, 2}}}).find("ratios"), std::string::npos);
    EXPECT_NE(message({{"ratios", 0.2}}).find("ratios must be a list"), std::string::npos);
    EXPECT_NE(message({{"modes", {"fast"}}}).find("fast"), std::string::npos);
    EXPECT_NE(message({{"starts", {"sometimes"}}}).find("sometimes"), std::string::npos);
    EXPECT_NE(message({{"experiments", {"exp3"}}}).find("exp3"), std::string::npos);
    EXPECT_NE(message({{"seeds", 0}}).find("seeds"), std::string::npos);
    EXPECT_NE(message({{"params", {{"ratio", 0.3}}}}).find("params.ratio"), std::string::npos);
    EXPECT_NE(message({{"speed", 1}}).find("unknown field speed"), std::string::npos);
    EXPECT_NE(message({{"seeds", 1000}, {"episodes", 1000000}}).find("2e10"), std::string::npos);
}
