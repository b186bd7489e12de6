// The paper's experiments in one call (seed §4): exp 1, exp 2-1 and exp 2-2, for selection
// ratios 20 / 25 / 50 %, in paper mode (the seed's state) and relative mode (ours), with random
// and fixed episode starts, each configuration over N seeds. Everything is computed here and
// returned as file contents; front ends only write them.
//
// What one seed of one configuration measures (metrics of ExperimentRun, "headline" numbers):
//   training: the mean reward per step of episode 1 and of the last episode (the seed's figures),
//     and of the last 100 episodes (the learning curve's end).
//   horizon: the greedy policy at the training horizon, max_steps steps per direction of the
//     schedule from the start state, each direction played from where the previous one ended
//     (exp 1: 50 steps of +x; exp 2-2: 50 of x, z, -x, -z): mean reward per direction, the turn
//     of the walked direction at each change, closure = end distance / path length.
//   replay: the same policy beyond the training horizon, replay_seconds per direction.
//   square (exp 2-1 and 2-2): the horizon replay of the square x, z, -x, -z: closure and the mean
//     |turn - 90 deg|, to compare the two schedules on the seed's claim that 2-2 draws a cleaner 口.
//   heading (exp 1): the angle between the asked direction and the displacement over a
//     heading_seconds replay that follows heading_lead_in seconds of walking the same way (the turn
//     onto the course is not part of holding it); relative mode also with the bin lookup.
// Every replay starts at the fixed start state (Environment::fixed_start), whatever the training
// protocol, so both protocols are judged from the same state.
#pragma once
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "mograph/environment.hpp"
#include "mograph/motion_graph.hpp"
#include "mograph/progress.hpp"
#include "mograph/q_learning.hpp"
#include "mograph/rollout.hpp"

namespace mograph {

struct ExperimentOptions {
    std::vector<double> ratios{0.20, 0.25, 0.50};
    std::vector<std::string> experiments{"exp1", "exp2-1", "exp2-2"};
    std::vector<StateMode> modes{StateMode::Paper, StateMode::Relative};
    std::vector<StartSpec> starts{StartSpec{}, StartSpec{StartSpec::Kind::Fixed, -1}};
    int seeds = 20;                 // each configuration runs seeds q.seed, q.seed + 1, ...
    long episodes = 10000;          // the presets are scaled to this many episodes
    QParams q;                      // steps per episode (the training horizon), mu, gamma, epsilon,
                                    // first seed; q.start is what run_experiment uses
    int bins = 16;                  // relative mode
    GraphParams graph;              // graph parameters (ratio is set per run)
    double replay_seconds = 12.0;   // each direction of the replay beyond the horizon
    double heading_seconds = 30.0;  // the heading-error replay (exp 1) ...
    double heading_lead_in = 5.0;   // ... after this many seconds toward the same direction
    Steering steering = Steering::ExactAngle;  // relative-mode replays (rollout.hpp)
    double course_lookahead = 3.0;             // relative-mode replays: metres, 0 = direction only
    std::string label;              // the data's name in tables ("walker", "CMU 16")
};

// The replay beyond the horizon: exp1 -> +x for 4 segments' time; exp2-1 -> its 8 directions;
// exp2-2 -> x, z, -x, -z (the square). "Ts:dir,..." with T = replay_seconds.
std::string replay_schedule_for(const std::string& experiment, double replay_seconds);
// The replay at the training horizon: the preset's directions in order, `steps` steps each
// ("50:+x,50:+z,50:-x,50:-z" for exp2-2).
std::string horizon_schedule_for(const std::string& experiment, int steps);

// What a replay did, as every experiment reports it (and the page's runs): {label, schedule,
// steps, duration, mean_reward, per_direction: [{direction, mean_reward, steps}], segments:
// [{target, walked_angle_deg, mean_reward, steps, length}], turns_deg, path_length, end_distance,
// end_distance_over_path}.
nlohmann::json replay_metrics(const RolloutResult& r, const Schedule& replay, const char* label);

// One seed of one configuration.
struct ExperimentRun {
    std::string id;                 // "exp2-2_r25_paper" (random starts), "exp2-2_r25_paper_fixed"
    std::string experiment;
    StateMode mode = StateMode::Paper;
    double ratio = 0;
    StartSpec start;
    nlohmann::json metrics;         // training, horizon, replay, square, heading, ...; "headline":
                                    // the flat numbers aggregated over seeds
    std::string svg_first, svg_last, svg_curve, svg_replay, svg_horizon;  // run_experiment only
    std::string q_hash;
};

// One run on a graph already built (ratio is informative here): seed opt.q.seed, start opt.q.start.
ExperimentRun run_experiment(const MotionGraph& g, const std::string& experiment, StateMode mode, double ratio,
                             const ExperimentOptions& opt, const Progress& progress = {});

// One configuration (experiment, mode, ratio, start) over opt.seeds seeds.
struct ExperimentConfig {
    std::string id, experiment;
    StateMode mode = StateMode::Paper;
    double ratio = 0;
    StartSpec start;
    std::vector<nlohmann::json> runs;   // each seed's metrics
    nlohmann::json metrics;             // "stats": per headline number {mean, lo, hi, sd, n}; "runs"; ...
    std::string svg_first, svg_last, svg_curve, svg_replay, svg_horizon;  // every seed, the first drawn bold
    // The first seed's bold lines as plan-view data (plan_data.hpp), for the page's small
    // multiples: {first, last, horizon} (training episode 1, the last one, the horizon replay).
    // Not written by files().
    nlohmann::json plan;
};

struct ExperimentReport {
    std::vector<ExperimentConfig> configs;
    nlohmann::json summary;         // options, graph sizes per ratio, every configuration's stats,
                                    // the verdicts; timings only under "timing"
    // Relative paths (under the output folder) and their contents: <id>/*.svg, <id>/metrics.json,
    // summary.json, table.md, index.html.
    std::vector<std::pair<std::string, std::string>> files() const;
};

// Builds the graph for each ratio from `clips` and runs every configuration on it.
ExperimentReport run_paper_experiments(const std::vector<Motion>& clips, const ExperimentOptions& opt,
                                       const Progress& progress = {});

// The page showing every figure of every configuration side by side with its numbers.
std::string experiment_index_html(const ExperimentReport& r);

// Markdown for the README's "Reproducing the paper" results from one or more summaries (one per
// data set, in order): the table (mean ± 95 % half-width over seeds) and the verdicts. No timings,
// so the same seeds give the same bytes.
std::string paper_results_markdown(const std::vector<nlohmann::json>& summaries);

// `text` with the lines between the marker lines `<!-- NAME:begin -->` and `<!-- NAME:end -->`
// replaced by `block`. Throws InputError when a marker is missing (naming it).
std::string replace_marked_block(const std::string& text, const std::string& name, const std::string& block);

}  // namespace mograph
