// Point-cloud fixtures for the grid and transition tests.
#pragma once
#include "mograph/alignment.hpp"
#include "mograph/motion.hpp"

namespace mograph::test {

// Every point of every frame moved by the planar rigid transform t.
inline PointClouds moved_copy(const PointClouds& c, const PlanarTransform& t) {
    PointClouds out = c;
    for (size_t i = 0; i < c.xyz.size(); i += 3) {
        const Vec3 p = t.apply(Vec3(c.xyz[i], c.xyz[i + 1], c.xyz[i + 2]));
        out.xyz[i] = float(p.x());
        out.xyz[i + 1] = float(p.y());
        out.xyz[i + 2] = float(p.z());
    }
    return out;
}

}  // namespace mograph::test
