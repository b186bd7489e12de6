// C3D reader. Layout (C3D.ORG "The C3D File Format User Guide"): 512-byte blocks; block 1 is the
// header, the parameter section starts at the block named by header byte 0, the 3D/analog data
// at POINT:DATA_START. Every read goes through Reader, which checks the bounds first, so a
// damaged file gives a ParseError with the byte offset, never an out-of-range read.
#include "mograph/c3d.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <vector>

#include "mograph/error.hpp"
#include "mograph/file_io.hpp"
#include "mograph/limits.hpp"
#include "text_scan.hpp"

namespace mograph {
namespace {

constexpr size_t kBlock = 512;
enum class Processor { Intel = 84, Dec = 85, Mips = 86 };

class Reader {
public:
    Reader(std::string_view b, const std::string& name) : b_(b), name_(name) {}
    size_t size() const { return b_.size(); }
    Processor proc = Processor::Intel;

    [[noreturn]] void fail(size_t off, const std::string& reason) const {
        throw ParseError(name_, 0, long(off), reason);
    }
    void need(size_t off, size_t n, const char* what) const {
        if (off > b_.size() || n > b_.size() - off)
            fail(std::min(off, b_.size()), std::string(what) + " runs past the end of the file (" +
                                               std::to_string(b_.size()) + " bytes)");
    }
    uint8_t u8(size_t off, const char* what) const {
        need(off, 1, what);
        return uint8_t(b_[off]);
    }
    int8_t i8(size_t off, const char* what) const { return int8_t(u8(off, what)); }
    uint16_t u16(size_t off, const char* what) const {
        need(off, 2, what);
        uint16_t a = uint8_t(b_[off]), c = uint8_t(b_[off + 1]);
        return proc == Processor::Mips ? uint16_t(a << 8 | c) : uint16_t(c << 8 | a);
    }
    int16_t i16(size_t off, const char* what) const { return int16_t(u16(off, what)); }
    // A 32-bit float in the file's format, as a double.
    double f32(size_t off, const char* what) const {
        need(off, 4, what);
        uint32_t x[4];
        for (int k = 0; k < 4; ++k) x[k] = uint8_t(b_[off + k]);
        if (proc == Processor::Mips) return ieee(x[0] << 24 | x[1] << 16 | x[2] << 8 | x[3]);
        if (proc == Processor::Intel) return ieee(x[3] << 24 | x[2] << 16 | x[1] << 8 | x[0]);
        // DEC (VAX F-float): two little-endian 16-bit words, the high one first. Bits as in
        // IEEE (sign, 8-bit exponent, 23-bit fraction) but the value is 0.1f × 2^(e−128), i.e.
        // (1 + f/2^23) × 2^(e−129); e = 0 is zero (or, with the sign set, "reserved" = NaN).
        uint32_t bits = (x[1] << 24 | x[0] << 16 | x[3] << 8 | x[2]);
        uint32_t e = (bits >> 23) & 0xff, frac = bits & 0x7fffff;
        bool neg = bits >> 31;
        if (e == 0) return neg ? std::numeric_limits<double>::quiet_NaN() : 0.0;
        double v = std::ldexp(1.0 + double(frac) / 8388608.0, int(e) - 129);
        return neg ? -v : v;
    }
    std::string_view chars(size_t off, size_t n, const char* what) const {
        need(off, n, what);
        return b_.substr(off, n);
    }

private:
    static double ieee(uint32_t bits) {
        float f;
        std::memcpy(&f, &bits, 4);
        return double(f);
    }
    std::string_view b_;
    const std::string& name_;
};

// A double for a message, without converting an out-of-range value to an integer type.
std::string num_str(double v) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.10g", v);
    return buf;
}

// Text of a parameter without its padding (blanks and NULs).
std::string trim(std::string_view s) { return std::string(scan::trim(s, std::string_view(" \t\0", 3))); }

// One parameter record: where its data is, its type (-1 char, 1 byte, 2 int16, 4 float) and
// dimensions.
struct Param {
    int group_id = 0;
    std::string name;
    int type = 0;
    std::vector<size_t> dims;
    size_t count = 0;      // product of dims (1 for a scalar)
    size_t data = 0;       // byte offset of the data
};

struct Parameters {
    std::vector<std::pair<int, std::string>> groups;  // id (positive) -> name
    std::vector<Param> params;

    const Param* find(const std::string& group, const std::string& name) const {
        for (auto& g : groups) {
            if (g.second != group) continue;
            for (auto& p : params)
                if (p.group_id == g.first && p.name == name) return &p;
        }
        return nullptr;
    }
};

// Walk the linked list of group and parameter records starting at `start` (the byte after the
// 4-byte section header). Each record's "next" offset must move strictly forward, so the walk
// ends (a backward or zero-length link is reported as a loop).
Parameters read_parameters(const Reader& r, size_t start) {
    Parameters out;
    size_t pos = start;
    for (;;) {
        int8_t nl = r.i8(pos, "parameter record");
        int8_t id = r.i8(pos + 1, "parameter record");
        if (nl == 0 || id == 0) break;  // end of the section
        size_t len = size_t(nl < 0 ? -int(nl) : int(nl));  // negative length = locked
        std::string name = scan::upper(trim(r.chars(pos + 2, len, "parameter name")));
        size_t q = pos + 2 + len;
        int16_t next = r.i16(q, "parameter record");
        if (id < 0) {
            size_t dl = r.u8(q + 2, "group description");
            r.need(q + 3, dl, "group description");
            out.groups.push_back({-int(id), name});
        } else {
            Param p;
            p.group_id = id;
            p.name = name;
            p.type = r.i8(q + 2, "parameter type");
            if (p.type != -1 && p.type != 1 && p.type != 2 && p.type != 4)
                r.fail(q + 2, "parameter " + name + " has unknown data type " + std::to_string(p.type));
            size_t nd = r.u8(q + 3, "parameter dimensions");
            p.count = 1;
            const size_t elem = size_t(p.type < 0 ? 1 : p.type);
            for (size_t k = 0; k < nd; ++k) {
                p.dims.push_back(r.u8(q + 4 + k, "parameter dimensions"));
                p.count *= p.dims.back();
                // Bounded at every step, so the product never overflows.
                if (p.count * elem > r.size())
                    r.fail(q + 4 + k, "parameter " + name + " data runs past the end of the file (" +
                                          std::to_string(r.size()) + " bytes)");
            }
            p.data = q + 4 + nd;
            r.need(p.data, p.count * elem, "parameter data");
            size_t dl = r.u8(p.data + p.count * elem, "parameter description");
            r.need(p.data + p.count * elem + 1, dl, "parameter description");
            out.params.push_back(std::move(p));
        }
        if (next == 0) break;  // the last record
        if (next < 2)
            r.fail(q, "parameter block loops (record '" + name + "' links back to byte " +
                          std::to_string(long(q) + next) + ")");
        pos = q + size_t(next);
    }
    return out;
}

double number(const Reader& r, const Param& p, size_t i = 0) {
    const char* what = "parameter data";
    switch (p.type) {
    case 1: return double(r.u8(p.data + i, what));
    case 2: return double(r.i16(p.data + 2 * i, what));
    case 4: return r.f32(p.data + 4 * i, what);
    default: r.fail(p.data, "parameter " + p.name + " is text where a number was expected");
    }
}
// Counts and block numbers are written as int16 but can exceed 32767: read them unsigned.
double count_value(const Reader& r, const Param& p) {
    if (p.type == 2) return double(r.u16(p.data, "parameter data"));
    return number(r, p);
}

// Strings of a char parameter: dims [length, n] -> n strings; dims [] or [length] -> one.
std::vector<std::string> strings(const Reader& r, const Param& p) {
    if (p.type != -1) r.fail(p.data, "parameter " + p.name + " is a number where text was expected");
    std::vector<std::string> out;
    if (p.dims.empty()) return {std::string(r.chars(p.data, 1, "parameter data"))};
    size_t len = p.dims[0], n = p.count / (len ? len : 1);
    if (len == 0) return out;
    for (size_t k = 0; k < n; ++k) out.push_back(trim(r.chars(p.data + k * len, len, "parameter data")));
    return out;
}

// Fill every run of missing samples of every marker (see c3d.hpp for the rules).
void fill_gaps(MarkerMotion& mm, const std::vector<uint8_t>& valid, bool fill) {
    const int F = mm.frames(), M = mm.markers();
    const double nan = std::numeric_limits<double>::quiet_NaN();
    for (int m = 0; m < M; ++m) {
        int f = 0;
        while (f < F) {
            if (valid[size_t(f) * M + m]) { ++f; continue; }
            int a = f;
            while (f < F && !valid[size_t(f) * M + m]) ++f;
            int b = f - 1;  // missing run [a, b]
            mm.gaps.push_back({m, a, b});
            for (int g = a; g <= b; ++g) {
                Vec3& p = mm.at(g, m);
                if (!fill) { p = Vec3(nan, nan, nan); continue; }
                mm.filled[size_t(g) * M + m] = 1;
                if (a > 0 && b < F - 1) {
                    const Vec3& p0 = mm.at(a - 1, m);
                    const Vec3& p1 = mm.at(b + 1, m);
                    double t = double(g - (a - 1)) / double(b + 1 - (a - 1));
                    p = p0 + t * (p1 - p0);
                } else if (a > 0) {
                    p = mm.at(a - 1, m);
                } else if (b < F - 1) {
                    p = mm.at(b + 1, m);
                } else {
                    p = Vec3::Zero();  // never seen
                }
            }
        }
    }
}

// ---- the stages of parse_c3d ----------------------------------------------------------------

// Header block: the key byte, the parameter section (its block and processor type) and the
// header's own copies of the point settings (words are 1-based: word w at byte 2(w-1)).
struct Header {
    size_t param_start = 0;  // byte of the parameter section's 4-byte header
    double points = 0, analog = 0, scale = 0, data_block = 0, analog_per_frame = 0, rate = 0;
    long first = 0, last = 0;
};

Header read_header(Reader& r) {
    const size_t size = r.size();
    if (size < kBlock)
        r.fail(size, "file is shorter than the 512-byte C3D header (" + std::to_string(size) + " bytes)");
    const size_t pblock = r.u8(0, "header");
    if (r.u8(1, "header") != 0x50)
        r.fail(1, "not a C3D file (header byte 1 is " + std::to_string(r.u8(1, "header")) + ", expected 80)");
    if (pblock == 0) r.fail(0, "parameter section pointer is block 0 (blocks start at 1)");
    Header h;
    h.param_start = (pblock - 1) * kBlock;
    if (h.param_start + 4 > size)
        r.fail(0, "parameter section pointer (block " + std::to_string(pblock) + ", byte " + std::to_string(h.param_start) +
                      ") is past the end of the file (" + std::to_string(size) + " bytes)");
    const int proc = r.u8(h.param_start + 3, "parameter header");
    if (proc != 84 && proc != 85 && proc != 86)
        r.fail(h.param_start + 3, "unknown processor type " + std::to_string(proc) + " (supported: 84 Intel, 85 DEC, 86 MIPS)");
    r.proc = Processor(proc);
    h.points = r.u16(2, "header");
    h.analog = r.u16(4, "header");
    h.first = r.u16(6, "header");
    h.last = r.u16(8, "header");
    h.scale = r.f32(12, "header");
    h.data_block = r.u16(16, "header");
    h.analog_per_frame = r.u16(18, "header");
    h.rate = r.f32(20, "header");
    return h;
}

// Where the 3D points are and how they are stored. Every value read from the file is
// range-checked before it becomes an integer.
struct PointLayout {
    size_t used = 0;         // markers
    double scale = 0;        // POINT:SCALE; < 0: float storage
    bool is_float = false;
    double rate = 0;
    size_t data_start = 0;   // byte of the first frame
    size_t frames = 0;
    double analog = 0;       // analog words per 3D frame
    uint64_t word = 2;       // bytes per stored value
    uint64_t frame_words = 0;
};

// A numeric parameter's first value (a count reads unsigned), or the header's copy when the
// parameter is absent; `where` gets the byte it came from, for errors.
double setting(const Reader& r, const Parameters& P, const char* g, const char* n, double fallback, size_t fallback_off,
               size_t& where, bool count) {
    const Param* p = P.find(g, n);
    if (!p || p->count == 0 || p->type == -1) {
        where = fallback_off;
        return fallback;
    }
    where = p->data;
    return count ? count_value(r, *p) : number(r, *p);
}

void read_point_settings(const Reader& r, const Header& h, const Parameters& P, PointLayout& L) {
    size_t off = 0;
    const double used = setting(r, P, "POINT", "USED", h.points, 2, off, true);
    if (!(used >= 1)) r.fail(off, "the file has no 3D points (POINT:USED = " + num_str(used) + ")");
    if (used > limits().max_markers)
        r.fail(off, "POINT:USED = " + num_str(used) + " markers is more than the limit of " +
                        std::to_string(limits().max_markers) + " (limits().max_markers)");
    L.used = size_t(used);

    L.scale = setting(r, P, "POINT", "SCALE", h.scale, 12, off, false);
    if (!std::isfinite(L.scale) || L.scale == 0) r.fail(off, "POINT:SCALE is zero or not a number");
    L.is_float = L.scale < 0;
    L.word = L.is_float ? 4 : 2;

    L.rate = setting(r, P, "POINT", "RATE", h.rate, 20, off, false);
    if (!std::isfinite(L.rate) || L.rate <= 0) r.fail(off, "POINT:RATE must be a positive number, got " + num_str(L.rate));
    if (!(L.rate >= limits().min_fps && L.rate <= limits().max_fps))
        r.fail(off, "POINT:RATE " + num_str(L.rate) + " Hz is outside " + num_str(limits().min_fps) + ".." +
                        num_str(limits().max_fps) + " Hz (limits().min_fps, max_fps)");

    const double data_block = setting(r, P, "POINT", "DATA_START", h.data_block, 16, off, true);
    if (!(data_block >= 1)) r.fail(off, "POINT:DATA_START is block " + num_str(data_block) + " (blocks start at 1)");
    if (data_block > double(r.size() / kBlock + 1))
        r.fail(off, "POINT:DATA_START (block " + num_str(data_block) + ") is past the end of the file (" +
                        std::to_string(r.size()) + " bytes)");
    L.data_start = (size_t(data_block) - 1) * kBlock;
}

// Frames: the header's first..last, or POINT:FRAMES when the header has none (or a float FRAMES
// larger than the 16-bit header can hold).
void read_frame_count(const Reader& r, const Header& h, const Parameters& P, PointLayout& L) {
    double frames = h.last >= h.first ? double(h.last - h.first + 1) : 0.0;
    size_t off = 6;
    if (const Param* p = P.find("POINT", "FRAMES"); p && p->count > 0 && p->type != -1) {
        double pf = count_value(r, *p);
        if (frames == 0 || (p->type == 4 && pf > frames)) { frames = pf; off = p->data; }
    }
    if (!std::isfinite(frames) || frames < 1) r.fail(off, "the file has no frames (last frame before first)");
    if (frames > double(limits().max_frames))
        r.fail(off, "frame count " + num_str(frames) + " is more than the limit of " +
                        std::to_string(limits().max_frames) + " (limits().max_frames)");
    L.frames = size_t(frames);
}

// Analog words per 3D frame: ANALOG:USED channels x samples per frame (ANALOG:RATE / POINT:RATE);
// the header's total when the ANALOG group is absent.
void read_analog_words(const Reader& r, const Header& h, const Parameters& P, PointLayout& L) {
    L.analog = h.analog;
    const Param* au = P.find("ANALOG", "USED");
    if (!au || au->count == 0 || au->type == -1) return;
    double channels = count_value(r, *au);
    if (!(channels >= 0 && channels <= 65535))
        r.fail(au->data, "ANALOG:USED = " + num_str(channels) + " is not a channel count");
    double spf = h.analog_per_frame;
    if (const Param* ar = P.find("ANALOG", "RATE"); ar && ar->count > 0 && ar->type != -1) {
        double ratio = number(r, *ar) / L.rate;
        if (channels > 0 && (!std::isfinite(ratio) || ratio < 0.5 || ratio > 1e5 || std::fabs(ratio - std::round(ratio)) > 1e-3))
            r.fail(ar->data, "ANALOG:RATE / POINT:RATE = " + num_str(ratio) + " is not a whole number of samples per frame");
        if (std::isfinite(ratio)) spf = std::round(ratio);
    }
    L.analog = channels > 0 ? channels * spf : 0.0;
}

// Size check before any allocation: (4 words per point + analog words) x frames.
void check_data_size(const Reader& r, PointLayout& L) {
    L.frame_words = 4 * uint64_t(L.used) + uint64_t(L.analog);
    const uint64_t need = uint64_t(L.frames) * L.frame_words * L.word;
    if (L.data_start > r.size() || need > r.size() - L.data_start)
        r.fail(std::min(L.data_start, r.size()),
               std::to_string(L.frames) + " frames × " + std::to_string(L.used) + " points" +
                   (L.analog > 0 ? " + " + std::to_string(uint64_t(L.analog)) + " analog samples" : std::string()) + " (" +
                   std::to_string(need) + " bytes from byte " + std::to_string(L.data_start) +
                   ") run past the end of the file (" + std::to_string(r.size()) + " bytes)");
}

PointLayout point_layout(const Reader& r, const Header& h, const Parameters& P) {
    PointLayout L;
    read_point_settings(r, h, P, L);
    read_frame_count(r, h, P, L);
    read_analog_words(r, h, P, L);
    check_data_size(r, L);
    return L;
}

// POINT:UNITS: metres per unit and its name ("mm" when absent).
void read_units(const Reader& r, const Parameters& P, MarkerMotion& mm) {
    mm.unit_scale = 0.001;
    mm.unit = "mm";
    const Param* pu = P.find("POINT", "UNITS");
    if (!pu) return;
    std::vector<std::string> u = strings(r, *pu);
    std::string s = u.empty() ? std::string() : scan::upper(u[0]);
    if (s.empty() || s == "MM") { mm.unit_scale = 0.001; mm.unit = "mm"; }
    else if (s == "CM") { mm.unit_scale = 0.01; mm.unit = "cm"; }
    else if (s == "M") { mm.unit_scale = 1.0; mm.unit = "m"; }
    else r.fail(pu->data, "POINT:UNITS '" + u[0] + "' is not mm, cm or m");
}

// Labels: LABELS, then LABELS2, LABELS3, ... (files with more than 255 points); "P1", "P2", ...
// when there are none.
std::vector<std::string> read_labels(const Reader& r, const Parameters& P, size_t used) {
    std::vector<std::string> labels;
    size_t labels_off = 0;
    bool any_labels = false;
    for (int k = 1; labels.size() < used; ++k) {
        const Param* pl = P.find("POINT", k == 1 ? "LABELS" : "LABELS" + std::to_string(k));
        if (!pl) break;
        if (!any_labels) labels_off = pl->data;
        any_labels = true;
        for (auto& s : strings(r, *pl)) labels.push_back(s);
    }
    if (!any_labels) {
        for (size_t k = 0; k < used; ++k) labels.push_back("P" + std::to_string(k + 1));
    } else if (labels.size() < used) {
        r.fail(labels_off, "POINT:LABELS has " + std::to_string(labels.size()) + " label(s) but POINT:USED is " +
                               std::to_string(used));
    }
    labels.resize(used);
    return labels;
}

// The 3D samples in metres, Y up; `valid` marks the ones seen (residual >= 0, finite coordinates).
void read_points(const Reader& r, const PointLayout& L, MarkerMotion& mm, std::vector<uint8_t>& valid) {
    const size_t frames = L.frames, used = L.used;
    mm.position.assign(frames * used, Vec3::Zero());
    mm.filled.assign(frames * used, 0);
    valid.assign(frames * used, 0);
    const double s = L.is_float ? mm.unit_scale : L.scale * mm.unit_scale;
    const double far2 = limits().max_coordinate_m * limits().max_coordinate_m;
    for (size_t f = 0; f < frames; ++f) {
        for (size_t m = 0; m < used; ++m) {
            const size_t o = L.data_start + size_t((uint64_t(f) * L.frame_words + 4 * m) * L.word);
            double x, y, z, res;
            if (L.is_float) {
                x = r.f32(o, "point data"); y = r.f32(o + 4, "point data"); z = r.f32(o + 8, "point data");
                res = r.f32(o + 12, "point data");
            } else {
                x = r.i16(o, "point data"); y = r.i16(o + 2, "point data"); z = r.i16(o + 4, "point data");
                res = r.i16(o + 6, "point data");
            }
            // Negative residual: the marker was not seen. NaN/inf coordinates: treated the same.
            if (!(res >= 0) || !std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z)) continue;
            const Vec3 p(x * s, z * s, -y * s);  // Z up -> Y up
            if (!(p.squaredNorm() <= far2))
                r.fail(o, "frame " + std::to_string(f + 1) + ": marker '" + mm.labels[m] + "' is " + num_str(p.norm()) +
                              " m from the origin (POINT:UNITS " + mm.unit + "), more than the " +
                              num_str(limits().max_coordinate_m) + " m of limits().max_coordinate_m");
            valid[f * used + m] = 1;
            mm.position[f * used + m] = p;
        }
    }
}

}  // namespace

MarkerMotion parse_c3d(std::string_view bytes, const std::string& name, const C3dOptions& opt) {
    Reader r(bytes, name);
    const Header h = read_header(r);
    const Parameters P = read_parameters(r, h.param_start + 4);
    const PointLayout L = point_layout(r, h, P);
    MarkerMotion mm;
    mm.name = base_name(name);  // errors name the path as given; the motion, the file
    mm.format = "c3d";
    read_units(r, P, mm);
    mm.labels = read_labels(r, P, L.used);
    mm.fps = L.rate;
    std::vector<uint8_t> valid;
    read_points(r, L, mm, valid);
    fill_gaps(mm, valid, opt.fill_gaps);
    return mm;
}

MarkerMotion load_c3d(const std::string& path, const C3dOptions& opt) {
    return parse_c3d(read_file(path), path, opt);
}

}  // namespace mograph
