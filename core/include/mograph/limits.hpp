#pragma once
// Resource limits for everything read from outside: no input may make the program allocate without
// bound or run for hours. One process-wide set; loaders read limits() at the moment they check, so
// a test (or a server with tighter needs) can lower a limit, run, and restore it.
// Every limit error names the file (and line / byte offset / field), the limit, and its value.
#include <cstddef>
#include <cstdint>

namespace mograph {

struct Limits {
    uint64_t max_file_bytes = 512ull << 20;         // read_file: whole input files
    int64_t max_frames = 10'000'000;                // frames of one BVH / AMC / C3D motion
    int max_joints = 10'000;                        // BVH joints, ASF bones
    int max_markers = 10'000;                       // C3D POINT:USED
    int64_t max_poses = 50'000'000;                 // frames x joints of one motion (BVH, AMC)
    size_t max_line_bytes = 1u << 20;               // one line of a BVH / ASF / AMC file
    uint32_t max_string_bytes = 1u << 20;           // one string in a binary graph file
    int64_t max_graph_nodes = 1ll << 28;            // nodes of a graph file or a policy
    int64_t max_graph_edges = 1ll << 28;            // edges of a graph file or a policy
    int64_t max_episodes = 1'000'000'000;           // episodes of a training schedule (all segments)
    double max_schedule_count = 1e9;                // one schedule segment's count (episodes/steps/seconds)
    int max_schedule_segments = 4096;               // segments of one schedule (as a policy's directions)
    int max_steps = 1'000'000;                      // steps per training episode
    double min_fps = 1;                             // frame rates of motions (BVH Frame Time, C3D
    double max_fps = 10'000;                        //   POINT:RATE, AMC --amc-fps): [min_fps, max_fps] Hz
    double max_coordinate_m = 1000;                 // a joint or marker this far from the origin (metres,
                                                    //   after unit conversion) is absurd, not data
};

// The process-wide limits (defaults above). Not synchronised: set them before starting work.
Limits& limits();

// Restores the limits on scope exit: `LimitsOverride o; limits().max_frames = 10;`
class LimitsOverride {
public:
    LimitsOverride() : saved_(limits()) {}
    ~LimitsOverride() { limits() = saved_; }
    LimitsOverride(const LimitsOverride&) = delete;
    LimitsOverride& operator=(const LimitsOverride&) = delete;

private:
    Limits saved_;
};

}  // namespace mograph
