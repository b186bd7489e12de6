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
    // [{name, format, frames, fps, joints, duration, unit}, ...]
    nlohmann::json motions_json() const;
    int motion_count() const;
    const Motion& motion(int i) const;  // throws InputError for a bad index
    ViewerFrames motion_frames(int i) const;

    // ---- graph -----------------------------------------------------------------------------
    // params: {fps, window, ratio, threshold, blend} (seconds; any may be missing = default).
    // Paints the grid picture (grid_image) on the way when grid_size > 0 (its largest side).
    // Returns graph_summary(): {nodes, edges, transitions, clips, frames, seconds, ...}.
    nlohmann::json build_graph(const nlohmann::json& params, const Progress& progress = {}, int grid_size = 512);
    bool has_graph() const;
    nlohmann::json graph_summary() const;
    // Nodes and edges for a graph view: {nodes:[{id, clip, frame}], edges:[{id, from, to, kind,
    // frames, distance}]} (every node and edge kept after the SCC prune).
    nlohmann::json graph_view_json() const;
    std::string graph_json() const;  // the full graph (graph_io's graph_to_json)
    // Use a graph built elsewhere (the CLI's `graph build -o`, the server): JSON or binary bytes.
    // The motions become the graph's clips. Returns graph_summary().
    nlohmann::json load_graph(const std::string& bytes, const std::string& name = "<graph>");

    // The distance-grid picture (the seed's Fig.1: grey distances, local minima green, selected
    // transitions red) that the last build_graph painted from its own grid pass, at most
    // grid_size pixels a side, with per-pixel block minima for hovering. A graph from load_graph
    // has none (whoever built it, e.g. the server, serves its picture): InputError.
    const GridImage& grid_image() const;

    // ---- learning --------------------------------------------------------------------------
    // spec: {schedule: "exp1" | "2500:+x,2500:+z" ..., mode: "paper" | "relative", seed,
    // episodes (0 = from the schedule), max_steps, epsilon, learning_rate, gamma, bins}.
    // Starts a fresh learner; train_chunk continues it. Returns {episodes: total}.
    nlohmann::json start_training(const nlohmann::json& spec);
    // Runs up to n more episodes. Returns {done, total, finished, returns: [...] per episode run
    // in this chunk}.
    nlohmann::json train_chunk(int n);
    std::string q_hash() const;  // hex FNV-1a of the Q-table; "" when not trained
    // Use a policy trained elsewhere (the server's GET /api/policies/{id}, or its "policy" field:
    // policy_to_json). It must fit the current graph (graph_shape). Returns {hash, mode,
    // contexts, episodes, schedule}; replays then run on it as on a policy trained here.
    nlohmann::json load_policy(const nlohmann::json& policy);
    // Exact optimum for relative mode: {iterations, max_delta}; the policy switches to it.
    nlohmann::json value_iteration();

    // Rollout of the greedy policy under a replay schedule ("50:+x,50:+z"). The result is kept
    // for export_bvh(). Returns frames to draw plus per-frame data.
    struct Replay {
        ViewerFrames frames;
        std::vector<float> trajectory;     // frames x 3: root on the ground (y = 0)
        std::vector<int> edge;             // per frame: the graph edge being played
        std::vector<float> target;         // per frame: target direction (x, z), unit
        double mean_reward = 0;
        int steps = 0;
    };
    Replay rollout(const std::string& replay_schedule, uint64_t seed = 1);
    std::string export_bvh() const;  // the last rollout's motion as BVH text

    // Interactive steering (relative-mode policy): start somewhere, then one edge at a time
    // toward a world direction (radians about +Y, 0 = +x, pi/2 = +z).
    Replay steer_step(double target_angle);
    void steer_reset();

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace mograph
