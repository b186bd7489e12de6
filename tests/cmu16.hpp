// CMU subject 16's ten walking trials (the paper-experiment tests' real data set).
#pragma once
#include <string>
#include <vector>

#include "mograph/asf_amc.hpp"
#include "test_support.hpp"

namespace mograph::test {

// Fills `clips` with the walks, or skips (fails under MOGRAPH_REQUIRE_DATA=1) when a file is
// missing; callers return when ::testing::Test::IsSkipped() or HasFatalFailure().
inline void load_subject16_walks(std::vector<Motion>& clips) {
    const char* trials[] = {"12", "13", "14", "15", "16", "17", "18", "24", "26", "29"};
    MOGRAPH_REQUIRE_MOCAP("cmu/asf_amc/16.asf");
    for (const char* t : trials) {
        std::string amc = std::string("cmu/asf_amc/16_") + t + ".amc";
        MOGRAPH_REQUIRE_MOCAP(amc);
        clips.push_back(load_asf_amc(mocap("cmu/asf_amc/16.asf"), mocap(amc)));
    }
}

}  // namespace mograph::test
