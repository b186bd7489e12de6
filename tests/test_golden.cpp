// Golden outputs of the core, recorded before the issue-10 refactor (tests/golden.hpp): graph
// bytes, Q-tables, the paper-experiment table and viewer-frame bytes must stay bit for bit.
#include <gtest/gtest.h>

#include <algorithm>

#include "golden.hpp"
#include "mograph/experiment.hpp"
#include "mograph/graph_build.hpp"
#include "mograph/graph_io.hpp"
#include "mograph/motion_io.hpp"
#include "mograph/policy.hpp"
#include "mograph/q_learning.hpp"
#include "mograph/schedule.hpp"
#include "mograph/session.hpp"
#include "mograph/synthetic.hpp"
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

json report_json(const GraphBuildReport& r) {  // every field but stage_seconds (timings)
    return {{"clips", r.clips}, {"frames", r.frames}, {"window_frames", r.window_frames},
            {"blend_frames", r.blend_frames}, {"pairs", r.pairs}, {"local_minima", r.local_minima},
            {"selected", r.selected}, {"transitions_skipped", r.transitions_skipped},
            {"nodes_before", r.nodes_before}, {"edges_before", r.edges_before},
            {"transition_edges_before", r.transition_edges_before}, {"nodes_after", r.nodes_after},
            {"edges_after", r.edges_after}, {"transition_edges_after", r.transition_edges_after},
            {"frames_kept", r.frames_kept}, {"frames_kept_share", r.frames_kept_share}, {"message", r.message}};
}

// The graph as the CLI builds it (default GraphParams): its two file formats byte for byte, the
// summary (long arrays hashed per column) and the build report.
json graph_golden(const MotionGraph& g, const GraphBuildReport& r) {
    return {{"graph_to_binary", golden::bytes_digest(graph_to_binary(g))},
            {"graph_to_json", golden::bytes_digest(graph_to_json(g))},
            {"graph_summary_json", golden::with_long_arrays_hashed(graph_summary_json(g))},
            {"report", report_json(r)}};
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

// `mograph experiment paper` on the walker, shortened: one ratio (20 %), 1000 episodes, every
// experiment in both modes. Everything but the timings: the summary table, each run's metrics,
// and each figure's bytes.
TEST(Golden, WalkerExperimentTable) {
    ExperimentOptions opt;
    opt.ratios = {0.20};
    opt.episodes = 1000;
    ExperimentReport rep = run_paper_experiments({make_walker()}, opt);
    json runs = json::object();
    for (const auto& r : rep.runs)
        runs[r.id] = {{"metrics", golden::with_long_arrays_hashed(golden::without_varying_fields(r.metrics))},
                      {"q_hash", r.q_hash},
                      {"svg_first", golden::bytes_digest(r.svg_first)},
                      {"svg_last", golden::bytes_digest(r.svg_last)},
                      {"svg_curve", golden::bytes_digest(r.svg_curve)},
                      {"svg_replay", golden::bytes_digest(r.svg_replay)}};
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
