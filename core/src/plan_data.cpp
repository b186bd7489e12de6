// Plan-view data: see plan_data.hpp.
#include "mograph/plan_data.hpp"

#include <algorithm>

#include "mograph/error.hpp"

namespace mograph {

nlohmann::json plan_line_json(const std::vector<Pose>& poses, const std::vector<int>& step_segment,
                              const std::vector<std::string>& labels, const std::vector<double>& angles,
                              size_t max_points) {
    if (labels.size() != angles.size()) throw InputError("plan line: one label per target angle");
    const size_t n = poses.size();
    auto segment_of_point = [&](size_t i) {
        const size_t k = i == 0 ? 0 : i - 1;
        return k < step_segment.size() ? step_segment[k] : (step_segment.empty() ? 0 : step_segment.back());
    };
    const size_t stride = max_points > 1 && n > max_points ? (n + max_points - 2) / (max_points - 1) : 1;
    nlohmann::json x = nlohmann::json::array(), z = nlohmann::json::array(), seg = nlohmann::json::array();
    for (size_t i = 0; i < n; ++i) {
        const bool boundary = i > 0 && segment_of_point(i) != segment_of_point(i - 1);
        if (i % stride != 0 && i + 1 != n && !boundary) continue;
        x.push_back(poses[i].x);
        z.push_back(poses[i].z);
        seg.push_back(segment_of_point(i));
    }
    return {{"x", x}, {"z", z}, {"segment", seg}, {"labels", labels}, {"angles", angles}};
}

}  // namespace mograph
