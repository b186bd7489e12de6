// Long core work reports progress through this callback; front ends draw it (CLI bar, page bar).
#pragma once
#include <functional>
#include <string>

namespace mograph {

// stage: a short name ("grid", "train"); fraction in [0, 1].
using Progress = std::function<void(const std::string& stage, double fraction)>;

}  // namespace mograph
