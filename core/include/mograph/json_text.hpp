// JSON text for every writer of mograph: strings that are not valid UTF-8 (a C3D label in Latin-1,
// a BVH joint name, an uploaded file's name) never make a writer throw; each invalid byte becomes
// U+FFFD. Every `.dump(` of the project goes through here.
#pragma once
#include <string>

#include <nlohmann/json.hpp>

namespace mograph {

inline std::string dump_json(const nlohmann::json& j, int indent = -1) {
    return j.dump(indent, ' ', false, nlohmann::json::error_handler_t::replace);
}

}  // namespace mograph
