// Acclaim AMC motion reader (asf_amc.hpp for the mapping to Motion): the skeleton comes from the
// ASF, then each frame is a number line and one line of values per bone. The arrays are sized
// once before the first frame, values are parsed in place, and no frame allocates.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <unordered_map>

#include "mograph/asf_amc.hpp"
#include "mograph/error.hpp"
#include "mograph/file_io.hpp"
#include "mograph/kinematics.hpp"
#include "mograph/limits.hpp"
#include "text_scan.hpp"

namespace mograph {
namespace {

std::string shown_number(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", v);
    return buf;
}

constexpr double kDegToRad = M_PI / 180.0;
constexpr double kMetresPerInch = 0.0254;

int axis_of(char c) { return c == 'X' || c == 'x' ? 0 : c == 'Y' || c == 'y' ? 1 : 2; }

// Frame from three angles listed in `order` (radians), the first letter applied first:
// "XYZ" -> Rz(a[2]) * Ry(a[1]) * Rx(a[0]).
Quat frame_rotation(const Vec3& angles, const std::string& order) {
    Quat q = Quat::Identity();
    for (int i = 0; i < 3; ++i) q = axis_rotation(axis_of(order[size_t(i)]), angles[i]) * q;
    return q;
}

int dof_code(const std::string& d) {
    if (d == "rx" || d == "RX") return 0;
    if (d == "ry" || d == "RY") return 1;
    if (d == "rz" || d == "RZ") return 2;
    if (d == "tx" || d == "TX") return 3;
    if (d == "ty" || d == "TY") return 4;
    if (d == "tz" || d == "TZ") return 5;
    if (d == "l") return 6;
    return -1;
}

Channel channel_of(int code) {
    static const Channel c[6] = {Channel::Xrotation, Channel::Yrotation, Channel::Zrotation,
                                 Channel::Xposition, Channel::Yposition, Channel::Zposition};
    return c[code];
}

// How the root or one bone reads its values: for each value, what it drives.
struct DofReader {
    std::string_view name;          // "root" or the bone's name (in the ASF skeleton)
    int joint = 0;                  // joint index in the Motion
    std::vector<int> what;          // 0..2 rotation x,y,z; 3..5 translation x,y,z; 6 length
    Quat C = Quat::Identity(), Cinv = Quat::Identity();
    Vec3 direction = Vec3::Zero();  // for 'l'
    std::vector<int> length_targets;  // joints whose offset grows with 'l' (children, end site)
    size_t first_value = 0;         // index of its first value in a frame's values
};

class AmcParser {
public:
    AmcParser(std::string_view text, const AsfSkeleton& asf, const std::string& name, const AmcOptions& opt)
        : asf_(asf), opt_(opt), name_(name), r_(text, name_) {}
    Motion parse();

private:
    void check_inputs() const;
    void describe_motion();
    void build_root();
    void build_bone(int b, const std::vector<int>& child_count);
    void build_skeleton();
    void reserve_frames();
    void keyword_line();
    void frame_number_line();
    int reader_index(std::string_view head);
    void bone_line();
    void check_frame_complete() const;
    void store_reader(const DofReader& rd, size_t base, Vec3& root_pos);
    void finish_frame();

    const AsfSkeleton& asf_;
    const AmcOptions& opt_;
    std::string name_;
    scan::TokenLines r_;  // reports errors under name_
    Motion m_;
    double scale_ = 1;  // metres per ASF length unit
    std::vector<DofReader> readers_;                       // [0] the root, [b + 1] bone b
    std::unordered_map<std::string_view, int> reader_of_;  // bone name -> index in readers_
    bool any_translation_ = false;
    int J_ = 0;
    // The frame being read.
    bool degrees_ = true, in_frames_ = false;
    long frame_number_ = 0, frame_line_ = 0;
    std::vector<double> values_;  // every reader's values, at its first_value
    std::vector<char> seen_;      // per reader: its line came in this frame
    std::vector<int> follower_;   // per reader (and the frame number line, last): the reader after it
    int previous_ = 0;            // reader of the previous line (readers_.size(): the number line)
};

// ---- the skeleton, from the ASF --------------------------------------------------------------

void AmcParser::check_inputs() const {
    if (!(opt_.fps >= limits().min_fps && opt_.fps <= limits().max_fps))  // AMC stores no rate: the option's
        throw InputError(base_name(name_) + ": the AMC frame rate (--amc-fps) must be " + shown_number(limits().min_fps) +
                         ".." + shown_number(limits().max_fps) + " Hz (limits().min_fps, max_fps), got " +
                         shown_number(opt_.fps));
    if (!(opt_.unit_scale >= 0) || !std::isfinite(opt_.unit_scale))
        throw InputError("AMC unit scale must be a positive number (or 0 for the CMU convention)");
    if (!(asf_.length_unit > 0) || !std::isfinite(asf_.length_unit))
        throw InputError("ASF length unit must be a positive number");
    if (asf_.bones.size() > size_t(limits().max_joints))
        throw InputError("ASF skeleton has " + std::to_string(asf_.bones.size()) + " bones, more than the limit of " +
                         std::to_string(limits().max_joints) + " (limits().max_joints)");
}

void AmcParser::describe_motion() {
    scale_ = opt_.unit_scale > 0 ? opt_.unit_scale : kMetresPerInch / asf_.length_unit;
    m_.name = base_name(name_);
    m_.format = "asf/amc";
    m_.fps = opt_.fps;
    m_.unit_scale = scale_;
    char unit[64];
    if (opt_.unit_scale > 0) std::snprintf(unit, sizeof unit, "%g m per unit", opt_.unit_scale);
    else std::snprintf(unit, sizeof unit, "inch/%g", asf_.length_unit);  // CMU: "inch/0.45"
    m_.unit = unit;
}

void AmcParser::build_root() {
    DofReader& root = readers_[0];
    root.name = "root";
    root.joint = 0;
    Joint rj;
    rj.name = "root";
    for (const std::string& c : asf_.root_order) {
        int code = dof_code(c);
        if (code < 0 || code == 6) throw InputError("ASF skeleton: bad root channel '" + c + "'");
        // root order lists translations as TX.. (code 3..5) and rotations as RX.. (0..2)
        root.what.push_back(code);
        rj.channels.push_back(channel_of(code));
    }
    if (asf_.root_axis.size() != 3) throw InputError("ASF skeleton: bad root axis order");
    root.C = frame_rotation(asf_.root_orientation * kDegToRad, asf_.root_axis);
    root.Cinv = root.C.conjugate();
    m_.skeleton.joints.push_back(rj);
}

// Bone b's joint at its start (offset: its parent's direction x length), and an end site after a leaf.
void AmcParser::build_bone(int b, const std::vector<int>& child_count) {
    const AsfBone& bone = asf_.bones[size_t(b)];
    DofReader& rd = readers_[size_t(b) + 1];
    rd.name = bone.name;
    Joint j;
    j.name = bone.name;
    j.parent = bone.parent < 0 ? 0 : readers_[size_t(bone.parent) + 1].joint;
    if (bone.parent >= 0) {
        const AsfBone& p = asf_.bones[size_t(bone.parent)];
        j.offset = p.direction * p.length * scale_;
    }
    for (const std::string& d : bone.dof) {
        int code = dof_code(d);
        if (code < 0) throw InputError("ASF skeleton: bone '" + bone.name + "' has unknown dof '" + d + "'");
        rd.what.push_back(code);
        if (code < 6) j.channels.push_back(channel_of(code));
        if (code >= 3) any_translation_ = true;
    }
    rd.joint = m_.skeleton.size();
    rd.C = frame_rotation(bone.axis_deg * kDegToRad, bone.axis_order);
    rd.Cinv = rd.C.conjugate();
    rd.direction = bone.direction;
    m_.skeleton.joints.push_back(j);
    if (bone.parent >= 0) readers_[size_t(bone.parent) + 1].length_targets.push_back(rd.joint);
    if (child_count[size_t(b)] == 0) {
        Joint e;
        e.name = bone.name + "_end";
        e.parent = rd.joint;
        e.offset = bone.direction * bone.length * scale_;
        e.end_site = true;
        rd.length_targets.push_back(m_.skeleton.size());
        m_.skeleton.joints.push_back(e);
    }
}

// Skeleton: root, then each bone (with an end site after each leaf).
void AmcParser::build_skeleton() {
    const int B = int(asf_.bones.size());
    std::vector<int> child_count(size_t(B), 0);
    for (int b = 0; b < B; ++b) {
        const AsfBone& bone = asf_.bones[size_t(b)];
        if (bone.parent >= b || bone.parent < -1)
            throw InputError("ASF skeleton: bone '" + bone.name + "' does not come after its parent");
        if (bone.parent >= 0) ++child_count[size_t(bone.parent)];
        if (bone.name == "root" || !reader_of_.emplace(bone.name, b + 1).second)
            throw InputError("ASF skeleton: bone name '" + bone.name + "' is used twice");
        if (bone.axis_order.size() != 3) throw InputError("ASF skeleton: bad axis order of bone '" + bone.name + "'");
    }
    readers_.resize(size_t(B) + 1);
    build_root();
    for (int b = 0; b < B; ++b) build_bone(b, child_count);
    J_ = m_.joints();
    size_t n = 0;
    for (DofReader& rd : readers_) rd.first_value = n, n += rd.what.size();
    values_.assign(n, 0.0);
    seen_.assign(readers_.size(), 0);
    follower_.assign(readers_.size() + 1, -1);
}

// Room for every frame before the first, so no frame reallocates. The bound is the fewest of:
// the lines left over the lines a frame needs, the bytes left over the fewest bytes a frame can
// take (so no text can reserve more than a valid text of its size needs), and the limits.
void AmcParser::reserve_frames() {
    size_t required = 0, min_bytes = 2;  // a frame: its number line, then a line per reader with values
    for (const DofReader& rd : readers_)
        if (!rd.what.empty()) ++required, min_bytes += rd.name.size() + 2 * rd.what.size() + 1;
    size_t frames = std::min(r_.lines_left() / (1 + required), r_.bytes_left() / min_bytes) + 1;
    frames = std::min({frames, size_t(limits().max_frames), size_t(limits().max_poses / J_)});
    m_.root_position.reserve(frames);
    m_.rotation.reserve(frames * size_t(J_));
    if (any_translation_) m_.translation.reserve(frames * size_t(J_));
}

// ---- frames --------------------------------------------------------------------------------

void AmcParser::keyword_line() {
    const std::string_view head = r_.tok[0];
    if (in_frames_) r_.fail("keyword " + scan::shown(head) + " after the first frame");
    const std::string kw = scan::upper(head);
    if (kw == ":DEGREES") degrees_ = true;
    else if (kw == ":RADIANS") degrees_ = false;
    // :FULLY-SPECIFIED and others: nothing to do
}

void AmcParser::frame_number_line() {
    if (r_.tok.size() != 1)
        r_.fail("a frame number line holds only the number, got " + std::to_string(r_.tok.size()) + " values");
    const long n = long(r_.integer(r_.tok[0], "the frame number"));
    if (in_frames_) {
        finish_frame();
        if (n != frame_number_ + 1)
            r_.fail("frame number " + std::to_string(n) + " follows frame " + std::to_string(frame_number_) +
                    " (frames must increase by 1)");
    }
    if (m_.frames() >= limits().max_frames)
        r_.fail("more than " + std::to_string(limits().max_frames) + " frames (the limit, limits().max_frames)");
    in_frames_ = true;
    previous_ = int(readers_.size());  // the frame number line
    frame_number_ = n;
    frame_line_ = r_.line();
}

// The reader of the bone named `head`. Files list the bones in the same order every frame, so
// the reader that followed the previous line's last time is tried before the name lookup.
int AmcParser::reader_index(std::string_view head) {
    int& guess = follower_[size_t(previous_)];
    int k = 0;
    if (guess >= 0 && readers_[size_t(guess)].name == head) {
        k = guess;
    } else if (head != "root") {
        auto it = reader_of_.find(head);
        if (it == reader_of_.end()) r_.fail("bone " + scan::shown(head) + " is not in the ASF skeleton");
        k = it->second;
    }
    guess = k;
    previous_ = k;
    return k;
}

void AmcParser::bone_line() {
    const std::string_view head = r_.tok[0];
    if (!in_frames_) r_.fail("expected a frame number before bone values, got " + scan::shown(head));
    const int k = reader_index(head);
    if (seen_[size_t(k)]) r_.fail("bone " + scan::shown(head) + " appears twice in frame " + std::to_string(frame_number_));
    const DofReader& rd = readers_[size_t(k)];
    const size_t n = rd.what.size();
    if (r_.tok.size() - 1 != n)
        r_.fail("bone " + scan::shown(head) + " has " + std::to_string(n) + " dof but " +
                std::to_string(r_.tok.size() - 1) + " values");
    double* v = values_.data() + rd.first_value;
    for (size_t i = 0; i < n; ++i) {
        const scan::Number res = scan::parse_number(r_.tok[i + 1], v[i]);
        if (res != scan::Number::Ok) r_.fail(scan::number_error("bone " + scan::shown(head), r_.tok[i + 1], res));
    }
    seen_[size_t(k)] = 1;
}

void AmcParser::check_frame_complete() const {
    for (size_t k = 0; k < readers_.size(); ++k)
        if (!seen_[k] && !readers_[k].what.empty())
            throw ParseError(name_, frame_line_, "frame " + std::to_string(frame_number_) + " has no line for " +
                                                     (k == 0 ? std::string("the root") : "bone '" + asf_.bones[k - 1].name + "'"));
    if (int64_t(m_.frames() + 1) * int64_t(J_) > limits().max_poses)
        throw ParseError(name_, frame_line_, "motion too large: more than the limit of " +
                                                 std::to_string(limits().max_poses) +
                                                 " joint poses, frames x joints (limits().max_poses)");
}

// One reader's values of this frame into the motion: M from its rotation values in listed order,
// L = C M C^-1; translations along its C frame; 'l' lengthens it along its direction.
void AmcParser::store_reader(const DofReader& rd, size_t base, Vec3& root_pos) {
    Quat M = Quat::Identity();
    Vec3 t = Vec3::Zero();
    double l = 0;
    bool has_t = false;
    const double* v = values_.data() + rd.first_value;
    for (size_t i = 0; i < rd.what.size(); ++i) {
        const int w = rd.what[i];
        if (w < 3) M = axis_rotation(w, degrees_ ? v[i] * kDegToRad : v[i]) * M;  // listed first, applied first
        else if (w < 6) { t[w - 3] = v[i] * scale_; has_t = true; }
        else l += v[i] * scale_;
    }
    m_.rotation[base + size_t(rd.joint)] = (rd.C * M * rd.Cinv).normalized();
    if (rd.joint == 0) {
        for (int w : rd.what)
            if (w >= 3) root_pos[w - 3] = t[w - 3];
        return;
    }
    if (has_t) m_.translation[base + size_t(rd.joint)] += rd.C * t;  // along the bone's C frame
    if (l != 0)
        for (int c : rd.length_targets) m_.translation[base + size_t(c)] += rd.direction * l;
}

// Turn the values of one frame into the root position and per-joint rotations.
void AmcParser::finish_frame() {
    check_frame_complete();
    const size_t base = m_.rotation.size();
    m_.rotation.resize(base + size_t(J_), Quat::Identity());
    if (any_translation_) m_.translation.resize(base + size_t(J_), Vec3::Zero());
    Vec3 root_pos = asf_.root_position * scale_;
    for (const DofReader& rd : readers_) store_reader(rd, base, root_pos);
    m_.root_position.push_back(root_pos);
    std::fill(seen_.begin(), seen_.end(), 0);
}

Motion AmcParser::parse() {
    check_inputs();
    describe_motion();
    build_skeleton();
    reserve_frames();
    degrees_ = asf_.degrees;
    while (r_.next()) {
        const char c = r_.tok[0][0];
        if (c == ':') keyword_line();
        else if (c >= '0' && c <= '9') frame_number_line();
        else bone_line();
    }
    if (!in_frames_) r_.fail("unexpected end of file: no frames");
    finish_frame();
    if (const auto [f, j] = first_far_joint(m_, limits().max_coordinate_m); f >= 0)
        throw ParseError(name_, 0, "frame " + std::to_string(f + 1) + ": bone '" + m_.skeleton.joints[size_t(j)].name +
                                       "' is " + shown_number(forward_kinematics(m_, f)[size_t(j)].norm()) +
                                       " m from the origin, more than the " + shown_number(limits().max_coordinate_m) +
                                       " m of limits().max_coordinate_m");
    return std::move(m_);
}

}  // namespace

Motion parse_amc(std::string_view text, const AsfSkeleton& asf, const std::string& name, const AmcOptions& opt) {
    return AmcParser(text, asf, name, opt).parse();
}

Motion load_asf_amc(const std::string& asf_path, const std::string& amc_path, const AmcOptions& opt) {
    AsfSkeleton asf = parse_asf(read_file(asf_path), asf_path);
    return parse_amc(read_file(amc_path), asf, amc_path, opt);
}

}  // namespace mograph
