// Shared by experiment.cpp (one seed), experiment_runs.cpp (configurations, the report) and
// experiment_report.cpp (tables, verdicts): not a public header.
#pragma once
#include <chrono>
#include <string>
#include <vector>

#include "mograph/experiment.hpp"
#include "mograph/svg_plot.hpp"
#include "mograph/value_iteration.hpp"

namespace mograph::detail {

double seconds_since(std::chrono::steady_clock::time_point t0);
double deg(double rad);
std::string pct(double ratio);
std::string config_id(const std::string& experiment, double ratio, StateMode mode, const StartSpec& start);

// What every seed of one configuration shares.
struct ConfigSetup {
    const MotionGraph* g = nullptr;
    const Environment* env = nullptr;    // in the configuration's mode
    const ViResult* vi = nullptr;        // relative mode: the exact optimum of the bin model
    const ExperimentOptions* opt = nullptr;
    std::string id, experiment;
    StateMode mode = StateMode::Paper;
    double ratio = 0;
    StartSpec start;
    Schedule training, horizon, replay, square, heading;
    StartState eval;                     // where every replay starts
};

// Relative mode: the exact optimum of the bin model (value iteration); paper mode has none.
ViResult mode_values(const Environment& env, StateMode mode, const ExperimentOptions& opt);

ConfigSetup make_config(const MotionGraph& g, const Environment& env, const ViResult* vi, const std::string& experiment,
                        double ratio, const StartSpec& start, const ExperimentOptions& opt);
// Rollout options of every replay: from c.eval, the configured steering and course.
RolloutOptions eval_options(const ConfigSetup& c);

// One seed: its metrics (with "headline") and what the figures draw.
struct SeedOutcome {
    nlohmann::json metrics;
    std::string q_hash;
    EpisodeTrace first, last;
    RolloutResult horizon, replay;
    std::vector<double> returns;
};
SeedOutcome run_seed(const ConfigSetup& c, uint64_t seed, const Progress& progress);

struct Figures {
    std::string first, last, curve, replay, horizon;
};
// Every seed's trajectories overlaid, the first seed's drawn bold and frame by frame.
Figures draw_figures(const ConfigSetup& c, const std::vector<SeedOutcome>& seeds);
TrajectoryLine figure_line(const Environment& env, const std::vector<Pose>& poses, const std::vector<int>& edges,
                           const std::vector<int>& seg_of_step, bool dense);
std::vector<std::string> labels_of(const Schedule& s);

// Aggregation over seeds: per headline key, {mean, lo, hi, sd, n} (lo/hi null without an interval).
nlohmann::json stats_of(const std::vector<nlohmann::json>& runs);
// The verdicts of a report's summary: protocol, 2-1 against 2-2, heading (experiment_report.cpp).
nlohmann::json verdicts_of(const ExperimentReport& rep, const ExperimentOptions& opt);

}  // namespace mograph::detail
