// libFuzzer: training and replay schedule parsing never crash; bad text is an InputError.
#include <cstdint>
#include <string>

#include "mograph/error.hpp"
#include "mograph/schedule.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    std::string text(reinterpret_cast<const char*>(data), size);
    try { mograph::parse_training_schedule(text); } catch (const mograph::InputError&) {}
    try { mograph::parse_replay_schedule(text); } catch (const mograph::InputError&) {}
    try { mograph::training_preset(text); } catch (const mograph::InputError&) {}
    return 0;
}
