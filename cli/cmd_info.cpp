// mograph info FILE...: what is in a motion file, as a table or as JSON; --positions writes every
// joint's world position in every frame (what three.js and Blender are compared against).
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "load_args.hpp"
#include "mograph/error.hpp"
#include "mograph/file_io.hpp"
#include "mograph/json_text.hpp"
#include "mograph/kinematics.hpp"
#include "mograph/markers.hpp"
#include "mograph/motion_io.hpp"
#include "mograph/synthetic.hpp"

namespace mograph::cli {
namespace {

struct InfoRow {
    std::string file, format, unit, root;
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
        r.root = m.skeleton.joints[size_t(m.skeleton.ground_joint)].name;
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
        r.root = marker_root_name(m);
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
            {"root", r.root}, {"gaps", r.gaps}, {"filled_share", r.filled_share}};
}

// Every joint's world position per frame, as mograph reads the file (markers: as joints).
nlohmann::json positions_json(const Motion& m) {
    nlohmann::json names = nlohmann::json::array();
    for (const Joint& j : m.skeleton.joints) names.push_back(j.name);
    std::vector<double> xyz;
    xyz.reserve(size_t(m.frames()) * size_t(m.joints()) * 3);
    for (int f = 0; f < m.frames(); ++f)
        for (const Vec3& p : forward_kinematics(m, f)) xyz.insert(xyz.end(), {p.x(), p.y(), p.z()});
    return {{"file", m.name}, {"fps", m.fps}, {"frames", m.frames()}, {"joints", names},
            {"root", m.skeleton.joints[size_t(m.skeleton.ground_joint)].name}, {"positions", xyz}};
}

struct InfoArgs {
    std::vector<std::string> files;
    bool json = false;
    std::string positions;
    LoadArgs load;
};

void run_info(const InfoArgs& a) {
    const LoadOptions opt = a.load.options();
    std::vector<LoadedFile> loaded;
    if (a.files.empty()) {
        LoadedFile walker;
        walker.name = "(built-in walker)";
        walker.format = FileFormat::Bvh;
        walker.motion = make_walker();
        loaded.push_back(std::move(walker));
    } else {
        loaded = load_files(a.files, opt);
    }
    std::vector<InfoRow> rows;
    for (const auto& f : loaded) rows.push_back(describe(f));
    if (!a.positions.empty()) {
        nlohmann::json out = nlohmann::json::array();
        for (auto& f : loaded) out.push_back(positions_json(as_motion(std::move(f), opt)));
        write_file_atomic(a.positions, dump_json(out) + "\n");
    }
    if (a.json) {
        nlohmann::json out = nlohmann::json::array();
        for (auto& r : rows) out.push_back(to_json(r));
        std::cout << dump_json(out, 2) << "\n";
        return;
    }
    std::printf("%-18s %-8s %7s %7s %8s %15s %-10s %8s %9s %-10s %s\n", "file", "format", "frames", "fps",
                "seconds", "joints/markers", "unit", "height", "distance", "root", "gaps");
    for (auto& r : rows) {
        char pts[32];
        std::snprintf(pts, sizeof pts, "%d %s", r.points, r.markers ? "markers" : "joints");
        char gaps[48] = "-";
        if (r.markers) std::snprintf(gaps, sizeof gaps, "%d (%.1f%% filled)", r.gaps, 100 * r.filled_share);
        std::printf("%-18s %-8s %7d %7.2f %8.2f %15s %-10s %6.2f m %7.2f m %-10s %s\n", r.file.c_str(),
                    r.format.c_str(), r.frames, r.fps, r.duration, pts, r.unit.c_str(), r.height,
                    r.distance, r.root.c_str(), gaps);
    }
}

void setup_info(CLI::App& app) {
    auto* cmd = app.add_subcommand("info", "Describe motion files: format, frames, rate, joints or markers, unit, height, distance, ground joint, gaps");
    auto a = std::make_shared<InfoArgs>();
    cmd->add_option("files", a->files, "BVH, C3D, or an ASF followed by its AMC files (none: the built-in walker)");
    cmd->add_flag("--json", a->json, "print JSON instead of a table");
    cmd->add_option("--positions", a->positions,
                    "also write every joint's world position per frame (metres) to this JSON file: "
                    "[{file, fps, frames, joints, root, positions: frames x joints x 3}]");
    a->load.add(cmd);
    cmd->callback([a] { run_info(*a); });
}

}  // namespace
MOGRAPH_COMMAND("info", setup_info);
}  // namespace mograph::cli
