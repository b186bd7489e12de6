#include "mograph/limits.hpp"

namespace mograph {

Limits& limits() {
    static Limits l;
    return l;
}

}  // namespace mograph
