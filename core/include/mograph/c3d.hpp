// C3D marker files -> MarkerMotion (metres, Y up).
//
// What is read: the 512-byte header, the parameter section (groups and parameters; POINT:USED,
// LABELS (+ LABELS2, LABELS3 ... when USED > 255), RATE, SCALE, UNITS, DATA_START, FRAMES;
// ANALOG:USED, RATE), and the 3D point data; analog samples are skipped. Number formats: Intel
// (processor type 84), DEC (85: VAX F-floats, little-endian integers) and MIPS (86: big-endian
// IEEE). Integer storage (POINT:SCALE > 0: coordinate = int16 × scale) and float storage
// (POINT:SCALE < 0: coordinates stored as float32 in POINT:UNITS).
//
// Conventions decided here:
// - Parameters override the header where both exist (USED, SCALE, RATE, DATA_START); the frame
//   count is last − first + 1 from the header, or POINT:FRAMES when the header's is absent.
// - A sample is missing when its 4th word (residual) is negative, or when any coordinate is not
//   finite (NaN/inf never reach the caller; they are treated like a missing sample).
// - Labels are kept exactly as the file has them (trailing blanks trimmed), subject prefixes
//   such as "Male:" included; marker_base_name() (markers.hpp) strips the prefix for matching.
// - POINT:LABELS having fewer entries than POINT:USED is an error; extra labels (the standard
//   allows a larger array) are ignored. A file with no LABELS at all gets "P1", "P2", ...
// - POINT:UNITS "mm" (also the default when absent), "cm", "m"; anything else is an error.
// - Coordinates (x, y, z) Z up become (x, z, −y) Y up (a rotation, so still right-handed).
// - Gaps (fill_gaps = true): each run of missing frames of a marker is filled by linear
//   interpolation between the valid neighbours; at the clip ends the nearest valid value is
//   held. A marker never seen stays (0,0,0) and is reported as one gap covering every frame.
//   Every filled sample has MarkerMotion::filled = 1; every run is one MarkerGap.
//   With fill_gaps = false the missing samples are NaN, `gaps` still lists the runs and
//   `filled` stays 0.
// - Limits: limits().max_markers and max_frames (limits.hpp); the data size is checked against
//   the file before anything is allocated.
// Every problem is a ParseError(name, 0, byte offset, reason).
#pragma once
#include "mograph/motion.hpp"
#include <string>
#include <string_view>

namespace mograph {

struct C3dOptions {
    bool fill_gaps = true;
};

// bytes: the whole file. Returns metres, Y up.
MarkerMotion parse_c3d(std::string_view bytes, const std::string& name = "<memory>", const C3dOptions& = {});
MarkerMotion load_c3d(const std::string& path, const C3dOptions& = {});

}  // namespace mograph
