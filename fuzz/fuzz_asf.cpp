// libFuzzer entry point for the ASF skeleton reader: any bytes either parse or throw InputError
// (ParseError is one); anything else (another exception, a crash, a sanitizer report) is a bug.
// A skeleton that parses is also turned into a one-frame Motion, to exercise the mapping.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "mograph/asf_amc.hpp"
#include "mograph/error.hpp"
#include "mograph/kinematics.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    try {
        mograph::AsfSkeleton s =
            mograph::parse_asf(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.asf");
        if (s.bones.size() <= 200) {
            // Frame 1 with no values: valid only when no bone and no root channel has dof.
            mograph::Motion m = mograph::parse_amc("1\n", s, "fuzz.amc");
            mograph::forward_kinematics(m, 0);
        }
    } catch (const mograph::InputError&) {
    }
    return 0;
}
