// libFuzzer entry point for the C3D reader: any bytes either parse or throw InputError
// (ParseError is one); anything else (another exception, a crash, a sanitizer report) is a bug.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "mograph/c3d.hpp"
#include "mograph/error.hpp"
#include "mograph/markers.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    try {
        mograph::MarkerMotion m =
            mograph::parse_c3d(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.c3d");
        if (m.frames() > 0 && m.frames() * m.markers() <= 100000) mograph::markers_to_motion(m);
    } catch (const mograph::InputError&) {
    }
    return 0;
}
