// The experiment over seeds: schedules at the horizon, determinism of the table, the README
// block, overlaid figures, and relative mode's heading on the walker and the CMU walks.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

#include "mograph/asf_amc.hpp"
#include "mograph/error.hpp"
#include "mograph/experiment.hpp"
#include "mograph/svg_plot.hpp"
#include "mograph/synthetic.hpp"
#include "cmu16.hpp"
#include "test_support.hpp"

using namespace mograph;

namespace {

ExperimentOptions small_options() {
    ExperimentOptions o;
    o.ratios = {0.2};
    o.episodes = 400;
    o.seeds = 3;
    o.label = "walker";
    return o;
}

nlohmann::json without_timing(nlohmann::json s) {
    s.erase("timing");
    return s;
}

size_t count_of(const std::string& text, const std::string& what) {
    size_t n = 0;
    for (size_t p = text.find(what); p != std::string::npos; p = text.find(what, p + 1)) ++n;
    return n;
}

// Relative exp 1 only, `seeds` seeds with random starts: the heading verdict of each ratio.
nlohmann::json heading_of(const std::vector<Motion>& clips, std::vector<double> ratios, const char* what) {
    ExperimentOptions o;
    o.ratios = ratios;
    o.experiments = {"exp1"};
    o.modes = {StateMode::Relative};
    o.starts = {StartSpec{}};
    ExperimentReport rep = run_paper_experiments(clips, o);
    const auto& h = rep.summary["verdicts"]["heading"];
    for (const auto& x : h)
        std::printf("%s %g %%: |heading error| %.2f [%.2f, %.2f] deg over %d seeds, worst %.2f; bin lookup %.2f; exact optimum %.2f\n",
                    what, 100 * x["ratio"].get<double>(), x["abs_error_deg"]["mean"].get<double>(),
                    x["abs_error_deg"]["lo"].get<double>(), x["abs_error_deg"]["hi"].get<double>(),
                    x["abs_error_deg"]["n"].get<int>(), x["worst_deg"].get<double>(),
                    x["abs_error_bins_deg"]["mean"].get<double>(), x["optimum_abs_error_deg"].get<double>());
    return h;
}

}  // namespace

TEST(PaperReport, HorizonSchedulesPlayEachDirectionForTheTrainingHorizon) {
    EXPECT_EQ(horizon_schedule_for("exp1", 50), "50:+x");
    EXPECT_EQ(horizon_schedule_for("exp2-2", 50), "50:+x,50:+z,50:-x,50:-z");
    EXPECT_EQ(horizon_schedule_for("exp2-1", 7), "7:+x,7:+z,7:-x,7:-z,7:-x,7:+z,7:+x,7:-z");
    EXPECT_THROW(horizon_schedule_for("exp3", 50), InputError);
    EXPECT_THROW(horizon_schedule_for("exp1", 0), InputError);
}

TEST(PaperReport, SameSeedsGiveTheSameTableBytes_OtherSeedsDoNot) {
    const std::vector<Motion> clips{make_walker()};
    ExperimentOptions o = small_options();
    ExperimentReport a = run_paper_experiments(clips, o), b = run_paper_experiments(clips, o);
    const std::string ta = paper_results_markdown({a.summary}), tb = paper_results_markdown({b.summary});
    EXPECT_EQ(ta, tb);
    EXPECT_EQ(without_timing(a.summary).dump(), without_timing(b.summary).dump());
    auto fa = a.files(), fb = b.files();
    ASSERT_EQ(fa.size(), fb.size());
    for (size_t i = 0; i < fa.size(); ++i) {
        ASSERT_EQ(fa[i].first, fb[i].first);
        if (fa[i].first.find(".json") != std::string::npos) continue;  // run times inside
        EXPECT_EQ(fa[i].second, fb[i].second) << fa[i].first;
    }
    o.q.seed = 4;
    ExperimentReport c = run_paper_experiments(clips, o);
    EXPECT_NE(paper_results_markdown({c.summary}), ta);
    // 3 experiments x 2 modes x 2 starts; one table row per mode and start.
    EXPECT_EQ(a.configs.size(), 12u);
    EXPECT_EQ(count_of(ta, "\n| walker | 20 % |"), 4u);
    const std::string header = ta.substr(ta.find("| data |"), ta.find('\n', ta.find("| data |")) - ta.find("| data |"));
    EXPECT_EQ(count_of(header, "|"), 12u);
    for (size_t p = ta.find("\n| walker"); p != std::string::npos; p = ta.find("\n| walker", p + 1))
        EXPECT_EQ(count_of(ta.substr(p + 1, ta.find('\n', p + 1) - p - 1), " | "), 10u);
}

TEST(PaperReport, RelativeRandomStartsLearnOneTableForEverySchedule) {
    // Relative mode with random starts draws the same numbers whatever the schedule, so exp 2-1
    // and exp 2-2 are the same policy and the verdict must say so, not "no difference".
    ExperimentOptions o = small_options();
    o.modes = {StateMode::Relative};
    ExperimentReport rep = run_paper_experiments({make_walker()}, o);
    const auto& sq = rep.summary["verdicts"]["square"];
    ASSERT_EQ(sq.size(), 2u);
    EXPECT_EQ(sq[0]["start"], "random");
    EXPECT_EQ(sq[0]["verdict"], "identical policies");
    EXPECT_EQ(sq[1]["start"], "fixed");
    EXPECT_TRUE(sq[1]["verdict"] == "no significant difference" || sq[1]["verdict"] == "2-2 closes the square better" ||
                sq[1]["verdict"] == "2-1 closes the square better");
    EXPECT_FALSE(rep.summary["verdicts"]["protocol"].is_object());  // needs paper mode
}

TEST(PaperReport, MarkedBlockIsReplacedAndMissingMarkersAreErrors) {
    const std::string text = "# R\nintro\n<!-- paper-results:begin -->\nold\nrows\n<!-- paper-results:end -->\nafter\n";
    EXPECT_EQ(replace_marked_block(text, "paper-results", "new"),
              "# R\nintro\n<!-- paper-results:begin -->\nnew\n<!-- paper-results:end -->\nafter\n");
    EXPECT_EQ(replace_marked_block(replace_marked_block(text, "paper-results", "x\n"), "paper-results", "x\n"),
              replace_marked_block(text, "paper-results", "x\n"));
    try {
        replace_marked_block("no markers\n", "paper-results", "x");
        FAIL();
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("<!-- paper-results:begin -->"), std::string::npos);
    }
    EXPECT_THROW(replace_marked_block("<!-- paper-results:begin -->\nx\n", "paper-results", "x"), InputError);
}

TEST(PaperReport, FiguresOverlayEverySeedFaintly) {
    std::vector<Pose> a = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}}, b = {{0, 0, 0}, {0, 1, 0}, {0, 2, 0}};
    const std::string one = trajectories_svg({{a, {0, 0}}}, {"+x"}, "t");
    EXPECT_EQ(one, trajectory_svg(a, {0, 0}, {"+x"}, "t"));
    const std::string two = trajectories_svg({{a, {0, 0}}, {b, {0, 0}}}, {"+x"}, "t");
    EXPECT_EQ(count_of(two, "<polyline"), 2u);
    EXPECT_EQ(count_of(two, "stroke-opacity=\"0.25\""), 1u);       // the second seed, faint
    EXPECT_LT(two.find("stroke-opacity=\"0.25\""), two.find("stroke-opacity=\"1.00\""));  // drawn underneath
    EXPECT_EQ(count_of(two, "target +x"), 1u);                      // one legend entry
    EXPECT_EQ(count_of(two, ">start<"), 1u);
    const std::string curves = learning_curves_svg({{1, 2, 3, 4}, {2, 2, 2, 2}}, 2, "c");
    EXPECT_NE(curves.find("each seed (2)"), std::string::npos);
    EXPECT_NE(curves.find("mean over seeds"), std::string::npos);
}

TEST(PaperReport, BadOptionsAreClearErrors) {
    ExperimentOptions o = small_options();
    o.seeds = 0;
    EXPECT_THROW(run_paper_experiments({make_walker()}, o), InputError);
    o = small_options();
    o.starts.clear();
    EXPECT_THROW(run_paper_experiments({make_walker()}, o), InputError);
    o = small_options();
    o.experiments = {"exp7"};
    EXPECT_THROW(run_paper_experiments({make_walker()}, o), InputError);
}

TEST(PaperReport, Walker_RelativeExp1HoldsItsHeadingWithin3Degrees) {
    for (const auto& x : heading_of({make_walker()}, {0.2, 0.5}, "walker")) {
        EXPECT_EQ(x["abs_error_deg"]["n"], 20);
        EXPECT_LE(x["worst_deg"].get<double>(), 3.0) << "ratio " << x["ratio"];
        EXPECT_LE(x["abs_error_deg"]["hi"].get<double>(), 3.0);
    }
}

TEST(PaperReport, Cmu16Walks_RelativeExp1HoldsItsHeadingWithin3Degrees) {
    std::vector<Motion> clips;
    test::load_subject16_walks(clips);
    if (IsSkipped() || HasFatalFailure()) return;
    for (const auto& x : heading_of(clips, {0.2, 0.5}, "CMU 16")) {
        EXPECT_LE(x["worst_deg"].get<double>(), 3.0) << "ratio " << x["ratio"];
        EXPECT_LE(x["abs_error_deg"]["hi"].get<double>(), 3.0);
    }
}
