// The loader options every command that reads motion files takes (info, graph build, graph
// grid-image, experiment paper): one definition of the flags and of their meaning.
#pragma once
#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "mograph/motion_io.hpp"

namespace mograph::cli {

struct LoadArgs {
    bool drop_tpose = false;
    std::string unit = "auto";       // m, cm, mm, inch, asf, a number of metres per unit, or auto
    double amc_fps = 120;
    std::string bvh_positions = "auto";
    std::string root_joint;

    void add(CLI::App* cmd);
    LoadOptions options() const;     // InputError for a bad --unit or --bvh-positions
};

// "walk.bvh" or "walk.bvh and 3 more files": the inputs, as errors of later stages name them.
std::string inputs_label(const std::vector<std::string>& files);

// --unit: a name (m, cm, mm, inch, asf = CMU's 1/0.45 inch), metres per file unit, or auto (0).
double parse_unit(const std::string& u);

}  // namespace mograph::cli
