// libFuzzer: training and replay schedule parsing never crash; bad text is an InputError.
// Schedules that parse are also scaled (largest-remainder rounding) and labelled, as train does.
#include <cstdint>
#include <string>

#include "mograph/error.hpp"
#include "mograph/schedule.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    std::string text(reinterpret_cast<const char*>(data), size);
    try {
        mograph::Schedule s = mograph::parse_training_schedule(text);
        s.directions();
        mograph::scaled_to(s, long(1 + size % 5000));
    } catch (const mograph::InputError&) {
    }
    try { mograph::parse_replay_schedule(text).directions(); } catch (const mograph::InputError&) {}
    try { mograph::training_preset(text); } catch (const mograph::InputError&) {}
    return 0;
}
