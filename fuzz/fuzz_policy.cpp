// libFuzzer: the policy reader (JSON) never crashes; bad input is an InputError.
#include <cstdint>
#include <string_view>

#include "mograph/error.hpp"
#include "mograph/policy.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    try {
        mograph::policy_from_text(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.json");
    } catch (const mograph::InputError&) {
    }
    return 0;
}
