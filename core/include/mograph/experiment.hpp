// The paper's experiments in one call (seed §4): exp 1, exp 2-1 and exp 2-2, for selection
// ratios 20 / 25 / 50 %, in paper mode (the seed's state) and relative mode (ours). Per run:
// the trajectories of the first and the last training episode (Fig.4-9), the learning curve, a
// greedy replay of the schedule's directions, and metrics. Everything is computed here and
// returned as file contents; front ends only write them.
#pragma once
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "mograph/environment.hpp"
#include "mograph/motion_graph.hpp"
#include "mograph/progress.hpp"
#include "mograph/q_learning.hpp"

namespace mograph {

struct ExperimentOptions {
    std::vector<double> ratios{0.20, 0.25, 0.50};
    std::vector<std::string> experiments{"exp1", "exp2-1", "exp2-2"};
    std::vector<StateMode> modes{StateMode::Paper, StateMode::Relative};
    long episodes = 10000;          // the presets are scaled to this many episodes
    QParams q;                      // steps per episode, mu, gamma, epsilon, seed
    int bins = 16;                  // relative mode
    GraphParams graph;              // graph parameters (ratio is set per run)
    double replay_seconds = 12.0;   // each direction of the greedy replay lasts this long
    int start_node = 0;             // where the greedy replay starts
};

// The greedy replay of an experiment: exp1 -> +x for 4 segments' time; exp2-1 -> its 8
// directions; exp2-2 -> x, z, -x, -z (the square). "Ts:dir,..." with T = replay_seconds.
std::string replay_schedule_for(const std::string& experiment, double replay_seconds);

struct ExperimentRun {
    std::string id;                 // "exp2-2_r25_paper"
    std::string experiment;
    StateMode mode = StateMode::Paper;
    double ratio = 0;
    nlohmann::json metrics;
    std::string svg_first, svg_last, svg_curve, svg_replay;
    std::string q_hash;
};

// One run on a graph already built (ratio is informative here).
ExperimentRun run_experiment(const MotionGraph& g, const std::string& experiment, StateMode mode, double ratio,
                             const ExperimentOptions& opt, const Progress& progress = {});

struct ExperimentReport {
    std::vector<ExperimentRun> runs;
    nlohmann::json summary;         // graph sizes per ratio, every run's key metrics, options
    // Relative paths (under the output folder) and their contents: <id>/*.svg, <id>/metrics.json,
    // summary.json, index.html.
    std::vector<std::pair<std::string, std::string>> files() const;
};

// Builds the graph for each ratio from `clips` and runs every experiment and mode on it.
ExperimentReport run_paper_experiments(const std::vector<Motion>& clips, const ExperimentOptions& opt,
                                       const Progress& progress = {});

// The page showing every figure of every run side by side with its numbers.
std::string experiment_index_html(const ExperimentReport& r);

}  // namespace mograph
