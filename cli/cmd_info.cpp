// mograph info FILE...: what is in a motion file, as a table or as JSON.
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "mograph/error.hpp"
#include "mograph/kinematics.hpp"
#include "mograph/motion_io.hpp"
#include "mograph/synthetic.hpp"

namespace mograph::cli {
namespace {

struct InfoRow {
    std::string file, format, unit;
    int frames = 0, points = 0;
    bool markers = false;
    double fps = 0, duration = 0, height = 0, distance = 0;
    int gaps = 0;
    double filled_share = 0;
};

InfoRow describe(const LoadedFile& f) {
    InfoRow r;
    r.file = f.name;
    if (f.motion) {
        const Motion& m = *f.motion;
        r.format = m.format;
        r.unit = m.unit;
        r.frames = m.frames();
        r.points = m.joints();
        r.fps = m.fps;
        r.duration = m.duration();
        r.height = standing_height(m);
        r.distance = distance_travelled(m);
    } else if (f.markers) {
        const MarkerMotion& m = *f.markers;
        r.format = m.format;
        r.unit = m.unit;
        r.markers = true;
        r.frames = m.frames();
        r.points = m.markers();
        r.fps = m.fps;
        r.duration = m.duration();
        r.height = standing_height(m);
        r.distance = distance_travelled(m);
        r.gaps = int(m.gaps.size());
        size_t filled = 0;
        for (auto v : m.filled) filled += v != 0;
        r.filled_share = m.filled.empty() ? 0 : double(filled) / double(m.filled.size());
    }
    return r;
}

nlohmann::json to_json(const InfoRow& r) {
    return {{"file", r.file}, {"format", r.format}, {"frames", r.frames}, {"fps", r.fps},
            {"duration_s", r.duration}, {r.markers ? "markers" : "joints", r.points},
            {"unit", r.unit}, {"standing_height_m", r.height}, {"distance_m", r.distance},
            {"gaps", r.gaps}, {"filled_share", r.filled_share}};
}

// --unit: a name (m, cm, mm, inch, asf = CMU's 1/0.45 inch) or metres per file unit.
double parse_unit(const std::string& u) {
    if (u.empty() || u == "auto") return 0;
    if (u == "m") return 1;
    if (u == "cm") return 0.01;
    if (u == "mm") return 0.001;
    if (u == "inch" || u == "in") return 0.0254;
    if (u == "asf") return 0.0254 / 0.45;
    try {
        size_t used = 0;
        double v = std::stod(u, &used);
        if (used == u.size() && v > 0 && v < 1e6) return v;
    } catch (...) {
    }
    throw InputError("--unit: expected m, cm, mm, inch, asf or a positive number of metres per unit, got '" + u + "'");
}

void run_info(const std::vector<std::string>& files, bool json, bool drop_tpose, double unit, double amc_fps) {
    LoadOptions opt;
    opt.drop_tpose = drop_tpose;
    opt.bvh_unit_scale = unit;
    opt.amc_fps = amc_fps;
    std::vector<InfoRow> rows;
    if (files.empty()) {
        LoadedFile walker;
        walker.name = "(built-in walker)";
        walker.format = FileFormat::Bvh;
        walker.motion = make_walker();
        rows.push_back(describe(walker));
    } else {
        for (const auto& f : load_files(files, opt)) rows.push_back(describe(f));
    }
    if (json) {
        nlohmann::json out = nlohmann::json::array();
        for (auto& r : rows) out.push_back(to_json(r));
        std::cout << out.dump(2) << "\n";
        return;
    }
    std::printf("%-18s %-8s %7s %7s %8s %15s %-10s %8s %9s %s\n", "file", "format", "frames", "fps",
                "seconds", "joints/markers", "unit", "height", "distance", "gaps");
    for (auto& r : rows) {
        char pts[32];
        std::snprintf(pts, sizeof pts, "%d %s", r.points, r.markers ? "markers" : "joints");
        char gaps[48] = "-";
        if (r.markers) std::snprintf(gaps, sizeof gaps, "%d (%.1f%% filled)", r.gaps, 100 * r.filled_share);
        std::printf("%-18s %-8s %7d %7.2f %8.2f %15s %-10s %6.2f m %7.2f m %s\n", r.file.c_str(),
                    r.format.c_str(), r.frames, r.fps, r.duration, pts, r.unit.c_str(), r.height,
                    r.distance, gaps);
    }
}

void setup_info(CLI::App& app) {
    auto* cmd = app.add_subcommand("info", "Describe motion files: format, frames, rate, joints or markers, unit, height, distance, gaps");
    auto files = std::make_shared<std::vector<std::string>>();
    auto json = std::make_shared<bool>(false);
    auto drop = std::make_shared<bool>(false);
    auto unit = std::make_shared<std::string>("auto");
    auto fps = std::make_shared<double>(120);
    cmd->add_option("files", *files, "BVH, C3D, or an ASF followed by its AMC files (none: the built-in walker)");
    cmd->add_flag("--json", *json, "print JSON instead of a table");
    cmd->add_flag("--drop-tpose", *drop, "drop the first BVH frame (the T-pose of the cgspeed conversions)");
    cmd->add_option("--unit", *unit, "BVH unit: m, cm, mm, inch, asf, or metres per unit (default: detected from the skeleton's height)");
    cmd->add_option("--amc-fps", *fps, "frame rate of AMC files (they store none; CMU: 120)");
    cmd->callback([=] { run_info(*files, *json, *drop, parse_unit(*unit), *fps); });
}

}  // namespace
MOGRAPH_COMMAND("info", setup_info);
}  // namespace mograph::cli
