// Plan-view data: a trajectory on the ground as plain arrays for the page's top-down panel (the
// seed's Fig.4-9 drawn live), in the units and angle convention of the rest of the core: metres,
// x and z on the ground, directions from +x toward +z.
#pragma once
#include <cstddef>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "mograph/environment.hpp"

namespace mograph {

// {x: [...], z: [...], segment: [...], labels: [...], angles: [...]}: point i at (x[i], z[i]);
// segment[i] is the target segment of the piece from point i - 1 to point i (segment[0] that of
// the first piece); labels and angles name each segment's target ("+x", radians). step_segment[k]
// is the segment of the step poses[k] -> poses[k + 1] (as TrajectoryLine's). At most max_points
// points are kept (evenly, always the first, the last and the first of every segment).
nlohmann::json plan_line_json(const std::vector<Pose>& poses, const std::vector<int>& step_segment,
                              const std::vector<std::string>& labels, const std::vector<double>& angles,
                              size_t max_points = 400);

}  // namespace mograph
