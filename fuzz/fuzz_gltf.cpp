// libFuzzer entry point for the glTF/GLB reader (tinygltf plus mograph's checks) and the sampling
// into motions: any bytes either load or throw InputError (ParseError is one); anything else is a
// bug. Motions that load are written back as GLB and read again, to run the writer on odd
// skeletons. A few-byte file can ask for hours of keys, so the frame limits are lowered here.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "mograph/anim_import.hpp"
#include "mograph/error.hpp"
#include "mograph/gltf_write.hpp"
#include "mograph/limits.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    static const bool limited = [] {
        mograph::limits().max_frames = 20000;
        mograph::limits().max_poses = 1'000'000;
        return true;
    }();
    (void)limited;
    std::string_view bytes(reinterpret_cast<const char*>(data), size);
    try {
        mograph::AnimSampleOptions opt;
        if (size % 3 == 0) opt.fps = 30;  // both the key rate and a given rate, without a separate corpus
        for (const mograph::Motion& m : mograph::import_gltf(bytes, "fuzz.glb", opt)) {
            if (size_t(m.frames()) * size_t(m.joints()) > 20000) continue;
            mograph::import_gltf(mograph::write_glb(m), "fuzz-written.glb");
        }
    } catch (const mograph::InputError&) {
    }
    return 0;
}
