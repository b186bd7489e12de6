// Session (the glue the browser and the server share): the plain-data calls, natively (the same
// code runs in WASM, see tests/js/wasm.test.mjs).
#include <gtest/gtest.h>

#include <cmath>

#include "mograph/error.hpp"
#include "mograph/session.hpp"
#include "mograph/synthetic.hpp"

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
