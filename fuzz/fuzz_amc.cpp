// libFuzzer entry point for the AMC motion reader, against a hand-written ASF with the bones,
// dof lists and hierarchy of the CMU subject-16 skeleton (16.asf), so real CMU AMC files make
// good seeds. Any bytes either parse or throw InputError; anything else is a bug.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "mograph/asf_amc.hpp"
#include "mograph/error.hpp"
#include "mograph/kinematics.hpp"

namespace {

// name, parent ("root" or a bone listed above it), dof. Directions and lengths are simplified.
struct BoneRow {
    const char *name, *parent, *dof;
};
const BoneRow kBones[] = {
    {"lhipjoint", "root", ""},          {"lfemur", "lhipjoint", "rx ry rz"}, {"ltibia", "lfemur", "rx"},
    {"lfoot", "ltibia", "rx rz"},       {"ltoes", "lfoot", "rx"},            {"rhipjoint", "root", ""},
    {"rfemur", "rhipjoint", "rx ry rz"}, {"rtibia", "rfemur", "rx"},         {"rfoot", "rtibia", "rx rz"},
    {"rtoes", "rfoot", "rx"},           {"lowerback", "root", "rx ry rz"},   {"upperback", "lowerback", "rx ry rz"},
    {"thorax", "upperback", "rx ry rz"}, {"lowerneck", "thorax", "rx ry rz"}, {"upperneck", "lowerneck", "rx ry rz"},
    {"head", "upperneck", "rx ry rz"},  {"lclavicle", "thorax", "ry rz"},    {"lhumerus", "lclavicle", "rx ry rz"},
    {"lradius", "lhumerus", "rx"},      {"lwrist", "lradius", "ry"},         {"lhand", "lwrist", "rx rz"},
    {"lfingers", "lhand", "rx"},        {"lthumb", "lwrist", "rx rz"},       {"rclavicle", "thorax", "ry rz"},
    {"rhumerus", "rclavicle", "rx ry rz"}, {"rradius", "rhumerus", "rx"},    {"rwrist", "rradius", "ry"},
    {"rhand", "rwrist", "rx rz"},       {"rfingers", "rhand", "rx"},         {"rthumb", "rwrist", "rx rz"},
};

std::string cmu16_like_asf() {
    std::string s =
        ":version 1.10\n:name VICON\n:units\n  mass 1.0\n  length 0.45\n  angle deg\n"
        ":root\n  order TX TY TZ RX RY RZ\n  axis XYZ\n  position 0 0 0\n  orientation 0 0 0\n:bonedata\n";
    int id = 1;
    for (const BoneRow& b : kBones) {
        s += "  begin\n    id " + std::to_string(id++) + "\n    name " + b.name +
             "\n    direction 0 -1 0\n    length 2\n    axis 0 0 20 XYZ\n";
        if (*b.dof) s += std::string("    dof ") + b.dof + "\n";
        s += "  end\n";
    }
    s += ":hierarchy\n  begin\n";
    for (const BoneRow& b : kBones) s += std::string("    ") + b.parent + " " + b.name + "\n";
    return s + "  end\n";
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    static const mograph::AsfSkeleton asf = mograph::parse_asf(cmu16_like_asf(), "cmu16-like.asf");
    try {
        mograph::Motion m =
            mograph::parse_amc(std::string_view(reinterpret_cast<const char*>(data), size), asf, "fuzz.amc");
        if (m.frames() > 0) mograph::forward_kinematics(m, m.frames() - 1);
    } catch (const mograph::InputError&) {
    }
    return 0;
}
