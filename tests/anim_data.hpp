// The glTF/FBX test animations that scripts/make-test-animations makes with Blender from the CMU
// BVH files (never committed): where they are, their manifest, Blender's own joint positions, and
// the largest joint-position difference between two sources matched by joint name.
#pragma once
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "mograph/kinematics.hpp"
#include "mograph/motion.hpp"
#include "test_support.hpp"

namespace mograph::test {

// MOGRAPH_TEST_ANIMATIONS, else build/test-animations in the source tree.
inline std::string animations_dir() {
    if (const char* d = std::getenv("MOGRAPH_TEST_ANIMATIONS"); d && *d) return d;
    return std::string(MOGRAPH_TEST_DATA) + "/../../build/test-animations";
}

inline std::string animation(const std::string& file) { return animations_dir() + "/" + file; }

inline nlohmann::json animations_manifest() {
    return nlohmann::json::parse(read_file(animation("manifest.json")));
}

// The manifest entry of one generated file.
inline nlohmann::json manifest_entry(const std::string& file) {
    const nlohmann::json manifest = animations_manifest();
    for (const auto& f : manifest.at("files"))
        if (f.at("file") == file) return f;
    ADD_FAILURE() << file << " is not in " << animation("manifest.json");
    return {};
}

// World positions per frame, by joint name: frames x (name -> position).
using NamedFrames = std::vector<std::map<std::string, Vec3>>;

inline NamedFrames motion_positions(const Motion& m) {
    NamedFrames out(size_t(m.frames()));
    for (int f = 0; f < m.frames(); ++f) {
        auto pos = forward_kinematics(m, f);
        for (int j = 0; j < m.joints(); ++j) out[size_t(f)][m.skeleton.joints[size_t(j)].name] = pos[size_t(j)];
    }
    return out;
}

// One clip of a blender_joints.py dump.
inline NamedFrames blender_positions(const nlohmann::json& clip) {
    const auto& names = clip.at("joints");
    NamedFrames out;
    for (const auto& frame : clip.at("positions")) {
        std::map<std::string, Vec3> m;
        for (size_t j = 0; j < names.size(); ++j)
            m[names[j].get<std::string>()] = Vec3(frame[3 * j], frame[3 * j + 1], frame[3 * j + 2]);
        out.push_back(std::move(m));
    }
    return out;
}

struct Agreement {
    double max_error = 0;       // metres, over every frame and matched joint
    int frames = 0, joints = 0; // compared
    std::string worst;          // "joint @ frame"
};

// Largest distance between a and b over the frames both have, for the joints of a whose name
// (through rename, when given) is in b.
inline Agreement compare_positions(const NamedFrames& a, const NamedFrames& b,
                                   const std::map<std::string, std::string>& rename = {}) {
    Agreement r;
    r.frames = int(std::min(a.size(), b.size()));
    for (int f = 0; f < r.frames; ++f) {
        int matched = 0;
        for (const auto& [name, p] : a[size_t(f)]) {
            auto rn = rename.find(name);
            auto it = b[size_t(f)].find(rn == rename.end() ? name : rn->second);
            if (it == b[size_t(f)].end()) continue;
            ++matched;
            double e = (p - it->second).norm();
            if (e > r.max_error) { r.max_error = e; r.worst = name + " @ frame " + std::to_string(f); }
        }
        r.joints = std::max(r.joints, matched);
    }
    return r;
}

inline std::map<std::string, std::string> bone_map(const nlohmann::json& entry) {
    std::map<std::string, std::string> m;
    if (entry.contains("bone_map") && entry.at("bone_map").is_object())
        for (auto it = entry.at("bone_map").begin(); it != entry.at("bone_map").end(); ++it) m[it.key()] = it.value();
    return m;
}

}  // namespace mograph::test

// Skip when scripts/make-test-animations has not run (no Blender), fail under MOGRAPH_REQUIRE_DATA=1.
#define MOGRAPH_REQUIRE_ANIMATIONS()                                                                  \
    do {                                                                                              \
        if (!std::filesystem::exists(::mograph::test::animation("manifest.json"))) {                  \
            if (::mograph::test::data_required())                                                     \
                FAIL() << "missing " << ::mograph::test::animation("manifest.json")                   \
                       << " (run scripts/make-test-animations; MOGRAPH_REQUIRE_DATA=1)";              \
            GTEST_SKIP() << "no test animations at " << ::mograph::test::animations_dir()             \
                         << " (scripts/make-test-animations makes them with Blender)";               \
        }                                                                                             \
    } while (0)
