// Shared test helpers: where the real CMU data lives, and skipping or failing when it is absent.
#pragma once
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <unistd.h>

namespace mograph::test {

inline std::string data_dir() {
    if (const char* d = std::getenv("MOGRAPH_DATA_DIR"); d && *d) return d;
    return MOGRAPH_DEFAULT_DATA_DIR;
}

inline bool data_required() {
    const char* r = std::getenv("MOGRAPH_REQUIRE_DATA");
    return r && std::string(r) == "1";
}

// Full path of a file under the mocap folder, e.g. mocap("cmu/bvh/07_01.bvh").
inline std::string mocap(const std::string& rel) { return data_dir() + "/" + rel; }

inline std::string read_file(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

// A fresh folder for this test's files ("/tmp/mograph-Suite.Name-PID/"): ctest runs tests in
// parallel processes, so a shared file name in TempDir() would let them overwrite each other.
inline std::string scratch_dir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string d = ::testing::TempDir() + "mograph-" + (info ? std::string(info->test_suite_name()) + "." + info->name() : "test") +
                    "-" + std::to_string(::getpid()) + "/";
    std::filesystem::create_directories(d);
    return d;
}

inline std::string test_data(const std::string& rel) { return std::string(MOGRAPH_TEST_DATA) + "/" + rel; }

}  // namespace mograph::test

// Skip the test when the mocap file is missing, or fail it when MOGRAPH_REQUIRE_DATA=1.
#define MOGRAPH_REQUIRE_MOCAP(rel)                                                               \
    do {                                                                                         \
        if (!std::filesystem::exists(::mograph::test::mocap(rel))) {                             \
            if (::mograph::test::data_required())                                                \
                FAIL() << "missing " << ::mograph::test::mocap(rel) << " (MOGRAPH_REQUIRE_DATA=1)"; \
            GTEST_SKIP() << "no mocap data at " << ::mograph::test::mocap(rel)                   \
                         << " (set MOGRAPH_DATA_DIR)";                                           \
        }                                                                                        \
    } while (0)
