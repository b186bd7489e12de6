// libFuzzer entry point for the BVH reader: any bytes either parse or throw InputError
// (ParseError is one); anything else (another exception, a crash, a hang, a sanitizer report) is
// a bug. Motions that parse are also written and read back, to run the writer on odd skeletons.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "mograph/bvh.hpp"
#include "mograph/error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    std::string_view text(reinterpret_cast<const char*>(data), size);
    try {
        mograph::BvhOptions opt;
        opt.drop_tpose = size % 2 == 1;  // exercise both paths without a separate corpus
        mograph::Motion m = mograph::parse_bvh(text, "fuzz.bvh", opt);
        if (size_t(m.frames()) * size_t(m.joints()) <= 100000) {
            std::string out = mograph::write_bvh(m);
            mograph::BvhOptions metres;
            metres.unit_scale = 1;
            mograph::parse_bvh(out, "fuzz-written.bvh", metres);
        }
    } catch (const mograph::InputError&) {
    }
    return 0;
}
