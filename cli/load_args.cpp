#include "load_args.hpp"

#include "mograph/error.hpp"
#include "mograph/file_io.hpp"

namespace mograph::cli {

void LoadArgs::add(CLI::App* cmd) {
    cmd->add_flag("--drop-tpose", drop_tpose, "drop the first BVH frame (the T-pose of the cgspeed conversions)");
    cmd->add_option("--unit", unit, "BVH unit: m, cm, mm, inch, asf, or metres per unit (default: detected from the skeleton's height)");
    cmd->add_option("--amc-fps", amc_fps, "frame rate of AMC files (they store none; CMU: 120)");
    cmd->add_option("--bvh-positions", bvh_positions,
                    "how BVH position channels combine with OFFSET: add (three.js), replace (Blender, MotionBuilder) "
                    "or auto (per joint, from the data; see bvh.hpp)");
    cmd->add_option("--root-joint", root_joint,
                    "the joint that carries the body's translation (trajectory, heading, edges, reward); "
                    "default: detected (the ROOT unless it never moves)");
}

LoadOptions LoadArgs::options() const {
    LoadOptions o;
    o.drop_tpose = drop_tpose;
    o.bvh_unit_scale = parse_unit(unit);
    o.amc_fps = amc_fps;
    try {
        o.bvh_positions = parse_bvh_positions(bvh_positions);
    } catch (const InputError&) {
        throw InputError("--bvh-positions: expected add, replace or auto, got '" + bvh_positions + "'");
    }
    o.root_joint = root_joint;
    return o;
}

std::string inputs_label(const std::vector<std::string>& files) {
    if (files.empty()) return "(no files)";
    std::string s = base_name(files.front());
    if (files.size() > 1) s += " and " + std::to_string(files.size() - 1) + " more file" + (files.size() > 2 ? "s" : "");
    return s;
}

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

}  // namespace mograph::cli
