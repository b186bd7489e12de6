#include "mograph/limits.hpp"

#include "mograph/asf_amc.hpp"
#include "mograph/bvh.hpp"
#include "mograph/c3d.hpp"
#include "mograph/file_io.hpp"

namespace mograph {

// The loaders' documented constants are the defaults; keep the two in step.
static_assert(Limits{}.max_file_bytes == kMaxInputFileBytes);
static_assert(Limits{}.max_frames == kBvhMaxFrames && Limits{}.max_frames == kMaxAmcFrames &&
              Limits{}.max_frames == kC3dMaxFrames);
static_assert(Limits{}.max_joints == kBvhMaxJoints && Limits{}.max_joints == kMaxAsfBones);
static_assert(Limits{}.max_markers == kC3dMaxMarkers);
static_assert(Limits{}.max_poses == kBvhMaxSamples);
static_assert(Limits{}.max_line_bytes == kMaxAsfAmcLineBytes);

Limits& limits() {
    static Limits l;
    return l;
}

}  // namespace mograph
