#include "mograph/svg_plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace mograph {

namespace {

std::string num(double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.2f", v);
    return b;
}

std::string tick_label(double v) {
    char b[32];
    if (std::fabs(v) < 1e-12) v = 0;
    std::snprintf(b, sizeof b, "%g", v);
    return b;
}

// A "nice" tick step (1, 2, 5 x 10^k) giving about `n` ticks over `range`.
double nice_step(double range, int n) {
    if (!(range > 0)) return 1;
    double raw = range / n, mag = std::pow(10.0, std::floor(std::log10(raw)));
    double f = raw / mag;
    return (f < 1.5 ? 1 : f < 3.5 ? 2 : f < 7.5 ? 5 : 10) * mag;
}

const char* kPalette[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#17becf", "#8c564b", "#e377c2"};

}  // namespace

std::string xml_escape(const std::string& s) {
    std::string o;
    for (char c : s) {
        switch (c) {
            case '&': o += "&amp;"; break;
            case '<': o += "&lt;"; break;
            case '>': o += "&gt;"; break;
            case '"': o += "&quot;"; break;
            default: o += c;
        }
    }
    return o;
}

std::string svg_plot(const std::vector<SvgSeries>& series, const std::vector<SvgMarker>& markers, const SvgPlotOptions& opt) {
    double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
    auto grow = [&](double x, double y) {
        if (!std::isfinite(x) || !std::isfinite(y)) return;
        x0 = std::min(x0, x); x1 = std::max(x1, x); y0 = std::min(y0, y); y1 = std::max(y1, y);
    };
    for (const auto& s : series)
        for (size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) grow(s.x[i], s.y[i]);
    for (const auto& m : markers) grow(m.x, m.y);
    if (!std::isfinite(x0)) { x0 = 0; x1 = 1; y0 = 0; y1 = 1; }
    if (x1 - x0 < 1e-9) { x0 -= 0.5; x1 += 0.5; }
    if (y1 - y0 < 1e-9) { y0 -= 0.5; y1 += 0.5; }
    const double ml = 52, mr = 14, mt = 30, mb = 42;
    const double pw = opt.width - ml - mr, ph = opt.height - mt - mb;
    // 4 % padding around the data.
    double px = 0.04 * (x1 - x0), py = 0.04 * (y1 - y0);
    x0 -= px; x1 += px; y0 -= py; y1 += py;
    if (opt.equal_aspect) {
        double sx = pw / (x1 - x0), sy = ph / (y1 - y0), s = std::min(sx, sy);
        double cx = 0.5 * (x0 + x1), cy = 0.5 * (y0 + y1);
        x0 = cx - 0.5 * pw / s; x1 = cx + 0.5 * pw / s;
        y0 = cy - 0.5 * ph / s; y1 = cy + 0.5 * ph / s;
    }
    auto X = [&](double x) { return ml + (x - x0) / (x1 - x0) * pw; };
    auto Y = [&](double y) { return mt + ph - (y - y0) / (y1 - y0) * ph; };

    std::string o;
    o += "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + std::to_string(opt.width) + "\" height=\"" +
         std::to_string(opt.height) + "\" viewBox=\"0 0 " + std::to_string(opt.width) + " " + std::to_string(opt.height) +
         "\" font-family=\"sans-serif\" font-size=\"11\">\n";
    o += "<rect width=\"100%\" height=\"100%\" fill=\"#fff\"/>\n";
    o += "<text x=\"" + num(opt.width / 2.0) + "\" y=\"18\" text-anchor=\"middle\" font-size=\"13\">" + xml_escape(opt.title) + "</text>\n";
    // Grid and ticks.
    double sx = nice_step(x1 - x0, 6), sy = nice_step(y1 - y0, 6);
    for (double t = std::ceil(x0 / sx) * sx; t <= x1; t += sx) {
        o += "<line x1=\"" + num(X(t)) + "\" y1=\"" + num(mt) + "\" x2=\"" + num(X(t)) + "\" y2=\"" + num(mt + ph) +
             "\" stroke=\"#eee\"/>\n";
        o += "<text x=\"" + num(X(t)) + "\" y=\"" + num(mt + ph + 14) + "\" text-anchor=\"middle\">" + tick_label(t) + "</text>\n";
    }
    for (double t = std::ceil(y0 / sy) * sy; t <= y1; t += sy) {
        o += "<line x1=\"" + num(ml) + "\" y1=\"" + num(Y(t)) + "\" x2=\"" + num(ml + pw) + "\" y2=\"" + num(Y(t)) +
             "\" stroke=\"#eee\"/>\n";
        o += "<text x=\"" + num(ml - 4) + "\" y=\"" + num(Y(t) + 4) + "\" text-anchor=\"end\">" + tick_label(t) + "</text>\n";
    }
    o += "<rect x=\"" + num(ml) + "\" y=\"" + num(mt) + "\" width=\"" + num(pw) + "\" height=\"" + num(ph) +
         "\" fill=\"none\" stroke=\"#888\"/>\n";
    o += "<text x=\"" + num(ml + pw / 2) + "\" y=\"" + num(opt.height - 6.0) + "\" text-anchor=\"middle\">" + xml_escape(opt.xlabel) + "</text>\n";
    o += "<text transform=\"translate(12," + num(mt + ph / 2) + ") rotate(-90)\" text-anchor=\"middle\">" + xml_escape(opt.ylabel) + "</text>\n";
    // Data.
    for (const auto& s : series) {
        std::string pts;
        bool open = false;
        auto flush = [&]() {
            if (!pts.empty())
                o += "<polyline fill=\"none\" stroke=\"" + s.color + "\" stroke-width=\"" + num(s.width) +
                     "\" stroke-opacity=\"" + num(s.opacity) + "\" stroke-linejoin=\"round\" points=\"" + pts + "\"/>\n";
            pts.clear();
            open = false;
        };
        for (size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
            if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) { flush(); continue; }
            pts += (open ? " " : "") + num(X(s.x[i])) + "," + num(Y(s.y[i]));
            open = true;
        }
        flush();
    }
    for (const auto& m : markers) {
        if (m.square)
            o += "<rect x=\"" + num(X(m.x) - 4) + "\" y=\"" + num(Y(m.y) - 4) + "\" width=\"8\" height=\"8\" fill=\"" + m.color + "\"/>\n";
        else
            o += "<circle cx=\"" + num(X(m.x)) + "\" cy=\"" + num(Y(m.y)) + "\" r=\"5\" fill=\"" + m.color + "\"/>\n";
        if (!m.label.empty())
            o += "<text x=\"" + num(X(m.x) + 7) + "\" y=\"" + num(Y(m.y) - 6) + "\">" + xml_escape(m.label) + "</text>\n";
    }
    // Legend.
    int row = 0;
    for (const auto& s : series) {
        if (s.label.empty()) continue;
        double ly = mt + 12 + 14 * row++;
        o += "<line x1=\"" + num(ml + 8) + "\" y1=\"" + num(ly - 4) + "\" x2=\"" + num(ml + 26) + "\" y2=\"" + num(ly - 4) +
             "\" stroke=\"" + s.color + "\" stroke-width=\"2\"/>\n";
        o += "<text x=\"" + num(ml + 30) + "\" y=\"" + num(ly) + "\">" + xml_escape(s.label) + "</text>\n";
    }
    o += "</svg>\n";
    return o;
}

namespace {

// One polyline per run of equal segment index, coloured by the segment. Bold lines take the
// legend entry of each label once (`labelled`); faint ones are thin, see-through and thinned.
void add_segment_series(std::vector<SvgSeries>& series, const TrajectoryLine& t, const std::vector<std::string>& labels,
                        bool faint, std::vector<bool>& labelled) {
    const auto& poses = t.poses;
    const auto& segment = t.segment;
    const size_t stride = faint ? std::max<size_t>(1, poses.size() / 400) : 1;
    for (size_t i = 0; i + 1 < poses.size();) {
        int s = i < segment.size() ? segment[i] : 0;
        SvgSeries line;
        line.color = kPalette[(s < 0 ? 0 : s) % 8];
        if (faint) {
            line.width = 0.8;
            line.opacity = 0.25;
        }
        line.x.push_back(poses[i].x);
        line.y.push_back(poses[i].z);
        size_t j = i;
        while (j + 1 < poses.size() && (j < segment.size() ? segment[j] : 0) == s) {
            ++j;
            if ((j - i) % stride == 0 || j + 1 == poses.size() || (j < segment.size() ? segment[j] : 0) != s) {
                line.x.push_back(poses[j].x);
                line.y.push_back(poses[j].z);
            }
        }
        if (!faint && s >= 0 && size_t(s) < labels.size() && !labelled[s]) {
            line.label = "target " + labels[s];
            labelled[s] = true;
        }
        series.push_back(line);
        i = j;
    }
}

}  // namespace

std::string trajectories_svg(const std::vector<TrajectoryLine>& lines, const std::vector<std::string>& labels,
                             const std::string& title) {
    std::vector<SvgSeries> series;
    std::vector<bool> labelled(labels.size() + 1, false);
    for (size_t k = 1; k < lines.size(); ++k) add_segment_series(series, lines[k], labels, true, labelled);
    if (!lines.empty()) add_segment_series(series, lines[0], labels, false, labelled);
    std::vector<SvgMarker> markers;
    if (!lines.empty() && !lines[0].poses.empty()) {
        const auto& poses = lines[0].poses;
        markers.push_back({poses.front().x, poses.front().z, "#000", "start", false});
        markers.push_back({poses.back().x, poses.back().z, "#666", "end", true});
    }
    SvgPlotOptions o;
    o.title = title;
    o.xlabel = "x (m)";
    o.ylabel = "z (m)";
    o.equal_aspect = true;
    return svg_plot(series, markers, o);
}

std::string trajectory_svg(const std::vector<Pose>& poses, const std::vector<int>& segment,
                           const std::vector<std::string>& labels, const std::string& title) {
    return trajectories_svg({TrajectoryLine{poses, segment}}, labels, title);
}

// Both learning-curve plots (one seed, many seeds) share their axes, so they read alike.
static SvgPlotOptions learning_curve_axes(const std::string& title) {
    SvgPlotOptions o;
    o.title = title;
    o.xlabel = "episode";
    o.ylabel = "sum of rewards (Eq.4)";
    o.width = 520;
    o.height = 300;
    return o;
}

std::string learning_curve_svg(const std::vector<double>& returns, int window, const std::string& title) {
    SvgSeries raw, avg;
    raw.color = "#9ecae1";
    raw.width = 0.6;
    raw.opacity = 0.6;
    raw.label = "return per episode";
    avg.color = "#08519c";
    avg.width = 2;
    avg.label = "moving average (" + std::to_string(window) + ")";
    // Thin the raw curve to at most ~2000 points (min/max per bucket would be nicer; a stride is enough).
    size_t stride = std::max<size_t>(1, returns.size() / 2000);
    for (size_t i = 0; i < returns.size(); i += stride) {
        raw.x.push_back(double(i + 1));
        raw.y.push_back(returns[i]);
    }
    double sum = 0;
    window = std::max(1, window);
    for (size_t i = 0; i < returns.size(); ++i) {
        sum += returns[i];
        if (i >= size_t(window)) sum -= returns[i - window];
        if (i % stride == 0 || i + 1 == returns.size()) {
            avg.x.push_back(double(i + 1));
            avg.y.push_back(sum / double(std::min<size_t>(i + 1, size_t(window))));
        }
    }
    return svg_plot({raw, avg}, {}, learning_curve_axes(title));
}

}  // namespace mograph

namespace mograph {

namespace {
// The moving average over `window` episodes once the window is full (or over all of a shorter
// curve), one point per `stride` episodes (and the last).
SvgSeries moving_average(const std::vector<double>& returns, int window, size_t stride) {
    SvgSeries avg;
    double sum = 0;
    window = std::max(1, window);
    const size_t first = std::min(returns.size(), size_t(window)) - (returns.empty() ? 0 : 1);
    for (size_t i = 0; i < returns.size(); ++i) {
        sum += returns[i];
        if (i >= size_t(window)) sum -= returns[i - window];
        if (i >= first && ((i - first) % stride == 0 || i + 1 == returns.size())) {
            avg.x.push_back(double(i + 1));
            avg.y.push_back(sum / double(std::min<size_t>(i + 1, size_t(window))));
        }
    }
    return avg;
}
}  // namespace

std::string learning_curves_svg(const std::vector<std::vector<double>>& returns, int window, const std::string& title) {
    std::vector<SvgSeries> series;
    size_t longest = 0;
    for (const auto& r : returns) longest = std::max(longest, r.size());
    const size_t stride = std::max<size_t>(1, longest / 250);
    std::vector<double> mean(longest, 0.0);
    std::vector<int> count(longest, 0);
    for (const auto& r : returns) {
        SvgSeries s = moving_average(r, window, stride);
        s.color = "#9ecae1";
        s.width = 0.7;
        s.opacity = 0.5;
        series.push_back(s);
        for (size_t i = 0; i < r.size(); ++i) { mean[i] += r[i]; ++count[i]; }
    }
    for (size_t i = 0; i < longest; ++i) mean[i] /= count[i];
    if (!series.empty()) series.back().label = "each seed (" + std::to_string(returns.size()) + ")";
    SvgSeries avg = moving_average(mean, window, std::max<size_t>(1, longest / 1000));
    avg.color = "#08519c";
    avg.width = 2;
    avg.label = "mean over seeds, moving average (" + std::to_string(window) + ")";
    series.push_back(avg);
    return svg_plot(series, {}, learning_curve_axes(title));
}

}  // namespace mograph
