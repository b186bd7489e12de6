// mograph synthesize GRAPH --random-walk N --seed S -o out.bvh : a path through the graph, played.
#include <cstdio>
#include <memory>

#include "commands.hpp"
#include "mograph/bvh.hpp"
#include "mograph/error.hpp"
#include "mograph/file_io.hpp"
#include "mograph/graph_io.hpp"
#include "mograph/kinematics.hpp"
#include "mograph/synthesis.hpp"

namespace mograph::cli {

MotionGraph load_graph_argument(const std::string& arg, ProgressBar* bar);  // cmd_train.cpp

namespace {

void run_synthesize(const std::string& graph_path, int steps, uint64_t seed, int start_node, const std::string& out) {
    ProgressBar bar;
    MotionGraph g = load_graph_argument(graph_path, &bar);  // a graph file, or `walker`
    const std::string who = base_name(graph_path);
    if (g.edge_count() == 0) throw InputError(who + ": the graph has no edges");
    std::vector<int> path = in_stage(who, "random walk", [&] { return random_walk(g, steps, seed, start_node); });
    if (path.empty()) throw InputError("the random walk took no edge (steps = 0?)");
    SynthesisTrace trace;
    Motion m = in_stage(who, "synthesis", [&] { return synthesize(g, path, {}, &trace); });
    int transitions = 0;
    for (int e : path) transitions += g.edges[e].kind == EdgeKind::Transition;
    write_file_atomic(out, write_bvh(m));
    std::printf("random walk: %zu edges (%d transitions), %d frames, %.1f s, %.1f m travelled; "
                "largest shared-frame mismatch %.1e m\nwrote %s\n",
                path.size(), transitions, m.frames(), m.duration(), distance_travelled(m), trace.max_join_error,
                out.c_str());
}

void setup_synthesize(CLI::App& app) {
    auto* cmd = app.add_subcommand("synthesize", "Play a random walk through a motion graph and write it as BVH");
    auto graph = std::make_shared<std::string>();
    auto steps = std::make_shared<int>(100);
    auto seed = std::make_shared<uint64_t>(1);
    auto start = std::make_shared<int>(-1);
    auto out = std::make_shared<std::string>("out.bvh");
    cmd->add_option("graph", *graph, "graph file (.json or .bin) from `mograph graph build`, or 'walker' for the built-in walker's graph")->required();
    cmd->add_option("--random-walk", *steps, "number of edges to walk");
    cmd->add_option("--seed", *seed, "random seed (same seed, same motion)");
    cmd->add_option("--start-node", *start, "node to start from (default: drawn from the seed)");
    cmd->add_option("-o,--output", *out, "BVH file to write");
    cmd->callback([=] { run_synthesize(*graph, *steps, *seed, *start, *out); });
}

}  // namespace
MOGRAPH_COMMAND("synthesize", setup_synthesize);
}  // namespace mograph::cli
