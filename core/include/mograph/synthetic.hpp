// The built-in walker: a deterministic procedural biped walking a figure-8. It is the embedded
// default data of the demo and of every test that needs motion but no files.
#pragma once
#include <cstdint>
#include <optional>
#include <vector>

#include "mograph/motion.hpp"

namespace mograph {

struct WalkerOptions {
    double seconds = 20.0;          // length of the clip
    double fps = 30.0;
    double speed = 1.3;             // m/s along the path
    double figure8_width = 8.0;     // x extent of the figure-8 in metres (its z extent is half)
    std::optional<uint64_t> seed;   // none = the canonical walker; a seed varies stride, cadence,
                                    // arm swing, bob and where on the path the walk starts
};

// A BVH-style skeleton of 21 joints plus 5 end sites (Hips root, Spine, Chest, Neck, Head,
// collar/arm/forearm/hand per side, upleg/leg/foot/toe per side), about 1.7 m tall, walking the
// figure-8 x = a sin u, z = a sin u cos u (a = width / 2) at constant speed, starting at the
// crossing. Feet are placed on footprints and reached by two-bone IK, so they stay planted during
// stance (heel-off rolls about the ball of the foot); pelvis bobs, rolls, sways and rotates;
// arms counter-swing. Root heading = path tangent plus the pelvis' small yaw oscillation.
// Frames: round(seconds * fps) + 1, both ends included, so duration() == seconds.
// Uses det:: trig only: bit-identical natively and in WASM. Throws InputError on bad options.
// Result: format "synthetic", name "walker", unit "m".
Motion make_walker(const WalkerOptions& options = {});

// A synthetic database: `clips` seeded walkers (seeds 1..clips) of `seconds` each, at speeds from
// 1.0 to 1.6 m/s and figure-8 widths from 6 to 12 m varied from clip to clip, so its graph joins
// walks of many speeds and turn radii. Clips are named "walker-1" ... (the sharded-build data).
std::vector<Motion> make_walker_corpus(int clips, double seconds);

}  // namespace mograph
