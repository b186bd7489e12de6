// The JSON dialect of params_json.hpp.
#include "mograph/params_json.hpp"

namespace mograph {

using nlohmann::json;

json report_json(const GraphBuildReport& r) {
    json stages = json::object();
    for (const auto& [name, s] : r.stage_seconds) stages[name] = s;
    return {{"clips", r.clips}, {"frames", r.frames}, {"window_frames", r.window_frames},
            {"blend_frames", r.blend_frames}, {"pairs", r.pairs}, {"local_minima", r.local_minima},
            {"selected", r.selected}, {"transitions_skipped", r.transitions_skipped},
            {"nodes_before", r.nodes_before}, {"edges_before", r.edges_before},
            {"transition_edges_before", r.transition_edges_before}, {"nodes_after", r.nodes_after},
            {"edges_after", r.edges_after}, {"transition_edges_after", r.transition_edges_after},
            {"frames_kept", r.frames_kept}, {"frames_kept_share", r.frames_kept_share},
            {"stage_seconds", stages}, {"seconds", r.seconds}, {"message", r.message}};
}

json grid_json(const GridImage& g) {
    return {{"width", g.width}, {"height", g.height}, {"block", g.block}, {"window_frames", g.window},
            {"grey_scale", g.grey_scale}, {"local_minima", g.local_minima}, {"selected", g.selected},
            {"offset", g.offset}};
}

}  // namespace mograph
