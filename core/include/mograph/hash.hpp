// FNV-1a 64: a stable hash for content-addressed ids and for comparing Q-tables across builds.
#pragma once
#include <cstdint>
#include <cstdio>
#include <string>
#include <string_view>

namespace mograph {

struct Hasher {
    uint64_t h = 0xcbf29ce484222325ULL;
    Hasher& bytes(const void* data, size_t n) {
        auto p = static_cast<const unsigned char*>(data);
        for (size_t i = 0; i < n; ++i) { h ^= p[i]; h *= 0x100000001b3ULL; }
        return *this;
    }
    Hasher& text(std::string_view s) { uint64_t n = s.size(); bytes(&n, 8); return bytes(s.data(), s.size()); }
    template <class T> Hasher& value(const T& v) { return bytes(&v, sizeof v); }
    std::string hex() const { char b[17]; std::snprintf(b, sizeof b, "%016llx", (unsigned long long)h); return b; }
};

}  // namespace mograph
