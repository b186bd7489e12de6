// Direction schedules (seed §4.3-4.4): which target direction v_o the character is asked to walk.
// Training schedules count episodes ("2500:+x,2500:+z,..."); replay schedules count steps
// ("10:+x,10:+z") or seconds of synthesized motion ("5s:+x,5s:+z").
//
// Angle convention: a direction angle is measured on the ground plane FROM +x TOWARD +z, so
// 0deg = +x, 90deg = +z, 180deg = -x, 270deg = -z, and the unit vector is (cos a, sin a) in (x, z).
// Plots draw x to the right and z up, so positive angles turn counter-clockwise on the page and
// exp 2-2 (x, z, -x, -z) draws its square counter-clockwise.
#pragma once
#include <string>
#include <vector>

#include "mograph/detmath.hpp"

namespace mograph {

enum class SegmentUnit { Episodes, Steps, Seconds };

struct ScheduleSegment {
    double amount = 0;      // episodes or steps (whole numbers) or seconds
    SegmentUnit unit = SegmentUnit::Episodes;
    double angle = 0;       // radians in [0, 2 pi), from +x toward +z
    std::string label;      // "+x", "30deg" ... as canonical text
};

struct Schedule {
    std::vector<ScheduleSegment> segments;

    // Distinct directions in order of first appearance (paper mode: the direction index is the
    // position in this list).
    std::vector<double> directions() const;
    // Index of `angle` in directions(), -1 if absent (angles equal within 1e-9 rad).
    int direction_index(double angle) const;
    // Sum of the segments' amounts (episodes or steps; seconds for time schedules).
    double total() const;
    // For episode schedules: the segment that episode `e` (0-based) falls in (last one beyond the end).
    int segment_of_episode(long e) const;
    // Canonical text, parseable again ("2500:+x,2500:+z").
    std::string text() const;
};

// "+x" / "x" / "-x" / "+z" / "z" / "-z" / "30deg" / "-45deg" / "0.5rad" -> radians in [0, 2 pi).
// Throws InputError on anything else.
double parse_direction(const std::string& token);
// Canonical label of an angle: the four axes by name, else degrees ("30deg").
std::string direction_label(double angle);
// (cos a, sin a): the unit target vector in (x, z).
inline void direction_vector(double angle, double& x, double& z) { x = det::cos(angle); z = det::sin(angle); }

// Training schedule: "N:DIR,..." with whole episode counts > 0, or a preset name.
// Malformed text throws InputError naming the character position and the token.
Schedule parse_training_schedule(const std::string& text);
// Replay schedule: "N:DIR" (steps) or "Ts:DIR" (seconds); one unit for the whole schedule.
Schedule parse_replay_schedule(const std::string& text);

// The seed's experiments: "exp1" (10000:+x), "exp2-1" (every 1250 episodes x, z, -x, -z, -x, z,
// x, -z), "exp2-2" (every 2500 episodes x, z, -x, -z). Unknown names throw InputError listing these.
Schedule training_preset(const std::string& name);
std::vector<std::string> preset_names();

// The same directions with episode counts scaled so they sum to `total_episodes` (each segment
// keeps at least one episode). Throws InputError for total_episodes <= 0.
Schedule scaled_to(const Schedule& s, long total_episodes);

}  // namespace mograph

