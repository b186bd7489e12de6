// The start protocol of training episodes (random | fixed[:NODE]): parsing, where a fixed start
// stands, that every episode really starts there, and that random starts are what they were.
#include <gtest/gtest.h>

#include <set>

#include "mograph/detmath.hpp"
#include "mograph/error.hpp"
#include "mograph/graph_build.hpp"
#include "mograph/kinematics.hpp"
#include "mograph/q_learning.hpp"
#include "mograph/synthetic.hpp"
#include "hand_graphs.hpp"

using namespace mograph;

namespace {
using test::edge;

// Two nodes, each with a self loop walking forward and an edge to the other node.
MotionGraph two_nodes() {
    MotionGraph g;
    g.nodes = {{0, 5}, {0, 9}};
    g.edges = {edge(0, 0, 0, 1, 0), edge(0, 1, 0, 1, 0), edge(1, 1, 0, 1, 0), edge(1, 0, 0, 1, 0)};
    g.rebuild_adjacency();
    return g;
}

const MotionGraph& walker_graph() {
    static const MotionGraph g = build_motion_graph({make_walker()}, GraphParams{});
    return g;
}

std::string error_of(const std::string& text) {
    try { parse_start(text); } catch (const InputError& e) { return e.what(); }
    return "";
}
}  // namespace

TEST(StartProtocol, ParsesAndPrintsTheThreeForms) {
    EXPECT_FALSE(parse_start("random").fixed());
    StartSpec f = parse_start("fixed");
    EXPECT_TRUE(f.fixed());
    EXPECT_EQ(f.node, -1);
    StartSpec n = parse_start("fixed:12");
    EXPECT_TRUE(n.fixed());
    EXPECT_EQ(n.node, 12);
    for (const char* t : {"random", "fixed", "fixed:0", "fixed:12"}) EXPECT_EQ(start_text(parse_start(t)), t);
    for (const char* bad : {"", "fixd", "fixed:", "fixed:-1", "fixed:1x", "fixed:12345678901", "Random", "fixed 3"})
        EXPECT_NE(error_of(bad).find("use random, fixed or fixed:NODE"), std::string::npos) << "'" << bad << "': " << error_of(bad);
}

TEST(StartProtocol, FixedStartIsTheLowestClipFrameAtTheOrigin) {
    MotionGraph g = two_nodes();
    g.nodes = {{1, 2}, {0, 40}, {0, 7}, {1, 0}};  // clip 0 frame 7 is the earliest of clip 0
    g.edges = {edge(0, 1, 0, 1, 0), edge(1, 2, 0, 1, 0), edge(2, 3, 0, 1, 0), edge(3, 0, 0, 1, 0)};
    g.rebuild_adjacency();
    Environment env(g);
    EXPECT_EQ(env.first_clip_node(), 2);
    EXPECT_EQ(env.fixed_start(parse_start("fixed")).node, 2);
    EXPECT_EQ(env.fixed_start(parse_start("fixed:3")).node, 3);
    EXPECT_EQ(env.fixed_start(parse_start("random")).node, 2);  // replays of every protocol start there
    EXPECT_THROW(env.fixed_start(parse_start("fixed:4")), InputError);
}

TEST(StartProtocol, WalkerFixedStartIsClip0sFirstSurvivingFrameWithItsOwnHeading) {
    const MotionGraph& g = walker_graph();
    Environment env(g);
    // No edge enters a clip's frame 0 (transitions end at frame >= k - 1), so SCC pruning drops it.
    for (const auto& nd : g.nodes) EXPECT_GT(nd.frame, 0);
    int want = 0;
    for (int n = 0; n < g.node_count(); ++n)
        if (g.nodes[n].clip == 0 && g.nodes[n].frame < g.nodes[want].frame) want = n;
    StartState st = env.fixed_start(parse_start("fixed"));
    EXPECT_EQ(st.node, want);
    EXPECT_EQ(st.pose.x, 0.0);
    EXPECT_EQ(st.pose.z, 0.0);
    const Motion& clip = g.clips[0];
    EXPECT_DOUBLE_EQ(st.pose.yaw, yaw_of(clip.rot(g.nodes[want].frame, 0)));
}

TEST(StartProtocol, FixedStartEveryEpisodeBeginsThere_RandomStartsReachOtherRows) {
    // One-step episodes: only the edges out of the start node are ever updated.
    MotionGraph g = two_nodes();
    Environment env(g);
    QParams p;
    p.max_steps = 1;
    p.start = parse_start("fixed:1");
    QLearner fixed(env, parse_training_schedule("200:+z"), p);
    fixed.train();
    EXPECT_EQ(fixed.q()[0], 0.0);
    EXPECT_EQ(fixed.q()[1], 0.0);
    EXPECT_NE(fixed.q()[2], 0.0);
    EXPECT_NE(fixed.q()[3], 0.0);
    EXPECT_EQ(fixed.first_episode().start_node, 1);
    EXPECT_EQ(fixed.last_episode().start_node, 1);
    EXPECT_EQ(fixed.first_episode().poses.front().x, 0.0);
    EXPECT_EQ(fixed.policy().start, "fixed:1");
    p.start = StartSpec{};
    QLearner random(env, parse_training_schedule("200:+z"), p);
    random.train();
    for (int e = 0; e < 4; ++e) EXPECT_NE(random.q()[e], 0.0) << "edge " << e;
    EXPECT_EQ(random.policy().start, "random");
}

TEST(StartProtocol, RelativeFixedStartTakesTheBinOfItsHeading) {
    const MotionGraph& g = walker_graph();
    EnvOptions o;
    o.mode = StateMode::Relative;
    Environment env(g, o);
    QParams p;
    p.start = parse_start("fixed");
    QLearner ql(env, scaled_to(training_preset("exp2-2"), 400), p);
    ql.train();
    const StartState st = env.fixed_start(p.start);
    const EpisodeTrace& f = ql.first_episode();  // +x
    const EpisodeTrace& l = ql.last_episode();   // -z
    EXPECT_EQ(f.start_bin, env.bin_of(relative_angle(0.0, st.pose.yaw)));
    EXPECT_EQ(l.start_bin, env.bin_of(relative_angle(1.5 * det::kPi, st.pose.yaw)));
    EXPECT_NE(f.start_bin, l.start_bin);
    EXPECT_DOUBLE_EQ(f.poses.front().yaw, st.pose.yaw);  // the true heading, not a bin centre
    // Relative random starts: the Q-table does not depend on the schedule; fixed starts: it does.
    QParams r;
    QLearner a(env, scaled_to(training_preset("exp1"), 400), r), b(env, scaled_to(training_preset("exp2-2"), 400), r);
    a.train();
    b.train();
    EXPECT_EQ(q_table_hash(a.policy()), q_table_hash(b.policy()));
    QLearner c(env, scaled_to(training_preset("exp1"), 400), p);
    c.train();
    EXPECT_NE(q_table_hash(c.policy()), q_table_hash(ql.policy()));
}

TEST(StartProtocol, RandomStartHashesAreUnchanged) {
    // Golden regression values: the walker's exp 1 Q-tables before the start protocol existed
    // (random starts are the default and draw the same numbers in the same order).
    const MotionGraph& g = walker_graph();
    Environment paper(g);
    QLearner a(paper, training_preset("exp1"), QParams{});
    a.train();
    EXPECT_EQ(q_table_hash(a.policy()), "d50cdb205bf2f1b3");
    EnvOptions o;
    o.mode = StateMode::Relative;
    Environment rel(g, o);
    QLearner b(rel, training_preset("exp1"), QParams{});
    b.train();
    EXPECT_EQ(q_table_hash(b.policy()), "9b8400ca0dcb11cc");
}

TEST(StartProtocol, PolicyJsonKeepsTheStart) {
    MotionGraph g = two_nodes();
    Environment env(g);
    QParams p;
    p.start = parse_start("fixed:1");
    QLearner ql(env, parse_training_schedule("20:+x"), p);
    ql.train();
    nlohmann::json j = policy_to_json(ql.policy());
    EXPECT_EQ(j["start"], "fixed:1");
    EXPECT_EQ(policy_from_json(j, "p.json").start, "fixed:1");
    QLearner rnd(env, parse_training_schedule("20:+x"), QParams{});
    rnd.train();
    EXPECT_FALSE(policy_to_json(rnd.policy()).contains("start"));  // random: the file is as before
    EXPECT_EQ(policy_from_json(policy_to_json(rnd.policy()), "p.json").start, "random");
    j["start"] = "sometimes";
    try {
        policy_from_json(j, "p.json");
        FAIL();
    } catch (const ParseError& e) {
        EXPECT_NE(std::string(e.what()).find("p.json: field 'start'"), std::string::npos) << e.what();
    }
}
