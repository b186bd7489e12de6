// Session: the one glue layer the browser (wasm/bindings.cpp) and the server share. It holds the
// loaded motions, the motion graph, the learner and its policy, and speaks plain data and JSON,
// so a front end never touches core types directly. Every method throws mograph::InputError /
// ParseError on bad input and leaves the session as it was.
#pragma once
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "mograph/grid_image.hpp"
#include "mograph/motion.hpp"
#include "mograph/motion_io.hpp"
#include "mograph/progress.hpp"
#include "mograph/viewer_frames.hpp"

namespace mograph {

struct GraphColumns;  // params_json.hpp

class Session {
public:
    Session();
    ~Session();
    Session(const Session&) = delete;
    Session& operator=(const Session&) = delete;

    // ---- data ------------------------------------------------------------------------------
    // Replace the motions with the built-in walker / with these files (BVH, C3D, ASF then AMCs).
    // The graph and the learner are dropped. Returns motions_json().
    nlohmann::json load_walker();
    nlohmann::json load_files(const std::vector<NamedBytes>& files, const LoadOptions& options = {});
    // Replace the motions with motions built elsewhere (the page samples glTF/FBX clips with
    // three.js's loaders). Each is checked first (check_motion); nothing changes on error.
    nlohmann::json load_motions(std::vector<Motion> motions);
    // [{name, format, frames, fps, joints, duration, unit}, ...]
    nlohmann::json motions_json() const;
    int motion_count() const;
    const Motion& motion(int i) const;  // throws InputError for a bad index
    ViewerFrames motion_frames(int i) const;

    // ---- graph -----------------------------------------------------------------------------
    // params: graph params in the dialect of params_json.hpp ({fps, window_seconds, ...}, any
    // may be missing = default). Paints the grid picture (grid_image) from the build's own grid
    // pass when grid_size > 0 (its largest side). Returns graph_summary(elements), plus
    // "deprecated": [...] when old parameter names were used.
    nlohmann::json build_graph(const nlohmann::json& params, const Progress& progress = {}, int grid_size = 512,
                               bool elements = true);
    bool has_graph() const;
    // params_json.hpp's graph_summary_json (nodes and edges included unless elements = false:
    // graph_columns() has them as arrays), with the build's report and grid picture fields when
    // the graph was built here.
    nlohmann::json graph_summary(bool elements = true) const;
    GraphColumns graph_columns() const;
    std::string graph_json() const;  // the full graph (graph_io's graph_to_json)
    // Use a graph built elsewhere (the CLI's `graph build -o`, the server): JSON or binary bytes.
    // The motions become the graph's clips. Returns graph_summary().
    nlohmann::json load_graph(const std::string& bytes, const std::string& name = "<graph>");
    // The distance-grid picture (the seed's Fig.1: grey distances, local minima green, selected
    // transitions red) that the last build_graph painted, with per-pixel block minima for
    // hovering. A graph from load_graph has none (whoever built it, e.g. the server, serves its
    // picture): InputError.
    const GridImage& grid_image() const;

    // ---- learning --------------------------------------------------------------------------
    // spec: a training spec in the dialect of params_json.hpp ({schedule, episodes, mode, seed,
    // max_steps, mu, gamma, epsilon, gamma_per_second, bins, reward_joint, start}). Starts a fresh
    // learner; train_chunk continues it. Returns {episodes (total), schedule, mode, contexts},
    // plus "deprecated": [...] when old names were used.
    nlohmann::json start_training(const nlohmann::json& spec);
    // Runs up to n more episodes. Returns {done, total, finished, steps, returns: [...] per
    // episode run in this chunk}.
    nlohmann::json train_chunk(int n);
    // The same run and fields as plain data: the browser's worker calls this tens of times per
    // training, and its threaded module pays a call out to JavaScript per json value built.
    struct Chunk {
        int64_t done = 0, total = 0, steps = 0;
        bool finished = false;
        std::vector<double> returns;  // per episode run in this chunk
    };
    Chunk train_some(int n);
    std::string q_hash() const;  // hex FNV-1a of the Q-table; "" when not trained
    // Use a policy trained elsewhere: the server's GET /api/policies/{id} (its "request" gives
    // the reward joint, its first_episode / last_episode the training episodes that
    // training_episode() plays), or a bare policy_to_json. It must fit the current graph (graph_shape).
    // Returns {q_hash, mode, contexts, episodes, schedule}; replays then run on it as on a
    // policy trained here.
    nlohmann::json load_policy(const nlohmann::json& policy);
    // Exact optimum for relative mode; the policy switches to it. Returns {iterations, residual,
    // converged, mean_reward, q_hash}.
    nlohmann::json value_iteration();

    // ---- replay and steering ---------------------------------------------------------------
    // Rollout of the greedy policy under a replay schedule ("50:+x,50:+z"). The result is kept
    // for export_bvh(). Returns frames to draw plus per-frame data.
    struct Replay {
        ViewerFrames frames;
        std::vector<float> trajectory;     // frames x 3: root on the ground (y = 0)
        std::vector<int> edge;             // per frame: the graph edge being played
        std::vector<float> target;         // per frame: target direction (x, z), unit
        std::vector<int> segment;          // per frame: the schedule segment (target) being played
        std::vector<std::string> labels;   // per segment: its direction ("+x", "30deg")
        std::vector<double> angles;        // per segment: its direction (radians from +x toward +z)
        nlohmann::json metrics;            // experiment.hpp's replay_metrics (segments, closure, ...)
        double mean_reward = 0;
        int steps = 0;
    };
    Replay rollout(const std::string& replay_schedule, uint64_t seed = 1);
    // A training episode as it was played ("first" or "last": the seed's Fig.4-9 pairs), as
    // motion from where it started, in the Replay shape (metrics of a one-segment schedule, plus
    // "episode" (0-based) and "start_node"). Throws InputError when there is no trained learner
    // here nor a loaded policy document with episodes, or the last episode has not run (stopped).
    Replay training_episode(const std::string& which);
    std::string export_bvh() const;  // the last rollout's motion as BVH text
    // The last rollout's motion as an animated GLB (gltf_write.hpp, the CLI's export-gltf
    // writer); InputError when the build has no glTF writer.
    std::string export_glb(bool body = true) const;

    // Interactive steering (relative-mode policy): start somewhere, then one edge at a time
    // toward a world direction (radians about +Y, 0 = +x, pi/2 = +z).
    Replay steer_step(double target_angle);
    void steer_reset();

    // ---- looking inside ----------------------------------------------------------------------
    // The current policy's Q-values of every edge leaving `node`, for a target: context
    // {target_angle (radians from +x toward +z), yaw (relative mode: the character's heading;
    // default the node's own pose in its clip)}. Paper mode looks up the schedule direction
    // nearest the target, relative mode the bin of the target in the heading frame. Returns
    // {node, clip, frame, mode, context, context_label, target_angle, greedy (the table's
    // choice), steer (relative: steer_edge at the exact angle, else = greedy), edges: [{edge, to,
    // to_clip, to_frame, kind, frames, distance, q}]}.
    nlohmann::json node_q(int node, const nlohmann::json& context) const;

    // The distance grid's entry D(clip_a, frame_a, clip_b, frame_b) looked at (preview.hpp): both
    // windows (b aligned onto a by Eq.1), the blended transition clip (Eq.2-3), and the numbers
    // {clip_a, frame_a, clip_b, frame_b, clip_a_name, clip_b_name, window_frames, blend_frames,
    // distance, theta, theta_deg, x0, z0, edge (-1 when not in the graph), blended_frames}.
    // block > 1 looks at the smallest entry of that block (a pixel of the grid picture).
    struct Preview {
        ViewerFrames window_a, window_b, blended;
        nlohmann::json info;
    };
    Preview transition_preview(int clip_a, int frame_a, int clip_b, int frame_b, int block = 1) const;

    // The paper's experiments on the loaded motions: the same core call as `mograph experiment
    // paper` (run_paper_experiments), options in the dialect of params_json.hpp (label defaults
    // to the first motion's name). Returns {options (all filled in), summary (summary.json),
    // table (table.md), configs: [{id, plan}]} with each configuration's plan-view lines
    // (ExperimentConfig::plan). The graph and the learner here are left as they were.
    nlohmann::json run_experiments(const nlohmann::json& options, const Progress& progress = {}) const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace mograph
