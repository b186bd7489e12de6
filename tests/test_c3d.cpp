// C3D loader: synthetic files written here (every processor type, integer and float storage,
// analog data, gaps), the real CMU files (counts from SOURCES.md, physical sanity), markers as a
// Motion (FK gives the markers back; markers_to_motion itself: test_markers.cpp), and malformed input (ParseError with the file and byte).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <set>

#include "mograph/c3d.hpp"
#include "mograph/error.hpp"
#include "mograph/limits.hpp"
#include "mograph/kinematics.hpp"
#include "mograph/markers.hpp"
#include "mograph/rng.hpp"
#include "marker_check.hpp"
#include "test_support.hpp"

using namespace mograph;
using test::expect_fk_equals_markers;

namespace {

// ---- a small C3D writer (independent of the reader: it follows the format description) -------

struct Synth {
    int proc = 84;                       // 84 Intel, 85 DEC, 86 MIPS
    bool is_float = false;
    double scale = 0.5;                  // |scale|; negative written when is_float
    double rate = 120;
    std::string units = "mm";
    std::vector<std::string> labels;
    int frames = 0;
    // frames × markers raw samples (file units; integers for integer storage): x, y, z, residual.
    std::vector<std::array<double, 4>> samples;
    int analog_channels = 0;
    int analog_per_frame = 0;            // samples per channel per 3D frame
};

struct Out {
    int proc;
    std::string b;
    void u8(int v) { b.push_back(char(uint8_t(v))); }
    void i16(int v) {
        uint16_t u = uint16_t(int16_t(v));
        if (proc == 86) { u8(u >> 8); u8(u & 0xff); }
        else { u8(u & 0xff); u8(u >> 8); }
    }
    void f32(double v) {
        float f = float(proc == 85 ? 4 * v : v);  // a DEC F-float has the bits of the IEEE float of 4v
        uint32_t bits;
        std::memcpy(&bits, &f, 4);
        if (proc == 86) { u8(bits >> 24); u8(bits >> 16); u8(bits >> 8); u8(bits); }
        else if (proc == 84) { u8(bits); u8(bits >> 8); u8(bits >> 16); u8(bits >> 24); }
        else { u8(bits >> 16); u8(bits >> 24); u8(bits); u8(bits >> 8); }
    }
    void pad_to_block() { while (b.size() % 512) u8(0); }
};

// A parameter record: data bytes already encoded for the processor.
struct Rec {
    int group;          // negative: a group with that id; positive: a parameter of that group
    std::string name;
    int type = 0;
    std::vector<int> dims;
    std::string data;
};

std::string encode_params(int proc, const std::vector<Rec>& recs) {
    Out o{proc, {}};
    for (size_t k = 0; k < recs.size(); ++k) {
        const Rec& r = recs[k];
        o.u8(int(r.name.size()));
        o.u8(r.group);
        o.b += r.name;
        const bool last = k + 1 == recs.size();
        if (r.group < 0) {
            o.i16(last ? 0 : 2 + 1);
            o.u8(0);
        } else {
            o.i16(last ? 0 : int(2 + 2 + r.dims.size() + r.data.size() + 1));
            o.u8(r.type);
            o.u8(int(r.dims.size()));
            for (int d : r.dims) o.u8(d);
            o.b += r.data;
            o.u8(0);
        }
    }
    return o.b;
}

std::string write_c3d(const Synth& s) {
    const int M = int(s.labels.size());
    const int proc = s.proc;
    auto num16 = [&](int v) { Out o{proc, {}}; o.i16(v); return o.b; };
    auto numf = [&](double v) { Out o{proc, {}}; o.f32(v); return o.b; };
    auto text = [](const std::vector<std::string>& xs, int len) {
        std::string d;
        for (auto& x : xs) d += x + std::string(size_t(len) - x.size(), ' ');
        return d;
    };
    const double scale = s.is_float ? -s.scale : s.scale;
    std::vector<Rec> recs = {{-1, "POINT"}, {1, "DATA_START", 2, {}, num16(0)}, {1, "USED", 2, {}, num16(M)},
                             {1, "SCALE", 4, {}, numf(scale)}, {1, "RATE", 4, {}, numf(s.rate)},
                             {1, "FRAMES", 2, {}, num16(s.frames)},
                             {1, "UNITS", -1, {int(s.units.size())}, s.units}};
    // LABELS holds at most 255 names; the rest go to LABELS2.
    for (int first = 0, k = 1; first < M; first += 255, ++k) {
        std::vector<std::string> part(s.labels.begin() + first, s.labels.begin() + std::min(M, first + 255));
        recs.push_back({1, k == 1 ? "LABELS" : "LABELS" + std::to_string(k), -1, {8, int(part.size())}, text(part, 8)});
    }
    recs.push_back({-2, "ANALOG"});
    recs.push_back({2, "USED", 2, {}, num16(s.analog_channels)});
    recs.push_back({2, "RATE", 4, {}, numf(s.rate * s.analog_per_frame)});
    std::string params = encode_params(proc, recs);
    const int pblocks = int((4 + params.size() + 511) / 512);
    const int data_block = 2 + pblocks;
    recs[1].data = num16(data_block);  // same size as the placeholder
    params = encode_params(proc, recs);
    EXPECT_LE(4 + params.size(), size_t(pblocks) * 512);

    Out o{proc, {}};
    o.u8(2);
    o.u8(0x50);
    o.i16(M);
    o.i16(s.analog_channels * s.analog_per_frame);
    o.i16(1);
    o.i16(s.frames);
    o.i16(0);
    o.f32(scale);
    o.i16(data_block);
    o.i16(s.analog_per_frame);
    o.f32(s.rate);
    o.pad_to_block();
    o.u8(1);
    o.u8(0x50);
    o.u8(pblocks);
    o.u8(proc);
    o.b += params;
    o.pad_to_block();
    EXPECT_EQ(o.b.size(), size_t(data_block - 1) * 512);
    for (int f = 0; f < s.frames; ++f) {
        for (int m = 0; m < M; ++m)
            for (double v : s.samples[size_t(f) * M + m]) {
                if (s.is_float) o.f32(v);
                else o.i16(int(v));
            }
        // Analog values of -1 everywhere: misread as point data they would look like gaps.
        for (int a = 0; a < s.analog_channels * s.analog_per_frame; ++a) {
            if (s.is_float) o.f32(-1);
            else o.i16(-1);
        }
    }
    return o.b;
}

// Three markers, five frames. Marker B is missing in frames 1-2 (an inner gap), marker C in
// frame 0 (held from frame 1) and frame 4 (held from frame 3).
Synth small(int proc, bool is_float) {
    Synth s;
    s.proc = proc;
    s.is_float = is_float;
    s.labels = {"LFHD", "Male:B", "C"};
    s.frames = 5;
    for (int f = 0; f < 5; ++f) {
        s.samples.push_back({double(100 + f), double(-200 + 10 * f), double(3000 - f), 4});
        bool bmiss = f == 1 || f == 2;
        s.samples.push_back({bmiss ? 9999 : double(-40 * f), bmiss ? 9999 : 7.0, bmiss ? 9999 : double(20 * f), bmiss ? -1.0 : 2});
        bool cmiss = f == 0 || f == 4;
        s.samples.push_back({cmiss ? 0 : 1.0, cmiss ? 0 : double(2 * f), cmiss ? 0 : -3.0, cmiss ? -1.0 : 0});
    }
    return s;
}

// File units (x, y, z) Z up -> metres Y up, as the reader must compute it.
Vec3 expect_point(const Synth& s, double x, double y, double z) {
    const double u = s.units == "mm" ? 0.001 : s.units == "cm" ? 0.01 : 1.0;
    const double k = s.is_float ? u : s.scale * u;
    return Vec3(x * k, z * k, -y * k);
}

void expect_small(const Synth& s, const MarkerMotion& m) {
    ASSERT_EQ(m.markers(), 3);
    ASSERT_EQ(m.frames(), 5);
    EXPECT_EQ(m.labels, s.labels);
    EXPECT_EQ(m.fps, 120);
    auto raw = [&](int f, int k) { auto& r = s.samples[size_t(f) * 3 + k]; return expect_point(s, r[0], r[1], r[2]); };
    for (int f = 0; f < 5; ++f) EXPECT_NEAR((m.at(f, 0) - raw(f, 0)).norm(), 0, 1e-12) << f;
    // B: frames 1, 2 interpolated between frames 0 and 3.
    EXPECT_NEAR((m.at(0, 1) - raw(0, 1)).norm(), 0, 1e-12);
    EXPECT_NEAR((m.at(3, 1) - raw(3, 1)).norm(), 0, 1e-12);
    EXPECT_NEAR((m.at(1, 1) - (raw(0, 1) + (raw(3, 1) - raw(0, 1)) / 3.0)).norm(), 0, 1e-12);
    EXPECT_NEAR((m.at(2, 1) - (raw(0, 1) + 2.0 * (raw(3, 1) - raw(0, 1)) / 3.0)).norm(), 0, 1e-12);
    // C: held at both clip ends.
    EXPECT_NEAR((m.at(0, 2) - raw(1, 2)).norm(), 0, 1e-12);
    EXPECT_NEAR((m.at(4, 2) - raw(3, 2)).norm(), 0, 1e-12);
    // Flags and gap list.
    std::vector<uint8_t> want(15, 0);
    want[1 * 3 + 1] = want[2 * 3 + 1] = want[0 * 3 + 2] = want[4 * 3 + 2] = 1;
    EXPECT_EQ(m.filled, want);
    ASSERT_EQ(m.gaps.size(), 3u);
    EXPECT_EQ(m.gaps[0].marker, 1); EXPECT_EQ(m.gaps[0].first, 1); EXPECT_EQ(m.gaps[0].last, 2);
    EXPECT_EQ(m.gaps[1].marker, 2); EXPECT_EQ(m.gaps[1].first, 0); EXPECT_EQ(m.gaps[1].last, 0);
    EXPECT_EQ(m.gaps[2].marker, 2); EXPECT_EQ(m.gaps[2].first, 4); EXPECT_EQ(m.gaps[2].last, 4);
}

// Returns the message ("" after a reported failure).
std::string expect_parse_error(const std::string& bytes, const std::string& name) {
    try {
        parse_c3d(bytes, name);
        ADD_FAILURE() << name << ": parsed without error";
    } catch (const ParseError& e) {
        std::string w = e.what();
        EXPECT_NE(w.find(name), std::string::npos) << w;
        EXPECT_NE(w.find("byte"), std::string::npos) << w;
        EXPECT_GE(e.offset, 0) << w;
        return w;
    } catch (const std::exception& e) {
        ADD_FAILURE() << name << ": not a ParseError: " << e.what();
    }
    return "";
}

}  // namespace

// ---- synthetic files ----------------------------------------------------------------------------

TEST(C3dSynthetic, IntegerAndFloatStorageOnEveryProcessor) {
    for (int proc : {84, 85, 86})
        for (bool fl : {false, true}) {
            SCOPED_TRACE("proc " + std::to_string(proc) + (fl ? " float" : " int"));
            Synth s = small(proc, fl);
            expect_small(s, parse_c3d(write_c3d(s), "small.c3d"));
        }
}

TEST(C3dSynthetic, ExactValuesByHand) {
    // Intel, integer, scale 0.5, mm: raw (100, -200, 3000) -> (0.05, 1.5, 0.1) m, Y up.
    Synth s = small(84, false);
    MarkerMotion m = parse_c3d(write_c3d(s), "small.c3d");
    EXPECT_DOUBLE_EQ(m.at(0, 0).x(), 0.05);
    EXPECT_DOUBLE_EQ(m.at(0, 0).y(), 1.5);
    EXPECT_DOUBLE_EQ(m.at(0, 0).z(), 0.1);
    EXPECT_EQ(m.unit, "mm");
    // Float, metres: stored (1.25, -2.5, 0.75) -> (1.25, 0.75, 2.5). The other samples (up to
    // 3000 units) are absurd in metres, so the coordinate limit steps aside for this one.
    LimitsOverride o;
    limits().max_coordinate_m = 1e6;
    s = small(84, true);
    s.units = "m";
    s.samples[0] = {1.25, -2.5, 0.75, 0};
    m = parse_c3d(write_c3d(s), "small.c3d");
    EXPECT_EQ(m.at(0, 0), Vec3(1.25, 0.75, 2.5));
    EXPECT_EQ(m.unit_scale, 1.0);
}

TEST(C3dSynthetic, UnitsCentimetres) {
    Synth s = small(84, true);
    s.units = "cm";
    MarkerMotion m = parse_c3d(write_c3d(s), "cm.c3d");
    expect_small(s, m);
    EXPECT_NEAR(m.at(0, 0).y(), 30.0, 1e-12);  // z = 3000 cm
}

TEST(C3dSynthetic, AnalogDataIsSkipped) {
    for (bool fl : {false, true}) {
        Synth s = small(84, fl);
        s.analog_channels = 3;
        s.analog_per_frame = 4;  // ANALOG:RATE = 480 Hz
        expect_small(s, parse_c3d(write_c3d(s), "analog.c3d"));
    }
}

TEST(C3dSynthetic, GapsLeftAsNanWithoutFill) {
    Synth s = small(84, false);
    C3dOptions o;
    o.fill_gaps = false;
    MarkerMotion m = parse_c3d(write_c3d(s), "nofill.c3d", o);
    EXPECT_TRUE(std::isnan(m.at(1, 1).x()));
    EXPECT_TRUE(std::isnan(m.at(4, 2).y()));
    EXPECT_FALSE(std::isnan(m.at(3, 1).x()));
    EXPECT_EQ(m.gaps.size(), 3u);
    EXPECT_EQ(std::count(m.filled.begin(), m.filled.end(), 1), 0);
}

TEST(C3dSynthetic, NeverSeenMarkerStaysZeroAndIsReported) {
    Synth s = small(84, true);
    for (int f = 0; f < s.frames; ++f) s.samples[size_t(f) * 3 + 2] = {5, 5, 5, -1};
    MarkerMotion m = parse_c3d(write_c3d(s), "unseen.c3d");
    for (int f = 0; f < 5; ++f) {
        EXPECT_EQ(m.at(f, 2), Vec3::Zero());
        EXPECT_EQ(m.filled[size_t(f) * 3 + 2], 1);
    }
    ASSERT_EQ(m.gaps.size(), 2u);
    EXPECT_EQ(m.gaps[1].marker, 2);
    EXPECT_EQ(m.gaps[1].first, 0);
    EXPECT_EQ(m.gaps[1].last, 4);
}

TEST(C3dSynthetic, NonFiniteCoordinatesAreMissing) {
    Synth s = small(84, true);
    s.samples[size_t(3) * 3 + 0] = {std::nan(""), 1, 1, 0};
    s.samples[size_t(2) * 3 + 0][1] = INFINITY;
    MarkerMotion m = parse_c3d(write_c3d(s), "nan.c3d");
    EXPECT_EQ(m.filled[size_t(3) * 3 + 0], 1);
    EXPECT_EQ(m.filled[size_t(2) * 3 + 0], 1);
    EXPECT_TRUE(m.at(3, 0).allFinite());
    Vec3 a = expect_point(s, 101, -190, 2999), b = expect_point(s, 104, -160, 2996);
    EXPECT_NEAR((m.at(2, 0) - (a + (b - a) / 3.0)).norm(), 0, 1e-12);
}

TEST(C3dSynthetic, MoreThan255MarkersUseLabels2) {
    Synth s;
    s.is_float = true;
    s.frames = 2;
    for (int k = 0; k < 300; ++k) s.labels.push_back("M" + std::to_string(k));
    for (int f = 0; f < 2; ++f)
        for (int k = 0; k < 300; ++k) s.samples.push_back({double(k), double(f), 0, 0});
    MarkerMotion m = parse_c3d(write_c3d(s), "many.c3d");
    ASSERT_EQ(m.markers(), 300);
    EXPECT_EQ(m.labels[299], "M299");
    EXPECT_NEAR(m.at(1, 299).x(), 0.299, 1e-12);
    EXPECT_NEAR(m.at(1, 299).z(), -0.001, 1e-12);
}

// ---- markers as a Motion --------------------------------------------------------------------------

TEST(Markers, FkGivesBackTheMarkersOnSyntheticData) {
    for (bool fl : {false, true}) {
        Synth s = small(84, fl);
        expect_fk_equals_markers(parse_c3d(write_c3d(s), "small.c3d"), 1e-9);
    }
}

// ---- real CMU files (../shared/mocap/SOURCES.md section 4) ------------------------------------------

namespace {
struct RealC3d {
    const char* file;
    int markers;
    int frames;
    bool gaps;
};
const RealC3d kReal[] = {{"01_01.c3d", 42, 2751, true},
                         {"85_02.c3d", 41, 810, false},
                         {"85_12.c3d", 41, 4499, false},
                         {"135_02.c3d", 41, 5202, false}};
const char* k41[] = {"LFHD", "RFHD", "LBHD", "RBHD", "C7",   "T10",  "CLAV", "STRN", "RBAC", "LSHO", "LUPA",
                     "LELB", "LFRM", "LWRA", "LWRB", "LFIN", "RSHO", "RUPA", "RELB", "RFRM", "RWRA", "RWRB",
                     "RFIN", "LFWT", "RFWT", "LBWT", "RBWT", "LTHI", "LKNE", "LSHN", "LANK", "LHEE", "LTOE",
                     "LMT5", "RTHI", "RKNE", "RSHN", "RANK", "RHEE", "RTOE", "RMT5"};

double median(std::vector<double> v) {
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
}
}  // namespace

TEST(C3dReal, CountsRateLabelsAndGaps) {
    for (const auto& r : kReal) {
        SCOPED_TRACE(r.file);
        MOGRAPH_REQUIRE_MOCAP(std::string("cmu/c3d/") + r.file);
        MarkerMotion m = load_c3d(test::mocap(std::string("cmu/c3d/") + r.file));
        EXPECT_EQ(m.markers(), r.markers);
        EXPECT_EQ(m.frames(), r.frames);
        EXPECT_EQ(m.fps, 120);
        EXPECT_EQ(m.unit, "mm");
        EXPECT_EQ(m.name, r.file);
        // Labels keep the subject prefix; the base names include the whole 41-marker set.
        std::set<std::string> base;
        for (auto& l : m.labels) base.insert(marker_base_name(l));
        for (const char* n : k41) EXPECT_TRUE(base.count(n)) << n;
        const double filled = double(std::count(m.filled.begin(), m.filled.end(), 1)) / double(m.filled.size());
        if (r.gaps) {
            EXPECT_GT(m.gaps.size(), 0u);
            EXPECT_NEAR(filled, 0.024, 0.001);  // SOURCES.md: 2.4 % invalid samples
            // 2773 samples with a negative residual, counted by a separate stdlib-Python reader
            // while writing this test; they are RBAC at the end and RBAC-1 outside frames 120-127.
            EXPECT_EQ(std::count(m.filled.begin(), m.filled.end(), 1), 2773);
        } else {
            EXPECT_EQ(m.gaps.size(), 0u);
            EXPECT_EQ(filled, 0.0);
        }
        for (auto& p : m.position) ASSERT_TRUE(p.allFinite());
    }
}

TEST(C3dReal, PhysicalSanity) {
    for (const auto& r : kReal) {
        SCOPED_TRACE(r.file);
        MOGRAPH_REQUIRE_MOCAP(std::string("cmu/c3d/") + r.file);
        MarkerMotion m = load_c3d(test::mocap(std::string("cmu/c3d/") + r.file));
        const int lfhd = find_marker(m, "LFHD"), lank = find_marker(m, "LANK"), rank = find_marker(m, "RANK");
        const int lkne = find_marker(m, "LKNE"), rkne = find_marker(m, "RKNE");
        const int lbhd = find_marker(m, "LBHD");
        ASSERT_GE(std::min({lfhd, lank, rank, lkne, rkne, lbhd}), 0);
        // Y up: the head is above the ankles in most frames (85_12 is breakdance, so not all).
        int above = 0;
        for (int f = 0; f < m.frames(); ++f)
            above += m.at(f, lfhd).y() > std::max(m.at(f, lank).y(), m.at(f, rank).y());
        EXPECT_GT(above, 0.7 * m.frames());
        // Floor near y = 0: the lowest marker is within 15 cm of it in most frames.
        std::vector<double> low;
        for (int f = 0; f < m.frames(); ++f) {
            double lo = 1e9;
            for (int k = 0; k < m.markers(); ++k) lo = std::min(lo, m.at(f, k).y());
            low.push_back(lo);
        }
        EXPECT_NEAR(median(low), 0.05, 0.1);
        // Skin-mounted markers slide over the bones, so distances between markers on one bone
        // vary. Head markers (on a cap) and the two wrist-bar markers are nearly rigid: their
        // 5th-95th percentile spread stays within 5 % of the median in every file (measured
        // 1-5 %). The shank (knee-ankle) stays within 5 % in 01_01 and 135_02 (measured 3-5 %);
        // in the acrobatic 85_02 (jump twist) and 85_12 (breakdance) the knee marker slides over
        // a deeply bent knee (measured 5-15 %), so 20 % there. A units or axis mix-up, or
        // markers read from the wrong words, breaks these by far.
        const bool acrobatic = std::string(r.file).rfind("85_", 0) == 0;
        const int lwra = find_marker(m, "LWRA"), lwrb = find_marker(m, "LWRB"), rfhd = find_marker(m, "RFHD");
        ASSERT_GE(std::min({lwra, lwrb, rfhd}), 0);
        struct Pair { int a, b; double tol, len; };
        for (Pair p : {Pair{lfhd, lbhd, 0.05, 0.15}, Pair{lfhd, rfhd, 0.05, 0.15}, Pair{lwra, lwrb, 0.05, 0.15},
                       Pair{lkne, lank, acrobatic ? 0.2 : 0.05, 0.43}, Pair{rkne, rank, acrobatic ? 0.2 : 0.05, 0.43}}) {
            std::vector<double> d;
            for (int f = 0; f < m.frames(); ++f)
                if (!m.filled[size_t(f) * m.markers() + p.a] && !m.filled[size_t(f) * m.markers() + p.b])
                    d.push_back((m.at(f, p.a) - m.at(f, p.b)).norm());
            ASSERT_GT(d.size(), size_t(m.frames()) / 2);
            std::sort(d.begin(), d.end());
            double med = d[d.size() / 2], p5 = d[d.size() / 20], p95 = d[d.size() * 19 / 20];
            EXPECT_LT((p95 - p5) / med, p.tol) << m.labels[p.a] << "-" << m.labels[p.b] << " median " << med;
            EXPECT_NEAR(med, p.len, 0.05) << m.labels[p.a] << "-" << m.labels[p.b];  // plausible size (m)
        }
    }
}

TEST(C3dReal, StandingHeight) {
    // 01_01 (forward jumps), 85_02 (jump twist; median over frames), 135_02 (martial arts)
    // are standing trials; 85_12 is breakdance (on the floor much of the time).
    for (const char* f : {"01_01.c3d", "85_02.c3d", "135_02.c3d"}) {
        SCOPED_TRACE(f);
        MOGRAPH_REQUIRE_MOCAP(std::string("cmu/c3d/") + f);
        MarkerMotion m = load_c3d(test::mocap(std::string("cmu/c3d/") + f));
        double h = standing_height(m);
        EXPECT_GT(h, 1.4);
        EXPECT_LT(h, 2.0);
    }
}

TEST(C3dReal, MarkersToMotionFk) {
    for (const auto& r : kReal) {
        SCOPED_TRACE(r.file);
        MOGRAPH_REQUIRE_MOCAP(std::string("cmu/c3d/") + r.file);
        MarkerMotion m = load_c3d(test::mocap(std::string("cmu/c3d/") + r.file));
        expect_fk_equals_markers(m, 1e-9);
        // The root is the pelvis centroid: about 0.8-1.1 m up when standing.
        Motion mo = markers_to_motion(m);
        std::vector<double> y;
        for (auto& p : mo.root_position) y.push_back(p.y());
        if (std::string(r.file) != "85_12.c3d") EXPECT_NEAR(median(y), 0.95, 0.2);
        // Facing from the pelvis agrees with the anatomy: in the root frame (+Z forward) the
        // front head marker is ahead of the back one (measured 95-100 % of frames).
        const int J = mo.joints();
        const int lf = find_marker(m, "LFHD") + 1, lb = find_marker(m, "LBHD") + 1;
        int ahead = 0;
        for (int f = 0; f < mo.frames(); ++f) ahead += mo.translation[size_t(f) * J + lf].z() > mo.translation[size_t(f) * J + lb].z();
        EXPECT_GT(ahead, 0.9 * mo.frames());
        // 01_01 is "forward jumps": whenever the root moves (> 0.3 m over half a second) it moves
        // the way it faces (measured: all 920 such frames).
        if (std::string(r.file) == "01_01.c3d") {
            int moving = 0, forward = 0;
            for (int f = 30; f + 30 < mo.frames(); ++f) {
                Vec3 v = mo.root_position[f + 30] - mo.root_position[f - 30];
                v.y() = 0;
                if (v.norm() < 0.3) continue;
                ++moving;
                forward += (mo.rot(f, 0) * Vec3::UnitZ()).dot(v) > 0;
            }
            EXPECT_GT(moving, 300);
            EXPECT_GT(forward, 0.95 * moving);
        }
    }
}

// ---- malformed input ------------------------------------------------------------------------------------

TEST(C3dMalformed, CorpusFilesGiveParseErrors) {
    namespace fs = std::filesystem;
    const fs::path dir = test::test_data("malformed/c3d");
    int n = 0;
    for (auto& e : fs::directory_iterator(dir)) {
        if (e.path().extension() != ".c3d") continue;
        ++n;
        SCOPED_TRACE(e.path().filename().string());
        expect_parse_error(test::read_file(e.path().string()), e.path().filename().string());
        // load_c3d names the path as given.
        try {
            load_c3d(e.path().string());
            ADD_FAILURE() << "loaded";
        } catch (const ParseError& err) {
            EXPECT_NE(std::string(err.what()).find(e.path().string()), std::string::npos);
        }
    }
    EXPECT_GE(n, 8);
}

// The classes of issue 11, with their messages: rates outside 1..10000 Hz, absurd coordinates.
TEST(C3dMalformed, RatesAndCoordinatesOutOfRange) {
    const std::pair<const char*, const char*> cases[] = {
        {"rate_tiny.c3d", "POINT:RATE 2.600000057e-17 Hz is outside 1..10000 Hz"},
        {"rate_huge.c3d", "POINT:RATE 1000000 Hz is outside 1..10000 Hz"},
        {"absurd_coordinates.c3d", "frame 2: marker 'LANK' is 1.000000015e+27 m from the origin (POINT:UNITS mm)"},
    };
    for (const auto& [name, phrase] : cases) {
        SCOPED_TRACE(name);
        const std::string what = expect_parse_error(test::read_file(test::test_data(std::string("malformed/c3d/") + name)), name);
        EXPECT_NE(what.find(phrase), std::string::npos) << what;
    }
}

TEST(C3dMalformed, EveryTruncationOfASyntheticFile) {
    for (bool fl : {false, true}) {
        Synth s = small(84, fl);
        s.analog_channels = 1;
        s.analog_per_frame = 2;
        const std::string b = write_c3d(s);
        ASSERT_NO_THROW(parse_c3d(b, "whole.c3d"));
        for (size_t n = 0; n < b.size(); ++n) expect_parse_error(b.substr(0, n), "cut" + std::to_string(n) + ".c3d");
    }
}

TEST(C3dMalformed, RandomCorruptionNeverCrashes) {
    // Overwrite a few random bytes of a good file: either it still parses or it is a ParseError.
    for (auto [proc, fl] : {std::pair{84, true}, std::pair{86, false}, std::pair{85, true}}) {
        SCOPED_TRACE(proc);
        Synth s = small(proc, fl);
        s.analog_channels = 2;
        s.analog_per_frame = 1;
        const std::string good = write_c3d(s);
        Rng rng(7);
        int errors = 0;
        for (int trial = 0; trial < 2000; ++trial) {
            std::string b = good;
            const int edits = 1 + int(rng.below(4));
            for (int k = 0; k < edits; ++k) {
                // Mostly the header and parameter blocks, where the structure lives.
                size_t at = rng.below(4) ? rng.below(1024 + 64) : rng.below(b.size());
                b[at] = char(rng.below(256));
            }
            try {
                MarkerMotion m = parse_c3d(b, "fuzz.c3d");
                EXPECT_EQ(m.position.size(), size_t(m.frames()) * size_t(m.markers()));
            } catch (const ParseError& e) {
                ++errors;
                EXPECT_NE(std::string(e.what()).find("byte"), std::string::npos);
            } catch (const std::exception& e) {
                ADD_FAILURE() << "not a ParseError: " << e.what();
            }
        }
        EXPECT_GT(errors, 100);  // the corruption does reach the structure
    }
}

TEST(C3dMalformed, SpecificDefects) {
    Synth s = small(84, false);
    const std::string good = write_c3d(s);
    auto with = [&](size_t at, std::initializer_list<int> bytes) {
        std::string b = good;
        for (int v : bytes) b[at++] = char(uint8_t(v));
        return b;
    };
    // Unknown processor type (parameter header byte 3 at 512 + 3).
    try {
        parse_c3d(with(515, {99}), "proc.c3d");
        FAIL();
    } catch (const ParseError& e) {
        EXPECT_EQ(e.offset, 515);
        EXPECT_NE(std::string(e.what()).find("processor"), std::string::npos);
    }
    // Not a C3D at all.
    expect_parse_error(std::string(600, 'x'), "text.c3d");
    // Parameter pointer past the file.
    expect_parse_error(with(0, {200}), "pointer.c3d");
    // Header point count much larger, and POINT:USED too: the data runs past the file.
    std::string b = good;
    const size_t used = b.find("USED");  // POINT:USED data: after name, next(2), type, dims(0)
    ASSERT_NE(used, std::string::npos);
    b[used + 4 + 4] = char(0x10);
    b[used + 4 + 5] = char(0x27);  // 10000
    expect_parse_error(b, "points.c3d");
}
