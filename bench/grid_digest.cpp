// Fingerprints of the grid and the transition search from raw files (core/grid_digest.hpp), as
// one JSON line, for comparing this build with the WASM module (tests/js/grid-bits.test.mjs) and
// for timing the grid the same way (tests/js/bench-grid-browser.mjs). MOGRAPH_SIMD picks the
// kernel variant.
//   grid_digest '{"threads": 1, "tiles": true, "graph": true}' [files: BVH, C3D, ASF then AMCs]
//   grid_digest '{"walker_frames": 20000, "tiles": false, "repeat": 3}'
// Exit 2 with the message on bad input.
#include <cstdio>
#include <string>
#include <vector>

#include "mograph/error.hpp"
#include "mograph/grid_digest.hpp"
#include "mograph/motion_io.hpp"
#include "mograph/synthetic.hpp"

int main(int argc, char** argv) {
    try {
        const nlohmann::json request = nlohmann::json::parse(argc > 1 ? argv[1] : "{}");
        std::vector<std::string> files(argv + (argc > 1 ? 2 : 1), argv + argc);
        std::vector<mograph::Motion> motions =
            files.empty() ? std::vector<mograph::Motion>{mograph::make_walker()} : mograph::load_motions(files);
        std::printf("%s\n", mograph::grid_digest_json(motions, request).dump().c_str());
        return 0;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "grid_digest: %s\n", e.what());
        return 2;
    }
}
