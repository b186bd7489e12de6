// libFuzzer: the motion-graph JSON reader never crashes; bad input is an InputError.
#include <cstdint>
#include <string_view>

#include "mograph/error.hpp"
#include "mograph/graph_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    try {
        mograph::graph_from_json(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.json");
    } catch (const mograph::InputError&) {
    }
    return 0;
}
