// Session (the glue the browser and the server share): the plain-data calls, natively (the same
// code runs in WASM, see tests/js/wasm.test.mjs).
#include <gtest/gtest.h>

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
    EXPECT_GT(g["nodes"].get<int>(), 10);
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
