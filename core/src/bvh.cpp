#include "mograph/bvh.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <initializer_list>
#include <vector>
#if __has_include(<charconv>)
#include <charconv>
#endif

#include "mograph/detmath.hpp"
#include "mograph/error.hpp"
#include "mograph/file_io.hpp"
#include "mograph/kinematics.hpp"
#include "mograph/limits.hpp"

namespace mograph {
namespace {

constexpr double kDegToRad = det::kPi / 180.0;
constexpr double kRadToDeg = 180.0 / det::kPi;
constexpr double kMaxLength = 1e9;     // |OFFSET| and |position channel| in file units
constexpr double kMaxAngle = 1e6;      // degrees; keeps det::sin's range reduction exact
constexpr size_t kMaxLineTokens = 256; // hierarchy lines (a motion line is bounded by its channels)

// ---- text helpers ------------------------------------------------------------------------------

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\v' || c == '\f'; }
bool is_digit(char c) { return c >= '0' && c <= '9'; }
char lower(char c) { return c >= 'A' && c <= 'Z' ? char(c - 'A' + 'a') : c; }

bool iequal(std::string_view a, std::string_view b) {
    if (a.size() != b.size()) return false;
    for (size_t i = 0; i < a.size(); ++i)
        if (lower(a[i]) != lower(b[i])) return false;
    return true;
}

std::string_view trim(std::string_view s) {
    while (!s.empty() && is_space(s.front())) s.remove_prefix(1);
    while (!s.empty() && is_space(s.back())) s.remove_suffix(1);
    return s;
}

// A token as it appears in a message: at most 40 characters, non-printing bytes as '?'.
std::string shown(std::string_view t) {
    std::string s = "'";
    for (size_t i = 0; i < t.size() && i < 40; ++i) s += (t[i] >= 32 && t[i] < 127) ? t[i] : '?';
    if (t.size() > 40) s += "...";
    return s + "'";
}

// Strict decimal number: [+-] digits [. digits] [e [+-] digits]. No nan, inf, hex or commas.
// from_chars is locale-independent and correctly rounded (so is strtod in glibc and musl, the
// fallback where the standard library lacks floating-point from_chars).
bool parse_decimal(std::string_view t, double& out) {
    const size_t n = t.size();
    if (n == 0 || n > 100) return false;
    size_t i = 0, digits = 0;
    if (t[i] == '+' || t[i] == '-') ++i;
    while (i < n && is_digit(t[i])) ++i, ++digits;
    if (i < n && t[i] == '.') {
        ++i;
        while (i < n && is_digit(t[i])) ++i, ++digits;
    }
    if (digits == 0) return false;
    if (i < n && (t[i] == 'e' || t[i] == 'E')) {
        ++i;
        if (i < n && (t[i] == '+' || t[i] == '-')) ++i;
        size_t e = 0;
        while (i < n && is_digit(t[i])) ++i, ++e;
        if (e == 0) return false;
    }
    if (i != n) return false;
    char buf[104];
    size_t skip = (t[0] == '+') ? 1 : 0;  // from_chars does not take a leading '+'
    std::memcpy(buf, t.data() + skip, n - skip);
    buf[n - skip] = 0;
#if defined(__cpp_lib_to_chars) && __cpp_lib_to_chars >= 201611L
    auto r = std::from_chars(buf, buf + (n - skip), out);
    if (r.ec == std::errc::result_out_of_range) return false;
    if (r.ec != std::errc() || r.ptr != buf + (n - skip)) return false;
#else
    out = std::strtod(buf, nullptr);
#endif
    return std::isfinite(out);
}

// Lines with 1-based numbers; "\n", "\r\n" and a lone "\r" each end one line.
class Lines {
   public:
    explicit Lines(std::string_view t) : text_(t) {
        if (text_.size() >= 3 && text_.substr(0, 3) == "\xEF\xBB\xBF") pos_ = 3;  // UTF-8 BOM
    }
    bool next(std::string_view& line) {
        if (pos_ >= text_.size()) return false;
        size_t e = pos_;
        while (e < text_.size() && text_[e] != '\n' && text_[e] != '\r') ++e;
        line = text_.substr(pos_, e - pos_);
        ++number_;
        if (e < text_.size()) e += (text_[e] == '\r' && e + 1 < text_.size() && text_[e + 1] == '\n') ? 2 : 1;
        pos_ = e;
        return true;
    }
    long number() const { return number_ > 0 ? number_ : 1; }  // of the line last returned

   private:
    std::string_view text_;
    size_t pos_ = 0;
    long number_ = 0;
};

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
    Parser(std::string_view text, const std::string& name) : lines_(text), name_(name) {}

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
            split(line);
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
    void split(std::string_view line) {
        toks_.clear();
        ti_ = 0;
        size_t i = 0;
        while (i < line.size()) {
            while (i < line.size() && is_space(line[i])) ++i;
            size_t b = i;
            while (i < line.size() && !is_space(line[i])) ++i;
            if (i > b) {
                if (toks_.size() >= kMaxLineTokens) fail(lines_.number(), "line has more than 256 words");
                toks_.push_back(line.substr(b, i - b));
            }
        }
    }
    long line() const { return lines_.number(); }
    double number(std::string_view t, double limit, const char* what) const {
        double v;
        if (!parse_decimal(t, v)) fail(line(), std::string(what) + ": expected a number, got " + shown(t));
        if (std::fabs(v) > limit) fail(line(), std::string(what) + " " + shown(t) + " is out of range");
        return v;
    }

    struct Open {
        int joint;
        bool has_offset = false, has_channels = false, has_children = false, has_end_site = false;
    };
    void parse_hierarchy();
    void open_joint(int parent, bool end_site);
    void check_header(const Open& o, const char* before);
    void parse_motion_header();
    void parse_frames();

    Lines lines_;
    std::string name_;
    std::vector<std::string_view> toks_;
    size_t ti_ = 0;

    Skeleton sk_;
    std::vector<Open> stack_;
    std::vector<int> first_channel_;  // per joint: index of its first value on a motion line
    int channels_ = 0;                // values per motion line
    long frames_line_ = 0;
    int frames_ = 0;
    double frame_time_ = 0;
    // Raw values in file units; scaled once the unit is known.
    std::vector<Vec3> root_;
    std::vector<Quat> rot_;
    std::vector<Vec3> trans_;
    bool any_translation_ = false;
};

const std::string& joint_name(const Skeleton& sk, int j) { return sk.joints[size_t(j)].name; }

void Parser::open_joint(int parent, bool end_site) {
    if (sk_.size() >= limits().max_joints)
        fail(line(), "more than " + std::to_string(limits().max_joints) + " joints (the limit, limits().max_joints)");
    Joint j;
    j.parent = parent;
    j.end_site = end_site;
    std::vector<std::string_view> rest = rest_of_line();
    bool brace = !rest.empty() && rest.back() == "{";
    if (brace) rest.pop_back();
    if (end_site) {
        if (rest.size() != 1 || !iequal(rest[0], "Site"))
            fail(line(), "expected 'End Site', got 'End' followed by " + shown(rest.empty() ? "" : rest[0]));
        j.name = joint_name(sk_, parent) + "_end";
    } else {
        for (size_t i = 0; i < rest.size(); ++i) {
            if (i) j.name += ' ';
            j.name += std::string(rest[i]);
        }
        if (j.name.empty()) fail(line(), std::string(parent < 0 ? "ROOT" : "JOINT") + " needs a name");
    }
    if (!brace) {
        std::string_view t;
        if (!next_token(t)) fail(line(), "file ends where '{' of joint '" + j.name + "' was expected");
        if (t != "{") fail(line(), "expected '{' after joint '" + j.name + "', got " + shown(t));
    }
    sk_.joints.push_back(std::move(j));
    Open o;
    o.joint = sk_.size() - 1;
    stack_.push_back(o);
}

// A joint's OFFSET (and, unless it is an End Site, its CHANNELS) come before its children and '}'.
void Parser::check_header(const Open& o, const char* before) {
    const Joint& j = sk_.joints[size_t(o.joint)];
    if (!o.has_offset) fail(line(), "joint '" + j.name + "' has no OFFSET before " + before);
    if (!j.end_site && !o.has_channels) fail(line(), "joint '" + j.name + "' has no CHANNELS before " + before);
}

void Parser::parse_hierarchy() {
    std::string_view t;
    if (!next_token(t)) fail(line(), "empty file: expected HIERARCHY");
    if (!iequal(t, "HIERARCHY")) fail(line(), "expected HIERARCHY at the start, got " + shown(t));
    if (!next_token(t)) fail(line(), "file ends after HIERARCHY: expected ROOT");
    if (!iequal(t, "ROOT")) fail(line(), "expected ROOT after HIERARCHY, got " + shown(t));
    open_joint(-1, false);
    while (!stack_.empty()) {
        const int ji = stack_.back().joint;
        const std::string jn = joint_name(sk_, ji);
        const bool end = sk_.joints[size_t(ji)].end_site;
        if (!next_token(t)) fail(line(), "file ends inside joint '" + jn + "': missing '}'");
        if (iequal(t, "OFFSET")) {
            if (stack_.back().has_offset) fail(line(), "second OFFSET in joint '" + jn + "'");
            if (stack_.back().has_children) fail(line(), "OFFSET of joint '" + jn + "' comes after its children");
            Vec3 v;
            for (int k = 0; k < 3; ++k) {
                std::string_view x;
                if (!next_on_line(x)) fail(line(), "OFFSET of joint '" + jn + "' needs 3 numbers, got " + std::to_string(k));
                v[k] = number(x, kMaxLength, "OFFSET");
            }
            sk_.joints[size_t(ji)].offset = v;
            stack_.back().has_offset = true;
        } else if (iequal(t, "CHANNELS")) {
            if (end) fail(line(), "an End Site has no CHANNELS");
            if (stack_.back().has_channels) fail(line(), "second CHANNELS in joint '" + jn + "'");
            if (stack_.back().has_children) fail(line(), "CHANNELS of joint '" + jn + "' come after its children");
            std::vector<std::string_view> rest = rest_of_line();
            if (rest.empty()) fail(line(), "CHANNELS needs a count and channel names");
            double n;
            if (!parse_decimal(rest[0], n) || n != std::floor(n))
                fail(line(), "CHANNELS count must be a whole number, got " + shown(rest[0]));
            if (n != 3 && n != 6) fail(line(), "CHANNELS count must be 3 or 6, got " + shown(rest[0]));
            if (rest.size() - 1 != size_t(n))
                fail(line(), "CHANNELS says " + std::to_string(int(n)) + " but lists " +
                                 std::to_string(rest.size() - 1) + " channel names");
            std::vector<Channel> ch;
            for (size_t i = 1; i < rest.size(); ++i) {
                Channel c;
                if (!parse_channel(rest[i], c))
                    fail(line(), "unknown channel name " + shown(rest[i]) +
                                     " (expected Xposition, Yposition, Zposition, Xrotation, Yrotation or Zrotation)");
                for (Channel d : ch)
                    if (d == c) fail(line(), std::string("channel ") + channel_name(c) + " is listed twice");
                ch.push_back(c);
            }
            if (!valid_channels(ch))
                fail(line(), "3 channels must be three rotations or three positions");
            sk_.joints[size_t(ji)].channels = ch;
            first_channel_.resize(size_t(sk_.size()), -1);
            first_channel_[size_t(ji)] = channels_;
            channels_ += int(ch.size());
            stack_.back().has_channels = true;
        } else if (iequal(t, "JOINT")) {
            if (end) fail(line(), "JOINT inside an End Site");
            if (stack_.back().has_end_site)
                fail(line(), "JOINT after the End Site of joint '" + jn + "' (a joint with an End Site has no other children)");
            check_header(stack_.back(), "its children");
            stack_.back().has_children = true;
            open_joint(ji, false);
        } else if (iequal(t, "End")) {
            if (end) fail(line(), "End Site inside an End Site");
            if (stack_.back().has_end_site) fail(line(), "second End Site in joint '" + jn + "'");
            check_header(stack_.back(), "its End Site");
            stack_.back().has_children = stack_.back().has_end_site = true;
            open_joint(ji, true);
        } else if (t == "}") {
            check_header(stack_.back(), "'}'");
            stack_.pop_back();
        } else if (iequal(t, "ROOT")) {
            fail(line(), "ROOT inside joint '" + jn + "': a file has one ROOT (missing '}'?)");
        } else if (iequal(t, "MOTION")) {
            fail(line(), "MOTION inside joint '" + jn + "': missing '}'");
        } else {
            fail(line(), "unexpected " + shown(t) + " in joint '" + jn +
                             "' (expected OFFSET, CHANNELS, JOINT, End Site or '}')");
        }
    }
    first_channel_.resize(size_t(sk_.size()), -1);
    if (!next_token(t)) fail(line(), "file ends after the hierarchy: MOTION section missing");
    if (iequal(t, "ROOT"))
        fail(line(), "a second ROOT: this loader supports one root per file (found after '" +
                         joint_name(sk_, 0) + "')");
    if (!iequal(t, "MOTION")) fail(line(), "expected MOTION after the hierarchy, got " + shown(t));
    std::string_view extra;
    if (next_on_line(extra)) fail(line(), "unexpected " + shown(extra) + " after MOTION");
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

void Parser::parse_motion_header() {
    std::string_view l, v;
    do {
        if (!lines_.next(l)) fail(line(), "file ends after MOTION: expected 'Frames:'");
    } while (trim(l).empty());
    if (!header_field(l, {"Frames"}, v)) fail(line(), "expected 'Frames: N' after MOTION, got " + shown(trim(l)));
    frames_line_ = line();
    if (v.empty() || v.size() > 12 || !std::all_of(v.begin(), v.end(), is_digit))
        fail(line(), "Frames: expected a whole number, got " + shown(v));
    long long n = std::atoll(std::string(v).c_str());
    if (n <= 0) fail(line(), "Frames: 0 - the motion has no frames");
    if (n > limits().max_frames)
        fail(line(), "Frames: " + std::string(v) + " is more than the limit of " +
                         std::to_string(limits().max_frames) + " frames (limits().max_frames)");
    if (n * (long long)sk_.size() > limits().max_poses)
        fail(line(), "Frames: " + std::string(v) + " x " + std::to_string(sk_.size()) +
                         " joints is more than the limit of " + std::to_string(limits().max_poses) +
                         " joint poses (limits().max_poses)");
    frames_ = int(n);

    do {
        if (!lines_.next(l)) fail(line(), "file ends after Frames: expected 'Frame Time:'");
    } while (trim(l).empty());
    if (!header_field(l, {"Frame", "Time"}, v))
        fail(line(), "expected 'Frame Time: seconds' after Frames, got " + shown(trim(l)));
    double ft;
    if (!parse_decimal(v, ft)) fail(line(), "Frame Time: expected a number of seconds, got " + shown(v));
    if (!(ft > 0)) fail(line(), "Frame Time must be positive, got " + shown(v));
    if (!std::isfinite(1.0 / ft)) fail(line(), "Frame Time " + shown(v) + " is too small");
    frame_time_ = ft;
}

void Parser::parse_frames() {
    const int J = sk_.size();
    std::vector<double> row(static_cast<size_t>(channels_));
    for (int j = 1; j < J; ++j)
        for (Channel c : sk_.joints[size_t(j)].channels) any_translation_ |= !is_rotation(c);
    std::string_view l;
    int f = 0;
    while (lines_.next(l)) {
        size_t i = 0, count = 0;
        while (true) {
            while (i < l.size() && is_space(l[i])) ++i;
            if (i >= l.size()) break;
            size_t b = i;
            while (i < l.size() && !is_space(l[i])) ++i;
            if (count >= row.size())
                fail(line(), "motion line has more than " + std::to_string(channels_) + " values (the hierarchy has " +
                                 std::to_string(channels_) + " channels)");
            std::string_view t = l.substr(b, i - b);
            if (!parse_decimal(t, row[count]))
                fail(line(), "frame " + std::to_string(f + 1) + ", value " + std::to_string(count + 1) +
                                 ": expected a number, got " + shown(t));
            ++count;
        }
        if (count == 0) continue;  // blank line
        if (f == frames_)
            fail(line(), "more motion lines than 'Frames: " + std::to_string(frames_) + "' says");
        if (count != row.size())
            fail(line(), "motion line has " + std::to_string(count) + " values; the hierarchy has " +
                             std::to_string(channels_) + " channels");
        Vec3 root = sk_.joints[0].offset;
        for (int j = 0; j < J; ++j) {
            const Joint& jt = sk_.joints[size_t(j)];
            Vec3 pos = Vec3::Zero();
            int axes[3] = {0, 0, 0}, nrot = 0;
            double angles[3] = {0, 0, 0};
            for (size_t c = 0; c < jt.channels.size(); ++c) {
                double v = row[size_t(first_channel_[size_t(j)]) + c];
                Channel ch = jt.channels[c];
                if (is_rotation(ch)) {
                    if (std::fabs(v) > kMaxAngle) fail(line(), "rotation of " + brief(v) + " degrees is out of range");
                    axes[nrot] = axis_of(ch);
                    angles[nrot++] = v * kDegToRad;
                } else {
                    if (std::fabs(v) > kMaxLength) fail(line(), "position " + brief(v) + " is out of range");
                    pos[axis_of(ch)] = v;
                }
            }
            rot_.push_back(nrot == 3 ? euler_rotation(axes, angles) : Quat::Identity());
            if (j == 0) root += pos;
            if (any_translation_) trans_.push_back(j == 0 ? Vec3::Zero() : pos);
        }
        root_.push_back(root);
        ++f;
    }
    if (f < frames_)
        fail(line(), "file ends after " + std::to_string(f) + " of the " + std::to_string(frames_) +
                         " frames that 'Frames:' announces");
}

Motion Parser::parse(const BvhOptions& opt) {
    if (!(opt.unit_scale >= 0) || !std::isfinite(opt.unit_scale))
        throw InputError("BVH unit scale must be a positive number of metres per unit (or 0 to detect)");
    parse_hierarchy();
    parse_motion_header();
    parse_frames();

    const int J = sk_.size();
    Motion m;
    m.name = base_name(name_);
    m.format = "bvh";
    m.fps = 1.0 / frame_time_;
    m.skeleton = std::move(sk_);
    m.root_position = std::move(root_);
    m.rotation = std::move(rot_);
    m.translation = std::move(trans_);  // empty unless a non-root joint has position channels

    // Unit: the rest pose's largest extent (the offsets alone), or frame 0's when the rest pose is
    // flat (all offsets zero, e.g. translation-driven joints).
    double scale = opt.unit_scale;
    if (scale > 0) {
        std::string guess;
        double s = detect_unit_scale(1.7 / scale, guess);
        char buf[48];
        std::snprintf(buf, sizeof buf, "%.6g m", scale);
        m.unit = std::fabs(s - scale) <= 1e-9 * scale ? guess : std::string(buf);
    } else {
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
        double h = extent(rest);
        if (!(h > 0)) h = extent(forward_kinematics(m, 0));
        scale = detect_unit_scale(h, m.unit);
    }
    m.unit_scale = scale;
    for (Joint& j : m.skeleton.joints) j.offset *= scale;
    for (Vec3& p : m.root_position) p *= scale;
    for (Vec3& p : m.translation) p *= scale;

    if (opt.drop_tpose) {
        if (m.frames() < 2) fail(frames_line_, "cannot drop the T-pose frame of a motion with one frame");
        m.root_position.erase(m.root_position.begin());
        m.rotation.erase(m.rotation.begin(), m.rotation.begin() + J);
        if (!m.translation.empty()) m.translation.erase(m.translation.begin(), m.translation.begin() + J);
    }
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

}  // namespace

std::string write_bvh(const Motion& m) {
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

    // Channels per joint: the stored list, or the defaults; plus position or rotation channels
    // when the motion needs them and the list lacks them (so nothing is lost on the way out).
    std::vector<std::vector<Channel>> ch(static_cast<size_t>(J));
    using C = Channel;
    for (int j = 0; j < J; ++j) {
        const Joint& jt = m.skeleton.joints[size_t(j)];
        if (j != 0 && jt.end_site && children[size_t(j)].empty()) continue;
        std::vector<Channel> c = jt.channels;
        if (!valid_channels(c)) {
            c = j == 0 ? std::vector<Channel>{C::Xposition, C::Yposition, C::Zposition, C::Zrotation, C::Xrotation, C::Yrotation}
                       : std::vector<Channel>{C::Zrotation, C::Xrotation, C::Yrotation};
        }
        bool has_pos = !is_rotation(c[0]) || (c.size() == 6), has_rot = c.size() == 6 || is_rotation(c[0]);
        bool need_pos = false, need_rot = false;
        for (int f = 0; f < F; ++f) {
            if (j == 0) need_pos |= (m.root_position[size_t(f)] != jt.offset);
            else if (!m.translation.empty()) need_pos |= (m.translation[size_t(f) * J + j] != Vec3::Zero());
            const Quat& q = m.rot(f, j);
            need_rot |= q.vec().squaredNorm() > 1e-30;
        }
        if (need_pos && !has_pos) c.insert(c.begin(), {C::Xposition, C::Yposition, C::Zposition});
        if (need_rot && !has_rot) c.insert(c.end(), {C::Zrotation, C::Xrotation, C::Yrotation});
        ch[size_t(j)] = c;
    }

    std::string out = "HIERARCHY\n";
    std::vector<int> order;  // depth-first, the order of values on a motion line
    struct Item { int joint; size_t next_child; };
    std::vector<Item> stack{{0, 0}};
    auto indent = [&](size_t depth) { out.append(depth * 2, ' '); };
    auto open = [&](int j, size_t depth) {
        const Joint& jt = m.skeleton.joints[size_t(j)];
        indent(depth);
        bool as_end = jt.end_site && children[size_t(j)].empty() && j != 0;
        if (as_end) out += "End Site\n";
        else out += (j == 0 ? "ROOT " : "JOINT ") + writable_name(jt.name, j) + "\n";
        indent(depth);
        out += "{\n";
        indent(depth + 1);
        out += "OFFSET ";
        for (int k = 0; k < 3; ++k) {
            if (k) out += ' ';
            append_number(out, jt.offset[k]);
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

    // The frame time with the fewest digits that reads back as the same double, so fps survives.
    char ft[40];
    for (int digits = 10; digits <= 17; ++digits) {
        std::snprintf(ft, sizeof ft, "%.*g", digits, 1.0 / m.fps);
        if (std::strtod(ft, nullptr) == 1.0 / m.fps) break;
    }
    out += "MOTION\nFrames: " + std::to_string(F) + "\nFrame Time: " + ft + "\n";
    for (int f = 0; f < F; ++f) {
        bool first = true;
        for (int j : order) {
            const std::vector<Channel>& c = ch[size_t(j)];
            if (c.empty()) continue;
            Vec3 pos = j == 0 ? Vec3(m.root_position[size_t(f)] - m.skeleton.joints[0].offset)
                              : (m.translation.empty() ? Vec3::Zero() : m.translation[size_t(f) * J + j]);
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
    return out;
}

}  // namespace mograph
