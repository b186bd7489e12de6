#include "mograph/bvh.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <initializer_list>
#include <vector>

#include "mograph/detmath.hpp"
#include "mograph/error.hpp"
#include "mograph/file_io.hpp"
#include "mograph/kinematics.hpp"
#include "mograph/limits.hpp"
#include "text_scan.hpp"

namespace mograph {
namespace {

constexpr double kDegToRad = det::kPi / 180.0;
constexpr double kRadToDeg = 180.0 / det::kPi;
constexpr double kMaxLength = 1e9;     // |OFFSET| and |position channel| in file units
constexpr double kMaxAngle = 1e6;      // degrees; keeps det::sin's range reduction exact
constexpr size_t kMaxLineTokens = 256; // hierarchy lines (a motion line is bounded by its channels)

using scan::iequal;
using scan::is_digit;
using scan::is_space;
using scan::shown;
using scan::trim;
using Lines = scan::Lines;

std::string brief(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", v);
    return buf;
}

bool parse_channel(std::string_view t, Channel& c) {
    static const char* names[] = {"Xposition", "Yposition", "Zposition", "Xrotation", "Yrotation", "Zrotation"};
    for (int i = 0; i < 6; ++i)
        if (iequal(t, names[i])) { c = Channel(i); return true; }
    return false;
}
const char* channel_name(Channel c) {
    static const char* names[] = {"Xposition", "Yposition", "Zposition", "Xrotation", "Yrotation", "Zrotation"};
    return names[int(c)];
}
bool is_rotation(Channel c) { return int(c) >= 3; }
int axis_of(Channel c) { return int(c) % 3; }

// A channel list is usable when it has 3 or 6 distinct channels: three rotations, three
// positions, or both.
bool valid_channels(const std::vector<Channel>& ch) {
    if (ch.size() != 3 && ch.size() != 6) return false;
    int seen = 0, rot = 0;
    for (Channel c : ch) {
        if (seen & (1 << int(c))) return false;
        seen |= 1 << int(c);
        rot += is_rotation(c);
    }
    return rot == 0 || rot == 3;
}

// ---- the parser --------------------------------------------------------------------------------

class Parser {
   public:
    Parser(std::string_view text, const std::string& name) : name_(name), lines_(text, name_) {}

    Motion parse(const BvhOptions& opt);

   private:
    [[noreturn]] void fail(long line, const std::string& why) const {
        throw ParseError(name_, line > 0 ? line : 1, why);
    }

    // Hierarchy tokens, line by line (a name is the rest of its line, so lines matter).
    bool next_token(std::string_view& tok) {
        while (ti_ >= toks_.size()) {
            std::string_view line;
            if (!lines_.next(line)) return false;
            toks_.clear();
            ti_ = 0;
            if (!scan::split(line, toks_, kMaxLineTokens)) fail(line_no(), "line has more than 256 words");
        }
        tok = toks_[ti_++];
        return true;
    }
    std::vector<std::string_view> rest_of_line() {
        std::vector<std::string_view> r(toks_.begin() + long(ti_), toks_.end());
        ti_ = toks_.size();
        return r;
    }
    bool next_on_line(std::string_view& tok) {
        if (ti_ >= toks_.size()) return false;
        tok = toks_[ti_++];
        return true;
    }
    long line_no() const { return lines_.number(); }
    // A number of the grammar in text_scan.hpp, at most `limit` in size.
    double number(std::string_view t, double limit, const char* what) const {
        double v = 0;
        const scan::Number r = scan::parse_number(t, v);
        if (r != scan::Number::Ok)
            fail(line_no(), std::string(what) + (r == scan::Number::NonFinite ? ": expected a finite number, got "
                                                                               : ": expected a number, got ") + shown(t));
        if (std::fabs(v) > limit) fail(line_no(), std::string(what) + " " + shown(t) + " is out of range");
        return v;
    }

    struct Open {
        int joint;
        bool has_offset = false, has_channels = false, has_children = false, has_end_site = false;
    };
    void parse_hierarchy();
    void joint_entry(std::string_view t);
    void read_offset(const std::string& joint);
    void read_channels(const std::string& joint);
    std::vector<Channel> channel_list(const std::vector<std::string_view>& rest);
    void open_joint(int parent, bool end_site);
    void check_header(const Open& o, const char* before);
    void expect_motion();
    void parse_motion_header();
    std::string_view header_line(std::initializer_list<std::string_view> words, const char* missing,
                                 const char* expected);
    void read_frame_count(std::string_view v);
    void read_frame_time(std::string_view v);
    void reserve_frames();
    void parse_frames();
    size_t read_values(std::string_view l, int f);
    void store_frame();
    bool channels_hold_offset(int j) const;
    void combine_positions(BvhPositions rule);
    void check_coordinates(const Motion& m) const;

    std::string name_;
    Lines lines_;  // reports errors under name_
    std::vector<std::string_view> toks_;
    size_t ti_ = 0;

    Skeleton sk_;
    std::vector<Open> stack_;
    std::vector<int> first_channel_;  // per joint: index of its first value on a motion line
    int channels_ = 0;                // values per motion line
    long frames_line_ = 0;
    int frames_ = 0;
    double frame_time_ = 0;
    std::vector<double> row_;         // the values of the motion line being read
    bool any_translation_ = false;
    // Raw values in file units; scaled once the unit is known. root_ and trans_ hold the position
    // channels as read (zero where a joint has none) until combine_positions() applies the rule.
    std::vector<Vec3> root_;
    std::vector<Quat> rot_;
    std::vector<Vec3> trans_;
    std::vector<long> frame_line_;    // the line of each frame (errors found after reading)
};

const std::string& joint_name(const Skeleton& sk, int j) { return sk.joints[size_t(j)].name; }

void Parser::open_joint(int parent, bool end_site) {
    if (sk_.size() >= limits().max_joints)
        fail(line_no(), "more than " + std::to_string(limits().max_joints) + " joints (the limit, limits().max_joints)");
    Joint j;
    j.parent = parent;
    j.end_site = end_site;
    std::vector<std::string_view> rest = rest_of_line();
    bool brace = !rest.empty() && rest.back() == "{";
    if (brace) rest.pop_back();
    if (end_site) {
        if (rest.size() != 1 || !iequal(rest[0], "Site"))
            fail(line_no(), "expected 'End Site', got 'End' followed by " + shown(rest.empty() ? "" : rest[0]));
        j.name = joint_name(sk_, parent) + "_end";
    } else {
        for (size_t i = 0; i < rest.size(); ++i) {
            if (i) j.name += ' ';
            j.name += std::string(rest[i]);
        }
        if (j.name.empty()) fail(line_no(), std::string(parent < 0 ? "ROOT" : "JOINT") + " needs a name");
    }
    if (!brace) {
        std::string_view t;
        if (!next_token(t)) fail(line_no(), "file ends where '{' of joint '" + j.name + "' was expected");
        if (t != "{") fail(line_no(), "expected '{' after joint '" + j.name + "', got " + shown(t));
    }
    sk_.joints.push_back(std::move(j));
    Open o;
    o.joint = sk_.size() - 1;
    stack_.push_back(o);
}

// A joint's OFFSET (and, unless it is an End Site, its CHANNELS) come before its children and '}'.
void Parser::check_header(const Open& o, const char* before) {
    const Joint& j = sk_.joints[size_t(o.joint)];
    if (!o.has_offset) fail(line_no(), "joint '" + j.name + "' has no OFFSET before " + before);
    if (!j.end_site && !o.has_channels) fail(line_no(), "joint '" + j.name + "' has no CHANNELS before " + before);
}

void Parser::read_offset(const std::string& jn) {
    if (stack_.back().has_offset) fail(line_no(), "second OFFSET in joint '" + jn + "'");
    if (stack_.back().has_children) fail(line_no(), "OFFSET of joint '" + jn + "' comes after its children");
    Vec3 v;
    for (int k = 0; k < 3; ++k) {
        std::string_view x;
        if (!next_on_line(x)) fail(line_no(), "OFFSET of joint '" + jn + "' needs 3 numbers, got " + std::to_string(k));
        v[k] = number(x, kMaxLength, "OFFSET");
    }
    sk_.joints[size_t(stack_.back().joint)].offset = v;
    stack_.back().has_offset = true;
}

// "CHANNELS n name..." after the keyword: the names, checked against the count.
std::vector<Channel> Parser::channel_list(const std::vector<std::string_view>& rest) {
    if (rest.empty()) fail(line_no(), "CHANNELS needs a count and channel names");
    double n = 0;
    if (scan::parse_number(rest[0], n) != scan::Number::Ok || n != std::floor(n))
        fail(line_no(), "CHANNELS count must be a whole number, got " + shown(rest[0]));
    if (n != 3 && n != 6) fail(line_no(), "CHANNELS count must be 3 or 6, got " + shown(rest[0]));
    if (rest.size() - 1 != size_t(n))
        fail(line_no(), "CHANNELS says " + std::to_string(int(n)) + " but lists " + std::to_string(rest.size() - 1) +
                            " channel names");
    std::vector<Channel> ch;
    for (size_t i = 1; i < rest.size(); ++i) {
        Channel c;
        if (!parse_channel(rest[i], c))
            fail(line_no(), "unknown channel name " + shown(rest[i]) +
                                " (expected Xposition, Yposition, Zposition, Xrotation, Yrotation or Zrotation)");
        for (Channel d : ch)
            if (d == c) fail(line_no(), std::string("channel ") + channel_name(c) + " is listed twice");
        ch.push_back(c);
    }
    if (!valid_channels(ch)) fail(line_no(), "3 channels must be three rotations or three positions");
    return ch;
}

void Parser::read_channels(const std::string& jn) {
    const int ji = stack_.back().joint;
    if (sk_.joints[size_t(ji)].end_site) fail(line_no(), "an End Site has no CHANNELS");
    if (stack_.back().has_channels) fail(line_no(), "second CHANNELS in joint '" + jn + "'");
    if (stack_.back().has_children) fail(line_no(), "CHANNELS of joint '" + jn + "' come after its children");
    std::vector<Channel> ch = channel_list(rest_of_line());
    first_channel_.resize(size_t(sk_.size()), -1);
    first_channel_[size_t(ji)] = channels_;
    channels_ += int(ch.size());
    sk_.joints[size_t(ji)].channels = std::move(ch);
    stack_.back().has_channels = true;
}

// One keyword inside the innermost open joint.
void Parser::joint_entry(std::string_view t) {
    const int ji = stack_.back().joint;
    const std::string jn = joint_name(sk_, ji);
    const bool end = sk_.joints[size_t(ji)].end_site;
    if (iequal(t, "OFFSET")) {
        read_offset(jn);
    } else if (iequal(t, "CHANNELS")) {
        read_channels(jn);
    } else if (iequal(t, "JOINT")) {
        if (end) fail(line_no(), "JOINT inside an End Site");
        if (stack_.back().has_end_site)
            fail(line_no(), "JOINT after the End Site of joint '" + jn + "' (a joint with an End Site has no other children)");
        check_header(stack_.back(), "its children");
        stack_.back().has_children = true;
        open_joint(ji, false);
    } else if (iequal(t, "End")) {
        if (end) fail(line_no(), "End Site inside an End Site");
        if (stack_.back().has_end_site) fail(line_no(), "second End Site in joint '" + jn + "'");
        check_header(stack_.back(), "its End Site");
        stack_.back().has_children = stack_.back().has_end_site = true;
        open_joint(ji, true);
    } else if (t == "}") {
        check_header(stack_.back(), "'}'");
        stack_.pop_back();
    } else if (iequal(t, "ROOT")) {
        fail(line_no(), "ROOT inside joint '" + jn + "': a file has one ROOT (missing '}'?)");
    } else if (iequal(t, "MOTION")) {
        fail(line_no(), "MOTION inside joint '" + jn + "': missing '}'");
    } else {
        fail(line_no(), "unexpected " + shown(t) + " in joint '" + jn + "' (expected OFFSET, CHANNELS, JOINT, End Site or '}')");
    }
}

void Parser::parse_hierarchy() {
    std::string_view t;
    if (!next_token(t)) fail(line_no(), "empty file: expected HIERARCHY");
    if (!iequal(t, "HIERARCHY")) fail(line_no(), "expected HIERARCHY at the start, got " + shown(t));
    if (!next_token(t)) fail(line_no(), "file ends after HIERARCHY: expected ROOT");
    if (!iequal(t, "ROOT")) fail(line_no(), "expected ROOT after HIERARCHY, got " + shown(t));
    open_joint(-1, false);
    while (!stack_.empty()) {
        if (!next_token(t))
            fail(line_no(), "file ends inside joint '" + joint_name(sk_, stack_.back().joint) + "': missing '}'");
        joint_entry(t);
    }
    first_channel_.resize(size_t(sk_.size()), -1);
    expect_motion();
}

void Parser::expect_motion() {
    std::string_view t;
    if (!next_token(t)) fail(line_no(), "file ends after the hierarchy: MOTION section missing");
    if (iequal(t, "ROOT"))
        fail(line_no(), "a second ROOT: this loader supports one root per file (found after '" + joint_name(sk_, 0) + "')");
    if (!iequal(t, "MOTION")) fail(line_no(), "expected MOTION after the hierarchy, got " + shown(t));
    std::string_view extra;
    if (next_on_line(extra)) fail(line_no(), "unexpected " + shown(extra) + " after MOTION");
}

// "Frames:" and "Frame Time:" with any case and spacing; `value` gets the text after the colon.
bool header_field(std::string_view line, std::initializer_list<std::string_view> words, std::string_view& value) {
    std::string_view s = trim(line);
    for (std::string_view w : words) {
        s = trim(s);
        if (s.size() < w.size() || !iequal(s.substr(0, w.size()), w)) return false;
        s.remove_prefix(w.size());
    }
    s = trim(s);
    if (s.empty() || s[0] != ':') return false;
    value = trim(s.substr(1));
    return true;
}

// The next non-blank line, which must be the header field `words`; returns its value.
std::string_view Parser::header_line(std::initializer_list<std::string_view> words, const char* missing,
                                     const char* expected) {
    std::string_view l, v;
    do {
        if (!lines_.next(l)) fail(line_no(), missing);
    } while (trim(l).empty());
    if (!header_field(l, words, v)) fail(line_no(), std::string(expected) + ", got " + shown(trim(l)));
    return v;
}

void Parser::read_frame_count(std::string_view v) {
    frames_line_ = line_no();
    long long n = 0;
    if (v.empty() || !is_digit(v[0]) || !scan::parse_integer(v, n, 12))
        fail(line_no(), "Frames: expected a whole number, got " + shown(v));
    if (n <= 0) fail(line_no(), "Frames: 0 - the motion has no frames");
    if (n > limits().max_frames)
        fail(line_no(), "Frames: " + std::string(v) + " is more than the limit of " + std::to_string(limits().max_frames) +
                            " frames (limits().max_frames)");
    if (n * (long long)sk_.size() > limits().max_poses)
        fail(line_no(), "Frames: " + std::string(v) + " x " + std::to_string(sk_.size()) +
                            " joints is more than the limit of " + std::to_string(limits().max_poses) +
                            " joint poses (limits().max_poses)");
    frames_ = int(n);
}

void Parser::read_frame_time(std::string_view v) {
    double ft = 0;
    if (scan::parse_number(v, ft) != scan::Number::Ok)
        fail(line_no(), "Frame Time: expected a number of seconds, got " + shown(v));
    if (!(ft > 0)) fail(line_no(), "Frame Time must be positive, got " + shown(v));
    if (!std::isfinite(1.0 / ft)) fail(line_no(), "Frame Time " + shown(v) + " is too small");
    const double fps = 1.0 / ft;
    if (!(fps >= limits().min_fps && fps <= limits().max_fps))
        fail(line_no(), "Frame Time " + shown(v) + " s is a rate of " + brief(fps) + " frames per second, outside " +
                            brief(limits().min_fps) + ".." + brief(limits().max_fps) +
                            " Hz (limits().min_fps, max_fps)");
    frame_time_ = ft;
}

void Parser::parse_motion_header() {
    read_frame_count(header_line({"Frames"}, "file ends after MOTION: expected 'Frames:'", "expected 'Frames: N' after MOTION"));
    read_frame_time(header_line({"Frame", "Time"}, "file ends after Frames: expected 'Frame Time:'",
                                "expected 'Frame Time: seconds' after Frames"));
}

// Room for every frame at once, so no frame reallocates. A hostile 'Frames:' cannot make this
// large: a motion line holds at least two bytes per value, so the text bounds the frames.
void Parser::reserve_frames() {
    const size_t J = size_t(sk_.size());
    const size_t fit = lines_.bytes_left() / (2 * size_t(channels_)) + 1;
    const size_t frames = std::min(size_t(frames_), fit);
    root_.reserve(frames);
    rot_.reserve(frames * J);
    frame_line_.reserve(frames);
    if (any_translation_) trans_.reserve(frames * J);
    row_.resize(size_t(channels_));
}

// The values of motion line `l` (frame f + 1, 0-based f) into row_; returns how many there were.
size_t Parser::read_values(std::string_view l, int f) {
    size_t i = 0, count = 0;
    const size_t n = l.size();
    while (true) {
        while (i < n && is_space(l[i])) ++i;
        if (i >= n) return count;
        const size_t b = i;
        while (i < n && !is_space(l[i])) ++i;
        if (count >= row_.size())
            fail(line_no(), "motion line has more than " + std::to_string(channels_) + " values (the hierarchy has " +
                                std::to_string(channels_) + " channels)");
        const std::string_view t = l.substr(b, i - b);
        const scan::Number r = scan::parse_number(t, row_[count]);
        if (r != scan::Number::Ok)
            fail(line_no(), "frame " + std::to_string(f + 1) + ", value " + std::to_string(count + 1) +
                                (r == scan::Number::NonFinite ? ": expected a finite number, got " : ": expected a number, got ") +
                                shown(t));
        ++count;
    }
}

// row_ as one frame: the root's position channels, every joint's rotation (and translation).
void Parser::store_frame() {
    const int J = sk_.size();
    Vec3 root = Vec3::Zero();
    for (int j = 0; j < J; ++j) {
        const Joint& jt = sk_.joints[size_t(j)];
        Vec3 pos = Vec3::Zero();
        int axes[3] = {0, 0, 0}, nrot = 0;
        double angles[3] = {0, 0, 0};
        for (size_t c = 0; c < jt.channels.size(); ++c) {
            double v = row_[size_t(first_channel_[size_t(j)]) + c];
            Channel ch = jt.channels[c];
            if (is_rotation(ch)) {
                if (std::fabs(v) > kMaxAngle) fail(line_no(), "rotation of " + brief(v) + " degrees is out of range");
                axes[nrot] = axis_of(ch);
                angles[nrot++] = v * kDegToRad;
            } else {
                if (std::fabs(v) > kMaxLength) fail(line_no(), "position " + brief(v) + " is out of range");
                pos[axis_of(ch)] = v;
            }
        }
        rot_.push_back(nrot == 3 ? euler_rotation(axes, angles) : Quat::Identity());
        if (j == 0) root += pos;
        if (any_translation_) trans_.push_back(j == 0 ? Vec3::Zero() : pos);
    }
    root_.push_back(root);
}

void Parser::parse_frames() {
    for (int j = 1; j < sk_.size(); ++j)
        for (Channel c : sk_.joints[size_t(j)].channels) any_translation_ |= !is_rotation(c);
    reserve_frames();
    std::string_view l;
    int f = 0;
    while (lines_.next(l)) {
        const size_t count = read_values(l, f);
        if (count == 0) continue;  // blank line
        if (f == frames_) fail(line_no(), "more motion lines than 'Frames: " + std::to_string(frames_) + "' says");
        if (count != row_.size())
            fail(line_no(), "motion line has " + std::to_string(count) + " values; the hierarchy has " +
                                std::to_string(channels_) + " channels");
        store_frame();
        frame_line_.push_back(line_no());
        ++f;
    }
    if (f < frames_)
        fail(line_no(), "file ends after " + std::to_string(f) + " of the " + std::to_string(frames_) +
                            " frames that 'Frames:' announces");
}

// Auto rule for joint j (bvh.hpp): its position channels sit nearer its OFFSET than the origin,
// i.e. their median component along the OFFSET is more than half the OFFSET's length.
bool Parser::channels_hold_offset(int j) const {
    const Vec3 o = sk_.joints[size_t(j)].offset;
    const double oo = o.squaredNorm();
    if (!(oo > 0)) return false;  // OFFSET 0: adding and replacing agree
    const size_t F = root_.size(), J = size_t(sk_.size());
    std::vector<double> along(F);
    for (size_t f = 0; f < F; ++f) along[f] = (j == 0 ? root_[f] : trans_[f * J + size_t(j)]).dot(o) / oo;
    std::nth_element(along.begin(), along.begin() + long(F / 2), along.end());
    return along[F / 2] > 0.5;
}

// Applies the position rule: the root's world position becomes OFFSET + channels (add) or the
// channels (replace); a child's translation stays the channels (add) or becomes channels - OFFSET
// (replace), so Motion::local_offset = OFFSET + translation holds for both. A translation table
// that ends up all zero (channels repeating the offsets) is dropped.
void Parser::combine_positions(BvhPositions rule) {
    const size_t F = root_.size(), J = size_t(sk_.size());
    for (size_t j = 0; j < J; ++j) {
        const Joint& jt = sk_.joints[j];
        const bool has_pos = std::any_of(jt.channels.begin(), jt.channels.end(), [](Channel c) { return !is_rotation(c); });
        const bool replace =
            has_pos && (rule == BvhPositions::Replace || (rule == BvhPositions::Auto && channels_hold_offset(int(j))));
        if (j == 0) {
            if (!replace)
                for (Vec3& p : root_) p += jt.offset;
        } else if (replace) {
            for (size_t f = 0; f < F; ++f) trans_[f * J + j] -= jt.offset;
        }
    }
    if (std::all_of(trans_.begin(), trans_.end(), [](const Vec3& t) { return t.isZero(0); })) trans_.clear();
}

// No joint farther than limits().max_coordinate_m from the origin (metres, after the unit).
void Parser::check_coordinates(const Motion& m) const {
    const auto [f, j] = first_far_joint(m, limits().max_coordinate_m);
    if (f < 0) return;
    const Vec3 p = forward_kinematics(m, f)[size_t(j)];
    fail(frame_line_[size_t(f)], "frame " + std::to_string(f + 1) + ": joint '" + m.skeleton.joints[size_t(j)].name +
                                     "' is " + brief(p.norm()) + " m from the origin (unit " + m.unit +
                                     "), more than the " + brief(limits().max_coordinate_m) +
                                     " m of limits().max_coordinate_m");
}

// The rest pose's largest extent (the offsets alone), or frame 0's when the rest pose is flat
// (all offsets zero, e.g. translation-driven joints) or some joint below the root keeps a
// translation (its OFFSET may then be 0 or only part of the bone, as write_bvh writes them).
double rest_height(const Motion& m) {
    const int J = m.joints();
    std::vector<Vec3> rest(static_cast<size_t>(J), Vec3::Zero());
    for (int j = 1; j < J; ++j) {
        const Joint& jt = m.skeleton.joints[size_t(j)];
        rest[size_t(j)] = rest[size_t(jt.parent)] + jt.offset;
    }
    auto extent = [](const std::vector<Vec3>& p) {
        Vec3 lo = p[0], hi = p[0];
        for (const Vec3& q : p) { lo = lo.cwiseMin(q); hi = hi.cwiseMax(q); }
        return (hi - lo).maxCoeff();
    };
    double h = m.translation.empty() ? extent(rest) : 0.0;
    if (!(h > 0)) h = extent(forward_kinematics(m, 0));
    return h;
}

// Metres per file unit (given, or detected) applied to offsets and positions; m.unit names it.
void apply_unit(Motion& m, double scale) {
    if (scale > 0) {
        std::string guess;
        double s = detect_unit_scale(1.7 / scale, guess);
        char buf[48];
        std::snprintf(buf, sizeof buf, "%.6g m", scale);
        m.unit = std::fabs(s - scale) <= 1e-9 * scale ? guess : std::string(buf);
    } else {
        scale = detect_unit_scale(rest_height(m), m.unit);
    }
    m.unit_scale = scale;
    for (Joint& j : m.skeleton.joints) j.offset *= scale;
    for (Vec3& p : m.root_position) p *= scale;
    for (Vec3& p : m.translation) p *= scale;
}

Motion Parser::parse(const BvhOptions& opt) {
    if (!(opt.unit_scale >= 0) || !std::isfinite(opt.unit_scale))
        throw InputError("BVH unit scale must be a positive number of metres per unit (or 0 to detect)");
    parse_hierarchy();
    parse_motion_header();
    parse_frames();
    combine_positions(opt.positions);

    const int J = sk_.size();
    Motion m;
    m.name = base_name(name_);
    m.format = "bvh";
    m.fps = 1.0 / frame_time_;
    m.skeleton = std::move(sk_);
    m.root_position = std::move(root_);
    m.rotation = std::move(rot_);
    m.translation = std::move(trans_);  // empty unless a non-root joint has position channels
    apply_unit(m, opt.unit_scale);
    if (opt.drop_tpose) {
        if (m.frames() < 2) fail(frames_line_, "cannot drop the T-pose frame of a motion with one frame");
        m.root_position.erase(m.root_position.begin());
        m.rotation.erase(m.rotation.begin(), m.rotation.begin() + J);
        if (!m.translation.empty()) m.translation.erase(m.translation.begin(), m.translation.begin() + J);
        frame_line_.erase(frame_line_.begin());
    }
    check_coordinates(m);
    m.skeleton.ground_joint = detect_ground_joint(m);
    return m;
}

}  // namespace

double detect_unit_scale(double height, std::string& unit) {
    struct Unit { const char* name; double metres; };
    static const Unit units[] = {{"m", 1.0}, {"cm", 0.01}, {"mm", 0.001}, {"inch", 0.0254},
                                 {"inch/0.45", 0.0254 / 0.45}};
    if (!(height > 0) || !std::isfinite(height)) {
        unit = "m";
        return 1.0;
    }
    for (const Unit& u : units)
        if (height * u.metres >= 1.0 && height * u.metres <= 2.5) {
            unit = u.name;
            return u.metres;
        }
    const Unit* best = &units[0];
    double best_d = 1e300;
    for (const Unit& u : units) {
        double d = std::fabs(det::log(height * u.metres / 1.7));
        if (d < best_d) { best_d = d; best = &u; }
    }
    unit = best->name;
    return best->metres;
}

void euler_angles(const Quat& q, const int axes[3], double a[3]) {
    const Eigen::Matrix3d R = q.normalized().toRotationMatrix();
    const int i = axes[0], j = axes[1], k = axes[2];
    // s = +1 for the cyclic orders (XYZ, YZX, ZXY), -1 for the others. With it, for
    // R = R_i(a) R_j(b) R_k(c): R(i,k) = s sin b, R(j,k) = -s sin a cos b, R(k,k) = cos a cos b,
    // R(i,j) = -s cos b sin c, R(i,i) = cos b cos c.
    const double s = ((j - i + 3) % 3 == 1) ? 1.0 : -1.0;
    const double cb = std::sqrt(R(i, i) * R(i, i) + R(i, j) * R(i, j));
    a[1] = det::atan2(s * R(i, k), cb);
    if (cb > 1e-9) {
        a[0] = det::atan2(-s * R(j, k), R(k, k));
        a[2] = det::atan2(-s * R(i, j), R(i, i));
    } else {  // gimbal lock: only a + c (or a - c) is defined; put it all in a
        a[0] = det::atan2(s * R(k, j), R(j, j));
        a[2] = 0;
    }
}

const char* bvh_positions_name(BvhPositions p) {
    switch (p) {
        case BvhPositions::Add: return "add";
        case BvhPositions::Replace: return "replace";
        default: return "auto";
    }
}

BvhPositions parse_bvh_positions(const std::string& s) {
    for (BvhPositions p : {BvhPositions::Auto, BvhPositions::Add, BvhPositions::Replace})
        if (s == bvh_positions_name(p)) return p;
    throw InputError("BVH positions must be add, replace or auto, got '" + s + "'");
}

Motion parse_bvh(std::string_view text, const std::string& name, const BvhOptions& opt) {
    return Parser(text, name).parse(opt);
}

Motion load_bvh(const std::string& path, const BvhOptions& opt) {
    return parse_bvh(read_file(path), path, opt);
}

// ---- writer --------------------------------------------------------------------------------------

namespace {

void append_number(std::string& out, double v) {
    char buf[40];
    if (v == 0) v = 0;  // no "-0"
    std::snprintf(buf, sizeof buf, "%.10g", v);
    out += buf;
}

std::string writable_name(const std::string& n, int j) {
    std::string s;
    for (char c : n) s += (c == '\n' || c == '\r' || c == '{' || c == '}') ? '_' : c;
    std::string_view t = trim(s);
    return t.empty() ? "joint" + std::to_string(j) : std::string(t);
}

// Each joint's children, in index order; checks the motion can be written.
std::vector<std::vector<int>> writable_children(const Motion& m) {
    const int J = m.joints(), F = m.frames();
    if (J == 0) throw InputError("write_bvh: the motion has no joints");
    if (F == 0) throw InputError("write_bvh: the motion has no frames");
    if (m.rotation.size() != size_t(F) * size_t(J)) throw InputError("write_bvh: rotations do not match frames x joints");
    if (!m.translation.empty() && m.translation.size() != size_t(F) * size_t(J))
        throw InputError("write_bvh: translations do not match frames x joints");
    if (!(m.fps > 0) || !std::isfinite(m.fps)) throw InputError("write_bvh: fps must be positive");
    std::vector<std::vector<int>> children(static_cast<size_t>(J));
    for (int j = 0; j < J; ++j) {
        int p = m.skeleton.joints[size_t(j)].parent;
        if ((j == 0) != (p < 0) || p >= j)
            throw InputError("write_bvh: joint 0 must be the only root and parents must come before children");
        if (p >= 0) children[size_t(p)].push_back(j);
    }
    return children;
}

// Joint j has a non-zero translation in some frame.
bool has_translation(const Motion& m, int j) {
    if (j == 0 || m.translation.empty()) return false;
    const size_t J = size_t(m.joints());
    for (int f = 0; f < m.frames(); ++f)
        if (m.translation[size_t(f) * J + size_t(j)] != Vec3::Zero()) return true;
    return false;
}

bool written_as_end_site(const Motion& m, const std::vector<std::vector<int>>& children, int j) {
    return j != 0 && m.skeleton.joints[size_t(j)].end_site && children[size_t(j)].empty() && !has_translation(m, j);
}

// Channels per joint: the stored list, or the defaults; position channels exactly when the joint
// moves by them (the root away from the origin, another joint by a translation), rotation
// channels when the list lacks them and the motion needs them (so nothing is lost on the way out).
std::vector<Channel> written_channels(const Motion& m, int j) {
    using C = Channel;
    const Joint& jt = m.skeleton.joints[size_t(j)];
    std::vector<Channel> c = jt.channels;
    if (!valid_channels(c)) {
        c = j == 0 ? std::vector<Channel>{C::Xposition, C::Yposition, C::Zposition, C::Zrotation, C::Xrotation, C::Yrotation}
                   : std::vector<Channel>{C::Zrotation, C::Xrotation, C::Yrotation};
    }
    const bool has_pos = std::any_of(c.begin(), c.end(), [](C x) { return !is_rotation(x); });
    const bool has_rot = std::any_of(c.begin(), c.end(), is_rotation);
    bool need_pos = has_translation(m, j), need_rot = false;
    for (int f = 0; f < m.frames(); ++f) {
        if (j == 0) need_pos |= m.root_position[size_t(f)] != Vec3::Zero();
        need_rot |= m.rot(f, j).vec().squaredNorm() > 1e-30;
    }
    if (need_pos && !has_pos) c.insert(c.begin(), {C::Xposition, C::Yposition, C::Zposition});
    if (!need_pos && has_pos) c.erase(std::remove_if(c.begin(), c.end(), [](C x) { return !is_rotation(x); }), c.end());
    if (c.empty() || (need_rot && !has_rot)) c.insert(c.end(), {C::Zrotation, C::Xrotation, C::Yrotation});
    return c;
}

// What the file's OFFSET holds: 0 for a joint with position channels (they hold its whole local
// position), the offset otherwise.
bool writes_positions(const std::vector<Channel>& c) {
    return std::any_of(c.begin(), c.end(), [](Channel x) { return !is_rotation(x); });
}

// The HIERARCHY section, depth first; returns the joints in that order (the order of values on a
// motion line).
std::vector<int> write_hierarchy(std::string& out, const Motion& m, const std::vector<std::vector<int>>& children,
                                 const std::vector<std::vector<Channel>>& ch) {
    out += "HIERARCHY\n";
    std::vector<int> order;
    struct Item { int joint; size_t next_child; };
    std::vector<Item> stack{{0, 0}};
    auto indent = [&](size_t depth) { out.append(depth * 2, ' '); };
    auto open = [&](int j, size_t depth) {
        const Joint& jt = m.skeleton.joints[size_t(j)];
        indent(depth);
        bool as_end = written_as_end_site(m, children, j);
        if (as_end) out += "End Site\n";
        else out += (j == 0 ? "ROOT " : "JOINT ") + writable_name(jt.name, j) + "\n";
        indent(depth);
        out += "{\n";
        indent(depth + 1);
        out += "OFFSET ";
        const Vec3 offset = j == 0 || writes_positions(ch[size_t(j)]) ? Vec3::Zero() : jt.offset;
        for (int k = 0; k < 3; ++k) {
            if (k) out += ' ';
            append_number(out, offset[k]);
        }
        out += "\n";
        if (!as_end) {
            indent(depth + 1);
            out += "CHANNELS " + std::to_string(ch[size_t(j)].size());
            for (Channel c : ch[size_t(j)]) out += std::string(" ") + channel_name(c);
            out += "\n";
        }
        order.push_back(j);
    };
    open(0, 0);
    while (!stack.empty()) {
        Item& it = stack.back();
        const std::vector<int>& kids = children[size_t(it.joint)];
        if (it.next_child < kids.size()) {
            int c = kids[it.next_child++];
            open(c, stack.size());
            stack.push_back({c, 0});
        } else {
            stack.pop_back();
            indent(stack.size());
            out += "}\n";
        }
    }
    return order;
}

// One motion line: the values of every joint in `order`, in its channels' order.
void write_frame(std::string& out, const Motion& m, int f, const std::vector<int>& order,
                 const std::vector<std::vector<Channel>>& ch) {
    bool first = true;
    for (int j : order) {
        const std::vector<Channel>& c = ch[size_t(j)];
        if (c.empty()) continue;
        const Vec3 pos = j == 0 ? m.root_position[size_t(f)] : m.local_offset(f, j);
        int axes[3], n = 0;
        for (Channel x : c)
            if (is_rotation(x)) axes[n++] = axis_of(x);
        double ang[3] = {0, 0, 0};
        if (n == 3) euler_angles(m.rot(f, j), axes, ang);
        n = 0;
        for (Channel x : c) {
            if (!first) out += ' ';
            first = false;
            append_number(out, is_rotation(x) ? ang[n++] * kRadToDeg : pos[axis_of(x)]);
        }
    }
    out += "\n";
}

}  // namespace

std::string write_bvh(const Motion& m) {
    const std::vector<std::vector<int>> children = writable_children(m);
    const int J = m.joints(), F = m.frames();
    std::vector<std::vector<Channel>> ch(static_cast<size_t>(J));
    for (int j = 0; j < J; ++j)
        if (!written_as_end_site(m, children, j)) ch[size_t(j)] = written_channels(m, j);
    std::string out;
    const std::vector<int> order = write_hierarchy(out, m, children, ch);

    // The frame time with the fewest digits that reads back as the same double, so fps survives.
    char ft[40];
    for (int digits = 10; digits <= 17; ++digits) {
        std::snprintf(ft, sizeof ft, "%.*g", digits, 1.0 / m.fps);
        if (std::strtod(ft, nullptr) == 1.0 / m.fps) break;
    }
    out += "MOTION\nFrames: " + std::to_string(F) + "\nFrame Time: " + ft + "\n";
    for (int f = 0; f < F; ++f) write_frame(out, m, f, order, ch);
    return out;
}

}  // namespace mograph
