// `mograph info` on the real files (table and JSON), and exit code 2 with the file named.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "test_support.hpp"
#include "cli_run.hpp"

using namespace mograph;

namespace {
// Runs the CLI, returns stdout; exit code in *code.
std::string run_cli(const std::string& args, int* code) {
    return mograph::test::run_command(std::string(MOGRAPH_CLI) + " " + args + " 2>/dev/null", code);
}
}  // namespace

TEST(CliInfo, TableAndJsonOnRealFiles) {
    MOGRAPH_REQUIRE_MOCAP("cmu/c3d/85_02.c3d");
    using test::mocap;
    int code = 0;
    std::string table = run_cli("info " + mocap("cmu/c3d/85_02.c3d") + " " + mocap("cmu/bvh/09_06.bvh"), &code);
    EXPECT_EQ(code, 0);
    EXPECT_NE(table.find("85_02.c3d"), std::string::npos) << table;
    EXPECT_NE(table.find("810"), std::string::npos) << table;
    EXPECT_NE(table.find("41 markers"), std::string::npos) << table;
    EXPECT_NE(table.find("142"), std::string::npos) << table;
    auto j = nlohmann::json::parse(run_cli("info --json --drop-tpose " + mocap("cmu/bvh/09_06.bvh"), &code));
    EXPECT_EQ(code, 0);
    EXPECT_EQ(j.at(0).at("frames"), 141);
    EXPECT_EQ(j.at(0).at("unit"), "cm");
    EXPECT_NEAR(j.at(0).at("fps").get<double>(), 120.0, 1e-3);
}

TEST(CliInfo, BadInputExitsTwoWithTheFileName) {
    int code = 0;
    FILE* p = popen((std::string(MOGRAPH_CLI) + " info /nonexistent/walk.bvh 2>&1").c_str(), "r");
    char buf[512] = {};
    size_t n = fread(buf, 1, sizeof buf - 1, p);
    int st = pclose(p);
    std::string err(buf, n);
    EXPECT_EQ(WEXITSTATUS(st), 2);
    EXPECT_NE(err.find("walk.bvh"), std::string::npos) << err;
    run_cli("info --unit parsecs x.bvh", &code);
    EXPECT_EQ(code, 2);
}
