// Acclaim ASF (skeleton) + AMC (motion) loader, as the CMU motion-capture database uses them.
//
// Mapping to Motion (a BVH-style skeleton: rest rotations identity, offsets in the global rest
// frame). Joint 0 is the root. Every ASF bone b becomes a joint placed at b's START (= its
// parent bone's end) whose offset is direction_parent * length_parent (0 for the root's
// children); every leaf bone also gets an end-site joint "<bone>_end" at its end.
// The local rotation of bone b is   L_b = C_b * M_b * C_b^-1   where
//   C_b = the bone frame from `axis ax ay az XYZ`: the angles are listed in the order the letters
//         give and the first letter is applied first, so "XYZ" means C = Rz(az) * Ry(ay) * Rx(ax);
//   M_b = the AMC values composed the same way, in the order of the `dof` list:
//         dof rx ry rz gives M = Rz(rz) * Ry(ry) * Rx(rx).
// (This is the convention of the CMU amc viewers.) The root works the same way: its rotation
// channels in `:root order`, its frame C_root from `orientation` in `axis` order, so
// root rotation = C_root * M_root * C_root^-1; its position is TX TY TZ (`:root position` for the
// translation channels `order` lacks). Bone translation dofs tx ty tz move the bone's start along
// its C frame axes; dof l lengthens the bone along its direction (both kept in
// Motion::translation).
// Lengths: ASF length units x unit_scale = metres; by default the CMU convention, where
// `:units length 0.45` means 1 unit = 1/0.45 inch, so metres = units / 0.45 * 0.0254.
// CMU ASF/AMC is already Y up, so no axis change is made.
#pragma once
#include <string>
#include <string_view>
#include <vector>

#include "mograph/motion.hpp"

namespace mograph {

struct AsfBone {
    std::string name;
    int id = 0;
    Vec3 direction = Vec3::Zero();   // unit vector (renormalised), global rest frame
    double length = 0;               // ASF length units
    Vec3 axis_deg = Vec3::Zero();    // bone frame angles, in axis_order order, degrees
    std::string axis_order = "XYZ";
    std::vector<std::string> dof;    // lower case: rx ry rz tx ty tz l, in AMC value order
    int parent = -1;                 // index into AsfSkeleton::bones; -1 = the root
};

struct AsfSkeleton {
    std::string name;                      // file base name
    double length_unit = 1.0;              // ':units length' (CMU: 0.45)
    bool degrees = true;                   // ':units angle deg|rad' (AMC :DEGREES/:RADIANS override)
    std::vector<std::string> root_order;   // upper case, e.g. TX TY TZ RX RY RZ
    std::string root_axis = "XYZ";
    Vec3 root_position = Vec3::Zero();     // ASF length units
    Vec3 root_orientation = Vec3::Zero();  // in root_axis order, degrees
    std::vector<AsfBone> bones;            // parents before children (order of :hierarchy traversal)
};

struct AmcOptions {
    double fps = 120.0;       // AMC stores no rate; CMU captures at 120 Hz
    double unit_scale = 0;    // metres per ASF length unit; 0 = CMU convention: (1/length_unit) inches -> metres
};

// Throw ParseError(name, line, reason) on any malformed input. Sizes are bounded by limits()
// (limits.hpp: max_joints for bones, max_frames, max_poses, max_line_bytes), each reported with a
// clear ParseError.
AsfSkeleton parse_asf(std::string_view text, const std::string& name = "<memory>");
Motion parse_amc(std::string_view text, const AsfSkeleton& asf, const std::string& name = "<memory>",
                 const AmcOptions& = {});
Motion load_asf_amc(const std::string& asf_path, const std::string& amc_path, const AmcOptions& = {});

}  // namespace mograph
