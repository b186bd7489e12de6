// Small SVG figures for the paper's experiments: trajectories on the ground plane (the seed's
// Fig.4-9) and learning curves. Plain SVG text, no scripts, so a browser or a report shows it.
#pragma once
#include <string>
#include <vector>

#include "mograph/environment.hpp"

namespace mograph {

struct SvgSeries {
    std::vector<double> x, y;
    std::string color = "#1f77b4";
    double width = 1.5;
    std::string label;             // legend entry; empty = none
    double opacity = 1.0;
};

struct SvgMarker {
    double x = 0, y = 0;
    std::string color = "#000";
    std::string label;             // drawn beside the marker
    bool square = false;           // circle otherwise
};

struct SvgPlotOptions {
    std::string title, xlabel, ylabel;
    int width = 460, height = 420;
    bool equal_aspect = false;     // one metre is as long across as up (trajectories)
};

// Line plot with axes, ticks, legend and markers. Non-finite points are skipped.
std::string svg_plot(const std::vector<SvgSeries>& series, const std::vector<SvgMarker>& markers,
                     const SvgPlotOptions& opt);

// A trajectory in the x-z plane: x to the right, z up (so angles from +x toward +z turn
// counter-clockwise). segment[i] colours the step poses[i] -> poses[i+1]; labels name the
// segments (e.g. "+x"). The start is a filled circle, the end a square.
std::string trajectory_svg(const std::vector<Pose>& poses, const std::vector<int>& segment,
                           const std::vector<std::string>& labels, const std::string& title);

// One trajectory of a figure that overlays several (one per seed).
struct TrajectoryLine {
    std::vector<Pose> poses;
    std::vector<int> segment;      // as trajectory_svg's
};
// The first line as trajectory_svg draws it (same bytes when it is the only one), the others
// faint and thin underneath it, at most ~400 points each.
std::string trajectories_svg(const std::vector<TrajectoryLine>& lines, const std::vector<std::string>& labels,
                             const std::string& title);

// Per-episode returns (faint) and their moving average over `window` episodes.
std::string learning_curve_svg(const std::vector<double>& returns, int window, const std::string& title);
// Several seeds: each seed's moving average faint, the moving average of their mean bold.
std::string learning_curves_svg(const std::vector<std::vector<double>>& returns, int window, const std::string& title);

// Escape &, <, >, " for SVG/HTML text.
std::string xml_escape(const std::string& s);

}  // namespace mograph
