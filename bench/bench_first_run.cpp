// The page's first run, natively: the calls the browser's worker makes (web/worker.js) on the
// built-in walker, timed as the worker times them: Session::build_graph with the 512-pixel grid
// picture the page shows and the summary's nodes and edges as columns (the bindings'
// buildGraphColumns), then exp 1's 10000 episodes in chunks of 250 (Session::train_some). The
// CLI's stage timings leave out the picture and the summary the page gets, so this is the native
// figure the browser's first build and training compare with like for like
// (tests/js/bench-cold-browser.mjs). The first run is a fresh process's (new memory, cold caches:
// what a fresh browser's worker meets too); the warm run repeats it in the same process.
//   bench_first_run        prints both runs; never asserts
#include <chrono>
#include <cstdio>

#include "mograph/params_json.hpp"
#include "mograph/session.hpp"

using namespace mograph;

namespace {

struct Run {
    double build_ms = 0, train_ms = 0;
    double graph_ms = 0, grid_ms = 0;  // the core's own clock: the graph build and its grid stage
    std::string q_hash;
};

double ms_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

// The worker's buildGraph and train commands with the page's defaults: the form's graph params
// (index.html, panels/data.js readParams) and training spec (main.js readSpec, preset exp 1).
Run page_run() {
    Session s;
    s.load_walker();
    Run r;
    const nlohmann::json params = {{"window_seconds", 0.333}, {"ratio", 0.2}, {"threshold", 0}, {"blend_seconds", 0}, {"fps", 30}};
    auto t0 = std::chrono::steady_clock::now();
    const nlohmann::json summary = s.build_graph(params, {}, 512, /*elements=*/false);  // as buildGraphColumns
    const GraphColumns columns = s.graph_columns();
    r.build_ms = ms_since(t0);
    r.graph_ms = 1e3 * summary["report"]["seconds"].get<double>();
    r.grid_ms = 1e3 * summary["report"]["stage_seconds"]["grid"].get<double>();
    s.start_training({{"schedule", "10000:+x"}, {"mode", "relative"}, {"seed", 1}, {"max_steps", 50}, {"start", "random"}});
    for (bool done = false; !done;) {
        t0 = std::chrono::steady_clock::now();
        done = s.train_some(250).finished;
        r.train_ms += ms_since(t0);
    }
    r.q_hash = s.q_hash();
    return r;
}

}  // namespace

int main() {
    const Run first = page_run(), warm = page_run();
    std::printf("walker, the page's calls natively (grid picture 512 px, exp 1, 10000 episodes in chunks of 250), q hash %s\n",
                first.q_hash.c_str());
    std::printf("first run: build %.1f ms, training %.1f ms\n", first.build_ms, first.train_ms);
    std::printf("first run's build: graph %.1f ms, its grid %.1f ms\n", first.graph_ms, first.grid_ms);
    std::printf("warm run: build %.1f ms, training %.1f ms\n", warm.build_ms, warm.train_ms);
    return first.q_hash == warm.q_hash ? 0 : 1;
}
