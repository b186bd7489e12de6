// Golden outputs of the core, recorded before the issue-10 refactor (tests/golden.hpp): graph
// bytes, Q-tables, the paper-experiment table and viewer-frame bytes must stay bit for bit.
#include <gtest/gtest.h>

#include <algorithm>

#include "golden.hpp"
#include "mograph/experiment.hpp"
#include "mograph/graph_build.hpp"
#include "mograph/graph_io.hpp"
#include "mograph/motion_io.hpp"
#include "mograph/params_json.hpp"
#include "mograph/policy.hpp"
#include "mograph/q_learning.hpp"
#include "mograph/rollout.hpp"
#include "mograph/schedule.hpp"
#include "mograph/session.hpp"
#include "mograph/synthetic.hpp"
#include "mograph/value_iteration.hpp"
#include "test_support.hpp"

using namespace mograph;
using nlohmann::json;
namespace golden = mograph::test::golden;

namespace {

// The README's experiment command: 16.asf and ten of its walks, in this order.
const char* kSubject16[] = {"16_12", "16_13", "16_14", "16_15", "16_16", "16_17", "16_18", "16_24", "16_26", "16_29"};

std::vector<std::string> subject16_paths() {
    std::vector<std::string> p = {test::mocap("cmu/asf_amc/16.asf")};
    for (const char* w : kSubject16) p.push_back(test::mocap(std::string("cmu/asf_amc/") + w + ".amc"));
    return p;
}

#define REQUIRE_SUBJECT16()                                                                        \
    do {                                                                                           \
        MOGRAPH_REQUIRE_MOCAP("cmu/asf_amc/16.asf");                                               \
        for (const char* w : kSubject16) MOGRAPH_REQUIRE_MOCAP(std::string("cmu/asf_amc/") + w + ".amc"); \
    } while (0)

// The graph as the CLI builds it (default GraphParams): its two file formats byte for byte, the
// summary (long arrays hashed per column) and the build report.
json graph_golden(const MotionGraph& g, const GraphBuildReport& r) {
    return {{"graph_to_binary", golden::bytes_digest(graph_to_binary(g))},
            {"graph_to_json", golden::bytes_digest(graph_to_json(g))},
            {"graph_summary_json", golden::with_long_arrays_hashed(graph_summary_json(g))},
            {"report", golden::without_varying_fields(report_json(r))}};  // params_json's, timings dropped
}

// `mograph train` (cli/cmd_train.cpp): preset scaled to `episodes`, bins 16, seed, default
// QParams, trained in chunks of 1 % like the CLI.
json train_golden(const MotionGraph& g, const std::string& preset, StateMode mode, long episodes, uint64_t seed) {
    Schedule s = scaled_to(training_preset(preset), episodes);
    EnvOptions eo;
    eo.mode = mode;
    eo.bins = 16;
    Environment env(g, eo);
    QParams q;
    q.seed = seed;
    QLearner learner(env, s, q);
    while (!learner.done()) learner.train_some(std::max<long>(1, learner.total_episodes() / 100));
    Policy p = learner.policy();
    const auto& ret = learner.returns();
    return {{"q_table_hash", q_table_hash(p)},
            {"episodes", learner.episodes_done()},
            {"steps", learner.steps_done()},
            {"returns", golden::bytes_digest(std::string_view(reinterpret_cast<const char*>(ret.data()), ret.size() * sizeof(double)))},
            {"policy_to_json", golden::bytes_digest(policy_to_json(p).dump())}};
}

json q_tables_golden(const MotionGraph& g) {
    json out;
    out["exp1_2000_seed1_paper"] = train_golden(g, "exp1", StateMode::Paper, 2000, 1);
    out["exp1_2000_seed1_relative"] = train_golden(g, "exp1", StateMode::Relative, 2000, 1);
    out["exp2-2_2000_seed1_paper"] = train_golden(g, "exp2-2", StateMode::Paper, 2000, 1);
    return out;
}

json frames_golden(const Motion& m) {
    const std::string b = encode_viewer_frames(m);
    ViewerFrames v = decode_viewer_frames(b);
    return {{"encode_viewer_frames", golden::bytes_digest(b)}, {"frames", v.frames}, {"joints", v.joints},
            {"fps", v.fps}, {"markers", v.markers}, {"name", m.name}};
}

template <class T> json vector_digest(const std::vector<T>& v) {
    return golden::bytes_digest(std::string_view(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T)));
}

json motion_digest(const Motion& m) {  // poses at full double precision
    return {{"frames", m.frames()}, {"joints", m.joints()},
            {"root_position", golden::bytes_digest(std::string_view(reinterpret_cast<const char*>(m.root_position.data()), m.root_position.size() * sizeof(Vec3)))},
            {"rotation", golden::bytes_digest(std::string_view(reinterpret_cast<const char*>(m.rotation.data()), m.rotation.size() * sizeof(Quat)))}};
}

json replay_golden(const Session::Replay& r) {
    return {{"frames", golden::bytes_digest(encode_viewer_frames(r.frames))}, {"trajectory", vector_digest(r.trajectory)},
            {"edge", vector_digest(r.edge)}, {"target", vector_digest(r.target)}, {"mean_reward", r.mean_reward},
            {"steps", r.steps}};
}

const MotionGraph& walker_graph(GraphBuildReport* report = nullptr) {
    static GraphBuildReport r;
    static MotionGraph g = build_motion_graph({make_walker()}, GraphParams{}, {}, &r);
    if (report) *report = r;
    return g;
}

const MotionGraph& subject16_graph(GraphBuildReport* report = nullptr) {
    static GraphBuildReport r;
    static MotionGraph g = build_motion_graph(load_motions(subject16_paths()), GraphParams{}, {}, &r);
    if (report) *report = r;
    return g;
}

}  // namespace

TEST(Golden, WalkerGraphBytes) {
    GraphBuildReport r;
    const MotionGraph& g = walker_graph(&r);
    golden::expect_matches_golden("graph_walker", graph_golden(g, r));
}

TEST(Golden, Subject16GraphBytes) {
    REQUIRE_SUBJECT16();
    GraphBuildReport r;
    const MotionGraph& g = subject16_graph(&r);
    golden::expect_matches_golden("graph_cmu16", graph_golden(g, r));
}

TEST(Golden, WalkerQTables) { golden::expect_matches_golden("q_walker", q_tables_golden(walker_graph())); }

TEST(Golden, Subject16QTables) {
    REQUIRE_SUBJECT16();
    golden::expect_matches_golden("q_cmu16", q_tables_golden(subject16_graph()));
}

// `mograph experiment paper` on the walker, shortened: one ratio (20 %), 1000 episodes, one seed,
// random starts, every experiment in both modes. Everything but the timings: the summary table,
// each configuration's metrics, and each figure's bytes.
TEST(Golden, WalkerExperimentTable) {
    ExperimentOptions opt;
    opt.ratios = {0.20};
    opt.episodes = 1000;
    opt.seeds = 1;
    opt.starts = {StartSpec{}};
    ExperimentReport rep = run_paper_experiments({make_walker()}, opt);
    json runs = json::object();
    for (const auto& c : rep.configs)
        runs[c.id] = {{"metrics", golden::with_long_arrays_hashed(golden::without_varying_fields(c.metrics))},
                      {"svg_first", golden::bytes_digest(c.svg_first)},
                      {"svg_last", golden::bytes_digest(c.svg_last)},
                      {"svg_curve", golden::bytes_digest(c.svg_curve)},
                      {"svg_replay", golden::bytes_digest(c.svg_replay)},
                      {"svg_horizon", golden::bytes_digest(c.svg_horizon)}};
    json files = json::array();
    for (const auto& f : rep.files()) files.push_back(f.first);
    golden::expect_matches_golden("experiment_walker",
                                  {{"summary", golden::with_long_arrays_hashed(golden::without_varying_fields(rep.summary))},
                                   {"runs", runs},
                                   {"files", files}});
}

TEST(Golden, WalkerViewerFrames) { golden::expect_matches_golden("frames_walker", frames_golden(make_walker())); }

TEST(Golden, Bvh07_01ViewerFrames) {
    MOGRAPH_REQUIRE_MOCAP("cmu/bvh/07_01.bvh");
    auto m = load_motions({test::mocap("cmu/bvh/07_01.bvh")});
    ASSERT_EQ(m.size(), 1u);
    golden::expect_matches_golden("frames_bvh_07_01", frames_golden(m[0]));
}

TEST(Golden, AsfAmc16_15ViewerFrames) {
    MOGRAPH_REQUIRE_MOCAP("cmu/asf_amc/16.asf");
    MOGRAPH_REQUIRE_MOCAP("cmu/asf_amc/16_15.amc");
    auto m = load_motions({test::mocap("cmu/asf_amc/16.asf"), test::mocap("cmu/asf_amc/16_15.amc")});
    ASSERT_EQ(m.size(), 1u);
    golden::expect_matches_golden("frames_asf_amc_16_15", frames_golden(m[0]));
}

TEST(Golden, C3d85_02ViewerFrames) {
    MOGRAPH_REQUIRE_MOCAP("cmu/c3d/85_02.c3d");
    auto m = load_motions({test::mocap("cmu/c3d/85_02.c3d")});
    ASSERT_EQ(m.size(), 1u);
    golden::expect_matches_golden("frames_c3d_85_02", frames_golden(m[0]));
}

// A rollout of the exact optimum (value iteration, relative mode: no learner involved) on the
// walker graph, and the motion synthesized from it (blended transitions) at double precision.
TEST(Golden, WalkerRolloutMotion) {
    const MotionGraph& g = walker_graph();
    EnvOptions o;
    o.mode = StateMode::Relative;
    Environment env(g, o);
    ViResult vi = value_iteration_relative(env);
    Policy p = vi_policy(env, vi);
    Schedule replay = parse_replay_schedule("4s:+x,4s:+z,4s:-x,2.5s:-z");
    RolloutResult r = rollout(env, p, replay);
    std::vector<int> step;
    std::vector<Pose> dense = dense_path(env, r.poses.front(), r.edges, &step);
    std::vector<double> dense_xz;
    for (const Pose& q : dense) dense_xz.insert(dense_xz.end(), {q.x, q.z, q.yaw});
    golden::expect_matches_golden(
        "rollout_walker",
        {{"value_iteration", {{"iterations", vi.iterations}, {"residual", vi.residual}, {"q", vector_digest(vi.q)}, {"v", vector_digest(vi.v)}}},
         {"q_table_hash", q_table_hash(p)},
         {"rollout_to_json", golden::with_long_arrays_hashed(rollout_to_json(r))},
         {"rollout_motion", motion_digest(rollout_motion(env, r, 0))},
         {"dense_path", vector_digest(dense_xz)},
         {"dense_path_step", vector_digest(step)}});
}

// The plain-data glue the browser and the server share (Session), in its JSON dialect: every
// reply of a fixed sequence of calls on the walker.
TEST(Golden, WalkerSession) {
    Session s;
    json out;
    out["01 load_walker"] = s.load_walker();
    out["02 build_graph {}"] = golden::with_long_arrays_hashed(s.build_graph(json::object()));  // nodes, edges: the graph view
    out["04 graph_json"] = golden::bytes_digest(s.graph_json());
    out["05 start_training relative"] = s.start_training({{"schedule", "exp2-2"}, {"mode", "relative"}, {"episodes", 1000}, {"seed", 1}});
    out["06 train_chunk 400"] = golden::with_long_arrays_hashed(s.train_chunk(400));
    out["07 train_chunk 1000"] = golden::with_long_arrays_hashed(s.train_chunk(1000));
    out["08 q_hash"] = s.q_hash();
    out["09 rollout 4s:+x,4s:+z,4s:-x"] = replay_golden(s.rollout("4s:+x,4s:+z,4s:-x"));
    out["10 export_bvh"] = golden::bytes_digest(s.export_bvh());
    const GridImage& pic = s.grid_image();  // painted by build_graph from its own grid pass (512 px at most)
    out["11 grid_image"] = {{"png", golden::bytes_digest(encode_png(pic))}, {"width", pic.width}, {"height", pic.height},
                            {"block", pic.block}, {"window", pic.window}, {"grey_scale", pic.grey_scale},
                            {"local_minima", pic.local_minima}, {"selected", pic.selected}, {"offset", pic.offset},
                            {"distance", vector_digest(pic.distance)}, {"mark", vector_digest(pic.mark)},
                            {"row_clip", vector_digest(pic.row_clip)}, {"row_frame", vector_digest(pic.row_frame)},
                            {"col_clip", vector_digest(pic.col_clip)}, {"col_frame", vector_digest(pic.col_frame)}};
    out["12 start_training paper"] = s.start_training({{"schedule", "300:+x,300:+z"}, {"mode", "paper"}, {"seed", 3},
                                                       {"max_steps", 30}, {"learning_rate", 0.2}, {"epsilon", 0.3}});
    out["13 train_chunk 1000"] = golden::with_long_arrays_hashed(s.train_chunk(1000));
    out["14 q_hash"] = s.q_hash();
    out["15 rollout 20:+x,20:+z seed 5"] = replay_golden(s.rollout("20:+x,20:+z", 5));
    out["16 value_iteration"] = s.value_iteration();
    out["17 rollout 3s:-z"] = replay_golden(s.rollout("3s:-z"));
    s.steer_reset();
    json steer = json::array();
    for (double a : {0.0, 0.0, 1.5707963267948966, 1.5707963267948966, 3.0, -1.0})
        steer.push_back(replay_golden(s.steer_step(a)));
    out["18 steer_step x6"] = steer;
    out["19 load_graph binary"] = golden::with_long_arrays_hashed(s.load_graph(graph_to_binary(walker_graph()), "walker.bin"));
    out["20 motions_json after load_graph"] = s.motions_json();
    golden::expect_matches_golden("session_walker", golden::without_varying_fields(out));
}
