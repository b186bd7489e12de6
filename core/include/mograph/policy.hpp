// A learned Q-table and the greedy policy it implies, with (de)serialization and a stable hash.
// Layout: q[ctx * edges + e] = Q((from-node of e, ctx), e), where ctx is the direction index
// (paper mode) or the relative-angle bin (relative mode). Indexing by edge keeps the table dense
// even though nodes have different numbers of out-edges.
#pragma once
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "mograph/environment.hpp"
#include "mograph/motion_graph.hpp"

namespace mograph {

struct Policy {
    StateMode mode = StateMode::Paper;
    int bins = 16;                      // relative mode
    std::vector<double> directions;     // paper mode: the schedule's directions (radians)
    int nodes = 0, edges = 0;
    std::vector<double> q;              // contexts() * edges
    std::string graph_shape;            // graph_shape_hash() of the graph it was trained on ("" = unknown)
    // Provenance (informative, kept in the JSON).
    std::string schedule;
    uint64_t seed = 0;
    std::string start = "random";       // start_text() of the training episodes' start (StartSpec)
    double mu = 0, gamma = 0, epsilon = 0;
    bool gamma_per_second = false;
    int episodes = 0, max_steps = 0;

    int contexts() const { return mode == StateMode::Paper ? int(directions.size()) : bins; }
    double at(int ctx, int e) const { return q[size_t(ctx) * size_t(edges) + size_t(e)]; }
    // Greedy edge out of `node` in context ctx: the largest Q, ties to the lowest edge index
    // (deterministic, no random draw, so a replay is reproducible from the table alone).
    int greedy_edge(const MotionGraph& g, int node, int ctx) const;
};

// Relative mode at run time, for the target at the exact angle rho in the heading frame (not
// rounded to a bin): the edge maximising Eq.4 at rho plus the discounted value of where it leads,
// gamma_e V(to, rho + dyaw_e), with V(n, .) = max over n's edges of Q(bin, .) interpolated linearly
// between the two nearest bin centres. Rounding to a bin makes every angle within +-half a bin
// look the same, so a policy that looks up bins drifts by up to half a bin (11 deg at 16 bins);
// this choice feels every degree. gamma_e is the policy's gamma (gamma^duration with
// gamma_per_second). Ties go to the lowest edge index.
int steer_edge(const Environment& env, const Policy& p, int node, double rho);

// V(node, rho) of a relative policy, interpolated between the two nearest bin centres.
double interpolated_value(const Environment& env, const Policy& p, int node, double rho);

// FNV-1a over the node and edge counts, mode, contexts and the raw bytes of every Q value.
std::string q_table_hash(const Policy& p);

// FNV-1a over the node count and every edge's (from, to): two graphs with the same counts but
// different wiring differ.
std::string graph_shape_hash(const MotionGraph& g);

// Throws InputError when the policy was not trained on a graph of this shape.
void check_policy_matches(const Policy& p, const MotionGraph& g);

nlohmann::json policy_to_json(const Policy& p);
// Validates every field; throws ParseError(file, 0, "field 'q': ...") naming the field.
Policy policy_from_json(const nlohmann::json& j, const std::string& file = "<memory>");
Policy policy_from_text(std::string_view text, const std::string& file = "<memory>");

}  // namespace mograph
