// Viewer frames and their MGVF wire format (see viewer_frames.hpp).
#include "mograph/viewer_frames.hpp"

#include <algorithm>
#include <cstdint>
#include <cstring>

#include "mograph/error.hpp"
#include "mograph/kinematics.hpp"

namespace mograph {

namespace {

constexpr uint32_t kViewerVersion = 1;
const char* const kWhere = "<viewer frames>";

// Little-endian writers/readers (both targets are little-endian; memcpy keeps it well defined).
template <class T> void put(std::string& s, T v) { s.append(reinterpret_cast<const char*>(&v), sizeof v); }

struct Reader {
    const std::string& s;
    size_t at = 0;
    template <class T> T get(const char* what) {
        if (s.size() - at < sizeof(T)) throw ParseError(kWhere, 0, long(at), std::string("truncated before ") + what);
        T v;
        std::memcpy(&v, s.data() + at, sizeof v);
        at += sizeof v;
        return v;
    }
};

}  // namespace

ViewerFrames viewer_frames(const Motion& m) {
    ViewerFrames v;
    v.joints = m.joints();
    v.frames = m.frames();
    v.fps = m.fps;
    v.markers = m.format.find("c3d") != std::string::npos;
    for (const Joint& j : m.skeleton.joints) {
        v.parents.push_back(j.parent);
        v.names.push_back(j.name);
    }
    v.xyz.resize(size_t(v.frames) * size_t(v.joints) * 3);
    std::vector<Vec3> pos;
    std::vector<Quat> rot;
    for (int f = 0; f < v.frames; ++f) {
        forward_kinematics(m, f, pos, rot);
        float* out = v.xyz.data() + size_t(f) * size_t(v.joints) * 3;
        for (int j = 0; j < v.joints; ++j)
            for (int k = 0; k < 3; ++k) out[j * 3 + k] = float(pos[j][k]);
    }
    return v;
}

std::string encode_viewer_frames(const ViewerFrames& v) {
    std::string s;
    s.reserve(24 + v.parents.size() * 4 + v.xyz.size() * 4 + v.names.size() * 16);
    s.append("MGVF", 4);
    put<uint32_t>(s, kViewerVersion);
    put<uint32_t>(s, uint32_t(v.joints));
    put<uint32_t>(s, uint32_t(v.frames));
    put<float>(s, float(v.fps));
    put<uint32_t>(s, v.markers ? 1u : 0u);
    for (int p : v.parents) put<int32_t>(s, p);
    s.append(reinterpret_cast<const char*>(v.xyz.data()), v.xyz.size() * sizeof(float));
    for (int j = 0; j < v.joints; ++j) {
        const std::string& n = j < int(v.names.size()) ? v.names[j] : std::string();
        size_t len = std::min<size_t>(n.size(), 255);
        s.push_back(char(uint8_t(len)));
        s.append(n.data(), len);
    }
    return s;
}

std::string encode_viewer_frames(const Motion& m) { return encode_viewer_frames(viewer_frames(m)); }

ViewerFrames decode_viewer_frames(const std::string& bytes) {
    Reader r{bytes};
    if (bytes.size() < 4 || std::memcmp(bytes.data(), "MGVF", 4) != 0)
        throw ParseError(kWhere, 0, 0, "not viewer frames (magic MGVF missing)");
    r.at = 4;
    if (r.get<uint32_t>("version") != kViewerVersion) throw ParseError(kWhere, 0, 4, "unknown version");
    ViewerFrames v;
    uint32_t J = r.get<uint32_t>("joints"), F = r.get<uint32_t>("frames");
    v.fps = r.get<float>("fps");
    v.markers = (r.get<uint32_t>("flags") & 1u) != 0;
    // Check the size before allocating: a hostile header cannot ask for more than the bytes hold.
    uint64_t need = uint64_t(J) * 4 + uint64_t(F) * J * 12;
    if (need > bytes.size() - r.at) throw ParseError(kWhere, 0, long(r.at), "frame data runs past the end");
    v.joints = int(J);
    v.frames = int(F);
    for (uint32_t j = 0; j < J; ++j) {
        int p = r.get<int32_t>("parents");
        if (p < -1 || p >= int(j)) throw ParseError(kWhere, 0, long(r.at - 4), "bad parent index");
        v.parents.push_back(p);
    }
    v.xyz.resize(size_t(F) * J * 3);
    std::memcpy(v.xyz.data(), bytes.data() + r.at, v.xyz.size() * sizeof(float));
    r.at += v.xyz.size() * sizeof(float);
    for (uint32_t j = 0; j < J; ++j) {
        uint8_t n = r.get<uint8_t>("names");
        if (bytes.size() - r.at < n) throw ParseError(kWhere, 0, long(r.at), "truncated joint name");
        v.names.emplace_back(bytes.data() + r.at, n);
        r.at += n;
    }
    return v;
}

}  // namespace mograph
