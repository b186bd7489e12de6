#include "mograph/asf_amc.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <unordered_map>

#include "mograph/error.hpp"
#include "mograph/file_io.hpp"
#include "mograph/kinematics.hpp"
#include "mograph/limits.hpp"

namespace mograph {

namespace {

constexpr double kDegToRad = M_PI / 180.0;
constexpr double kMetresPerInch = 0.0254;

// ---- lines and tokens ------------------------------------------------------------------------

// A token quoted for an error message: at most 40 characters, control bytes as '?'.
std::string shown(std::string_view t) {
    std::string s;
    for (size_t i = 0; i < t.size() && i < 40; ++i) {
        unsigned char c = static_cast<unsigned char>(t[i]);
        s += (c < 32 || c >= 127) ? '?' : char(c);
    }
    if (t.size() > 40) s += "...";
    return "'" + s + "'";
}

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\f' || c == '\v'; }

std::string lower(std::string_view t) {
    std::string s(t);
    for (char& c : s)
        if (c >= 'A' && c <= 'Z') c = char(c - 'A' + 'a');
    return s;
}

std::string upper(std::string_view t) {
    std::string s(t);
    for (char& c : s)
        if (c >= 'a' && c <= 'z') c = char(c - 'a' + 'A');
    return s;
}

// Splits text into lines (\n, \r\n or a lone \r end a line), drops '#' comments, and yields the
// non-blank lines as whitespace-separated tokens, with their 1-based line numbers.
class LineReader {
public:
    LineReader(std::string_view text, const std::string& file) : text_(text), file_(file) {}

    bool next() {
        while (pos_ < text_.size()) {
            size_t end = pos_;
            while (end < text_.size() && text_[end] != '\n' && text_[end] != '\r') ++end;
            ++line_;
            if (end - pos_ > limits().max_line_bytes)
                throw ParseError(file_, line_, "line is longer than the limit of " +
                                                   std::to_string(limits().max_line_bytes) +
                                                   " bytes (limits().max_line_bytes)");
            std::string_view l = text_.substr(pos_, end - pos_);
            if (end < text_.size() && text_[end] == '\r' && end + 1 < text_.size() && text_[end + 1] == '\n') ++end;
            pos_ = end + 1;
            if (size_t hash = l.find('#'); hash != std::string_view::npos) l = l.substr(0, hash);
            tok.clear();
            size_t i = 0;
            while (i < l.size()) {
                while (i < l.size() && is_space(l[i])) ++i;
                size_t s = i;
                while (i < l.size() && !is_space(l[i])) ++i;
                if (i > s) tok.push_back(l.substr(s, i - s));
            }
            if (!tok.empty()) return true;
        }
        if (line_ == 0) line_ = 1;  // empty input: report line 1
        return false;
    }
    long line() const { return line_; }
    [[noreturn]] void fail(const std::string& reason) const { throw ParseError(file_, line_, reason); }

    std::vector<std::string_view> tok;

private:
    std::string_view text_;
    const std::string& file_;
    size_t pos_ = 0;
    long line_ = 0;
};

// A finite decimal number, the whole token ("1e-3", "-0.5"; not "1.2abc", not NaN or inf).
double parse_number(const LineReader& r, std::string_view t, const std::string& what, bool allow_inf = false) {
    char buf[80];
    if (t.empty() || t.size() >= sizeof buf) r.fail("expected a number for " + what + ", got " + shown(t));
    std::memcpy(buf, t.data(), t.size());
    buf[t.size()] = 0;
    char* end = nullptr;
    double v = std::strtod(buf, &end);
    if (end != buf + t.size()) r.fail("expected a number for " + what + ", got " + shown(t));
    if (std::isnan(v) || (!allow_inf && std::isinf(v)))
        r.fail("the value for " + what + " is not a finite number: " + shown(t));
    return v;
}

bool all_digits(std::string_view t) {
    if (t.empty()) return false;
    for (char c : t)
        if (c < '0' || c > '9') return false;
    return true;
}

long parse_integer(const LineReader& r, std::string_view t, const std::string& what) {
    std::string_view d = (!t.empty() && (t[0] == '-' || t[0] == '+')) ? t.substr(1) : t;
    if (!all_digits(d) || d.size() > 9) r.fail("expected an integer for " + what + ", got " + shown(t));
    long v = std::strtol(std::string(t).c_str(), nullptr, 10);
    return v;
}

Vec3 parse_vec3(const LineReader& r, size_t first, const std::string& what) {
    if (r.tok.size() < first + 3) r.fail(what + " needs 3 numbers, got " + std::to_string(r.tok.size() - first));
    return Vec3(parse_number(r, r.tok[first], what), parse_number(r, r.tok[first + 1], what),
                parse_number(r, r.tok[first + 2], what));
}

void expect_count(const LineReader& r, size_t n, const std::string& what) {
    if (r.tok.size() != n)
        r.fail("'" + what + "' takes " + std::to_string(n - 1) + " value(s), got " + std::to_string(r.tok.size() - 1));
}

// "XYZ", "zyx", ...: a permutation of the three axes.
std::string parse_axis_order(const LineReader& r, std::string_view t) {
    std::string s = upper(t);
    if (s.size() != 3 || s.find('X') == std::string::npos || s.find('Y') == std::string::npos ||
        s.find('Z') == std::string::npos)
        r.fail("axis order must be a permutation of XYZ, got " + shown(t));
    return s;
}

// ---- ASF -------------------------------------------------------------------------------------

struct BoneDraft {
    AsfBone bone;
    long line = 0;          // line of its 'begin'
    bool has_direction = false, has_length = false, has_name = false;
    int parent = -2;        // -2: none yet, -1: root, else index into drafts
    long parent_line = 0;   // hierarchy line that gave the parent
    std::vector<int> children;
};

// The dof names a bone may list.
bool valid_dof(const std::string& d) {
    return d == "rx" || d == "ry" || d == "rz" || d == "tx" || d == "ty" || d == "tz" || d == "l";
}

// Limits "(-160.0 20.0) (-70 70)" may be split across lines and around the parentheses; checks
// that each pair is two numbers (inf allowed) and returns how many pairs there were.
int parse_limits(const LineReader& r, size_t first) {
    std::string flat;
    for (size_t i = first; i < r.tok.size(); ++i) {
        for (char c : r.tok[i]) {
            if (c == '(' || c == ')') { flat += ' '; flat += c; flat += ' '; }
            else flat += c;
        }
        flat += ' ';
    }
    std::vector<std::string> parts;
    size_t i = 0;
    while (i < flat.size()) {
        while (i < flat.size() && flat[i] == ' ') ++i;
        size_t s = i;
        while (i < flat.size() && flat[i] != ' ') ++i;
        if (i > s) parts.push_back(flat.substr(s, i - s));
    }
    int pairs = 0;
    for (size_t k = 0; k < parts.size();) {
        if (k + 3 >= parts.size() || parts[k] != "(" || parts[k + 3] != ")") r.fail("limits must be pairs like (-10.0 170.0)");
        parse_number(r, parts[k + 1], "a limit", true);
        parse_number(r, parts[k + 2], "a limit", true);
        ++pairs;
        k += 4;
    }
    return pairs;
}

}  // namespace

AsfSkeleton parse_asf(std::string_view text, const std::string& name) {
    LineReader r(text, name);
    AsfSkeleton asf;
    asf.name = base_name(name);
    enum class Sec { None, Units, Skip, Root, Bonedata, Hierarchy };
    Sec sec = Sec::None;
    bool seen_units = false, seen_root = false, seen_bonedata = false, seen_hierarchy = false;
    bool hierarchy_begun = false, hierarchy_done = false;
    bool in_bone = false, in_limits = false;
    int limit_pairs = 0;
    std::vector<BoneDraft> drafts;
    std::unordered_map<std::string, int> index;  // bone name -> draft index
    std::vector<int> root_children;  // in the order :hierarchy lists them

    auto finish_bone = [&]() {
        BoneDraft& d = drafts.back();
        if (!d.has_name) r.fail("bone defined at line " + std::to_string(d.line) + " has no 'name'");
        if (!d.has_direction) r.fail("bone '" + d.bone.name + "' has no 'direction'");
        if (!d.has_length) r.fail("bone '" + d.bone.name + "' has no 'length'");
        if (limit_pairs > int(d.bone.dof.size()))
            r.fail("bone '" + d.bone.name + "' has " + std::to_string(limit_pairs) + " limits for " +
                   std::to_string(d.bone.dof.size()) + " dof");
        in_bone = in_limits = false;
    };

    while (r.next()) {
        const std::string_view head = r.tok[0];
        if (in_limits && head[0] == '(') {  // continuation of a limits list
            limit_pairs += parse_limits(r, 0);
            continue;
        }
        in_limits = false;
        size_t rest = 1;  // first token of the section's content on this line
        if (head[0] == ':') {
            if (in_bone) r.fail("bone '" + drafts.back().bone.name + "' is missing its 'end'");
            if (sec == Sec::Hierarchy && !hierarchy_done) r.fail(":hierarchy is missing its 'end'");
            std::string kw = lower(head);
            auto once = [&](bool& seen) {
                if (seen) r.fail("section " + kw + " appears twice");
                seen = true;
            };
            if (kw == ":units") { once(seen_units); sec = Sec::Units; }
            else if (kw == ":root") { once(seen_root); sec = Sec::Root; }
            else if (kw == ":bonedata") { once(seen_bonedata); sec = Sec::Bonedata; }
            else if (kw == ":hierarchy") { once(seen_hierarchy); sec = Sec::Hierarchy; }
            else { sec = Sec::Skip; }  // :version, :name, :documentation, :skin ...: not needed
            if (r.tok.size() == 1 || sec == Sec::Skip) continue;
        } else {
            rest = 0;
        }
        std::vector<std::string_view> t(r.tok.begin() + long(rest), r.tok.end());
        r.tok = t;  // from here on tok is this section's content
        const std::string key = lower(r.tok[0]);

        switch (sec) {
            case Sec::None:
                r.fail("expected a section keyword such as :units or :bonedata, got " + shown(r.tok[0]));
            case Sec::Skip:
                break;
            case Sec::Units: {
                if (r.tok.size() % 2 != 0) r.fail(":units entries are 'name value' pairs");
                for (size_t i = 0; i < r.tok.size(); i += 2) {
                    std::string k = lower(r.tok[i]);
                    if (k == "mass") {
                        parse_number(r, r.tok[i + 1], "mass");
                    } else if (k == "length") {
                        double v = parse_number(r, r.tok[i + 1], "length unit");
                        if (!(v > 0)) r.fail("the length unit must be positive, got " + shown(r.tok[i + 1]));
                        asf.length_unit = v;
                    } else if (k == "angle") {
                        std::string a = lower(r.tok[i + 1]);
                        if (a == "deg" || a == "degree" || a == "degrees") asf.degrees = true;
                        else if (a == "rad" || a == "radian" || a == "radians") asf.degrees = false;
                        else r.fail("angle unit must be deg or rad, got " + shown(r.tok[i + 1]));
                    } else {
                        r.fail("unknown :units entry " + shown(r.tok[i]));
                    }
                }
                break;
            }
            case Sec::Root: {
                if (key == "order") {
                    asf.root_order.clear();
                    for (size_t i = 1; i < r.tok.size(); ++i) {
                        std::string c = upper(r.tok[i]);
                        if (c != "TX" && c != "TY" && c != "TZ" && c != "RX" && c != "RY" && c != "RZ")
                            r.fail("root order channel must be one of TX TY TZ RX RY RZ, got " + shown(r.tok[i]));
                        for (const std::string& o : asf.root_order)
                            if (o == c) r.fail("root order lists " + c + " twice");
                        asf.root_order.push_back(c);
                    }
                } else if (key == "axis") {
                    expect_count(r, 2, "axis");
                    asf.root_axis = parse_axis_order(r, r.tok[1]);
                } else if (key == "position") {
                    expect_count(r, 4, "position");
                    asf.root_position = parse_vec3(r, 1, "root position");
                } else if (key == "orientation") {
                    expect_count(r, 4, "orientation");
                    asf.root_orientation = parse_vec3(r, 1, "root orientation");
                } else {
                    r.fail("unknown :root entry " + shown(r.tok[0]));
                }
                break;
            }
            case Sec::Bonedata: {
                if (!in_bone) {
                    if (key != "begin") r.fail("expected 'begin' of a bone, got " + shown(r.tok[0]));
                    expect_count(r, 1, "begin");
                    if (int(drafts.size()) >= limits().max_joints)
                        r.fail("more than " + std::to_string(limits().max_joints) + " bones (the limit, limits().max_joints)");
                    drafts.emplace_back();
                    drafts.back().line = r.line();
                    in_bone = true;
                    limit_pairs = 0;
                    break;
                }
                BoneDraft& d = drafts.back();
                if (key == "end") {
                    expect_count(r, 1, "end");
                    finish_bone();
                } else if (key == "id") {
                    expect_count(r, 2, "id");
                    d.bone.id = int(parse_integer(r, r.tok[1], "bone id"));
                } else if (key == "name") {
                    expect_count(r, 2, "name");
                    if (d.has_name) r.fail("bone has two names");
                    d.bone.name = std::string(r.tok[1]);
                    if (lower(d.bone.name) == "root") r.fail("a bone may not be called 'root'");
                    if (index.count(d.bone.name)) r.fail("bone " + shown(r.tok[1]) + " is defined twice");
                    index[d.bone.name] = int(drafts.size()) - 1;
                    d.has_name = true;
                } else if (key == "direction") {
                    expect_count(r, 4, "direction");
                    d.bone.direction = parse_vec3(r, 1, "direction");
                    // Unit length by definition; the files print 6 digits, so renormalise to make
                    // bone lengths exactly the ASF lengths.
                    if (double n = d.bone.direction.norm(); n > 0) d.bone.direction /= n;
                    d.has_direction = true;
                } else if (key == "length") {
                    expect_count(r, 2, "length");
                    d.bone.length = parse_number(r, r.tok[1], "length");
                    if (d.bone.length < 0) r.fail("bone length must not be negative");
                    d.has_length = true;
                } else if (key == "axis") {
                    if (r.tok.size() != 4 && r.tok.size() != 5)
                        r.fail("'axis' takes 3 angles and an order such as XYZ");
                    d.bone.axis_deg = parse_vec3(r, 1, "axis");
                    d.bone.axis_order = r.tok.size() == 5 ? parse_axis_order(r, r.tok[4]) : "XYZ";
                } else if (key == "dof") {
                    if (r.tok.size() < 2 || r.tok.size() > 8) r.fail("'dof' takes 1 to 7 names");
                    d.bone.dof.clear();
                    for (size_t i = 1; i < r.tok.size(); ++i) {
                        std::string n = lower(r.tok[i]);
                        if (!valid_dof(n)) r.fail("unknown dof " + shown(r.tok[i]) + " (rx ry rz tx ty tz l)");
                        for (const std::string& o : d.bone.dof)
                            if (o == n) r.fail("dof " + n + " listed twice");
                        d.bone.dof.push_back(n);
                    }
                } else if (key == "limits") {
                    limit_pairs += parse_limits(r, 1);
                    in_limits = true;
                } else if (key == "bodymass" || key == "cofmass") {
                    expect_count(r, 2, key);
                    parse_number(r, r.tok[1], key);
                } else if (key == "begin") {
                    r.fail("bone '" + d.bone.name + "' is missing its 'end'");
                } else {
                    r.fail("unknown bone entry " + shown(r.tok[0]));
                }
                break;
            }
            case Sec::Hierarchy: {
                if (hierarchy_done) r.fail("unexpected " + shown(r.tok[0]) + " after the end of :hierarchy");
                if (!hierarchy_begun) {
                    if (key != "begin") r.fail("expected 'begin' of :hierarchy, got " + shown(r.tok[0]));
                    expect_count(r, 1, "begin");
                    hierarchy_begun = true;
                    break;
                }
                if (key == "end" && r.tok.size() == 1) {
                    hierarchy_done = true;
                    break;
                }
                if (r.tok.size() < 2) r.fail("a :hierarchy line names a parent and its children, got only " + shown(r.tok[0]));
                int parent = -1;
                if (r.tok[0] != "root") {
                    auto it = index.find(std::string(r.tok[0]));
                    if (it == index.end()) r.fail(":hierarchy names unknown bone " + shown(r.tok[0]));
                    parent = it->second;
                }
                for (size_t i = 1; i < r.tok.size(); ++i) {
                    if (r.tok[i] == "root") r.fail("the root cannot be a child in :hierarchy");
                    auto it = index.find(std::string(r.tok[i]));
                    if (it == index.end()) r.fail(":hierarchy names unknown bone " + shown(r.tok[i]));
                    BoneDraft& c = drafts[it->second];
                    if (c.parent != -2) r.fail("bone " + shown(r.tok[i]) + " has two parents in :hierarchy");
                    c.parent = parent;
                    c.parent_line = r.line();
                    if (parent < 0) root_children.push_back(it->second);
                    else drafts[parent].children.push_back(it->second);
                }
                break;
            }
        }
    }
    // End of text: everything must be closed.
    if (in_bone) r.fail("unexpected end of file: bone '" + drafts.back().bone.name + "' is missing its 'end'");
    if (!seen_bonedata) r.fail("unexpected end of file: no :bonedata section");
    if (!seen_hierarchy) r.fail("unexpected end of file: no :hierarchy section");
    if (!hierarchy_done) r.fail("unexpected end of file: :hierarchy is missing its 'end'");

    // Order the bones parents-first: depth-first from the root, children in listed order.
    std::vector<int> order;
    std::vector<int> new_index(drafts.size(), -1);
    std::vector<int> stack(root_children.rbegin(), root_children.rend());
    while (!stack.empty()) {
        int b = stack.back();
        stack.pop_back();
        new_index[b] = int(order.size());
        order.push_back(b);
        for (auto it = drafts[b].children.rbegin(); it != drafts[b].children.rend(); ++it) stack.push_back(*it);
    }
    for (int i = 0; i < int(drafts.size()); ++i) {
        if (new_index[i] >= 0) continue;
        // Unreached: walk up its parents; either they end at a bone with no parent, or loop.
        int p = i;
        for (size_t steps = 0; steps <= drafts.size() && drafts[size_t(p)].parent >= 0; ++steps)
            p = drafts[size_t(p)].parent;
        const BoneDraft& d = drafts[size_t(p)];
        if (d.parent == -2)
            throw ParseError(name, d.line, "bone '" + d.bone.name + "' is not connected to the root in :hierarchy");
        throw ParseError(name, d.parent_line, "cycle in :hierarchy through bone '" + d.bone.name + "'");
    }
    const double to_deg = asf.degrees ? 1.0 : 180.0 / M_PI;
    asf.root_orientation *= to_deg;
    for (int b : order) {
        AsfBone bone = drafts[b].bone;
        bone.parent = drafts[b].parent < 0 ? -1 : new_index[drafts[b].parent];
        bone.axis_deg *= to_deg;
        asf.bones.push_back(std::move(bone));
    }
    return asf;
}

// ---- AMC -------------------------------------------------------------------------------------

namespace {

int axis_of(char c) { return c == 'X' || c == 'x' ? 0 : c == 'Y' || c == 'y' ? 1 : 2; }

// Frame from three angles listed in `order` (radians), the first letter applied first:
// "XYZ" -> Rz(a[2]) * Ry(a[1]) * Rx(a[0]).
Quat frame_rotation(const Vec3& angles, const std::string& order) {
    Quat q = Quat::Identity();
    for (int i = 0; i < 3; ++i) q = axis_rotation(axis_of(order[size_t(i)]), angles[i]) * q;
    return q;
}

// How one bone (or the root) reads its values: for each value, what it drives.
struct Reader {
    int joint = 0;                  // joint index in the Motion
    std::vector<int> what;          // 0..2 rotation x,y,z; 3..5 translation x,y,z; 6 length
    Quat C = Quat::Identity(), Cinv = Quat::Identity();
    Vec3 direction = Vec3::Zero();  // for 'l'
    std::vector<int> length_targets;  // joints whose offset grows with 'l' (children, end site)
};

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

}  // namespace

Motion parse_amc(std::string_view text, const AsfSkeleton& asf, const std::string& name, const AmcOptions& opt) {
    if (!(opt.fps > 0) || !std::isfinite(opt.fps)) throw InputError("AMC frame rate must be a positive number");
    if (!(opt.unit_scale >= 0) || !std::isfinite(opt.unit_scale))
        throw InputError("AMC unit scale must be a positive number (or 0 for the CMU convention)");
    if (!(asf.length_unit > 0) || !std::isfinite(asf.length_unit))
        throw InputError("ASF length unit must be a positive number");
    if (asf.bones.size() > size_t(limits().max_joints))
        throw InputError("ASF skeleton has " + std::to_string(asf.bones.size()) + " bones, more than the limit of " +
                         std::to_string(limits().max_joints) + " (limits().max_joints)");
    const double scale = opt.unit_scale > 0 ? opt.unit_scale : kMetresPerInch / asf.length_unit;

    Motion m;
    m.name = base_name(name);
    m.format = "asf/amc";
    m.fps = opt.fps;
    m.unit_scale = scale;
    char unit[64];
    if (opt.unit_scale > 0) std::snprintf(unit, sizeof unit, "%g m per unit", opt.unit_scale);
    else std::snprintf(unit, sizeof unit, "inch/%g", asf.length_unit);  // CMU: "inch/0.45"
    m.unit = unit;

    // Skeleton: root, then each bone (with an end site after each leaf).
    const int B = int(asf.bones.size());
    std::vector<int> child_count(size_t(B), 0);
    std::unordered_map<std::string, int> bone_index;
    for (int b = 0; b < B; ++b) {
        const AsfBone& bone = asf.bones[size_t(b)];
        if (bone.parent >= b || bone.parent < -1)
            throw InputError("ASF skeleton: bone '" + bone.name + "' does not come after its parent");
        if (bone.parent >= 0) ++child_count[size_t(bone.parent)];
        if (bone.name == "root" || !bone_index.emplace(bone.name, b).second)
            throw InputError("ASF skeleton: bone name '" + bone.name + "' is used twice");
        if (bone.axis_order.size() != 3) throw InputError("ASF skeleton: bad axis order of bone '" + bone.name + "'");
    }
    auto to_rad = [&](double v, bool deg) { return deg ? v * kDegToRad : v; };

    Reader root;
    root.joint = 0;
    Joint rj;
    rj.name = "root";
    for (const std::string& c : asf.root_order) {
        int code = dof_code(c);
        if (code < 0 || code == 6) throw InputError("ASF skeleton: bad root channel '" + c + "'");
        // root order lists translations as TX.. (code 3..5) and rotations as RX.. (0..2)
        root.what.push_back(code);
        rj.channels.push_back(channel_of(code));
    }
    if (asf.root_axis.size() != 3) throw InputError("ASF skeleton: bad root axis order");
    root.C = frame_rotation(asf.root_orientation * kDegToRad, asf.root_axis);
    root.Cinv = root.C.conjugate();
    m.skeleton.joints.push_back(rj);

    std::vector<Reader> readers(static_cast<size_t>(B));
    bool any_translation = false;
    for (int b = 0; b < B; ++b) {
        const AsfBone& bone = asf.bones[size_t(b)];
        Reader& rd = readers[size_t(b)];
        Joint j;
        j.name = bone.name;
        j.parent = bone.parent < 0 ? 0 : readers[size_t(bone.parent)].joint;
        if (bone.parent >= 0) {
            const AsfBone& p = asf.bones[size_t(bone.parent)];
            j.offset = p.direction * p.length * scale;
        }
        for (const std::string& d : bone.dof) {
            int code = dof_code(d);
            if (code < 0) throw InputError("ASF skeleton: bone '" + bone.name + "' has unknown dof '" + d + "'");
            rd.what.push_back(code);
            if (code < 6) j.channels.push_back(channel_of(code));
            if (code >= 3) any_translation = true;
        }
        rd.joint = m.skeleton.size();
        rd.C = frame_rotation(bone.axis_deg * kDegToRad, bone.axis_order);
        rd.Cinv = rd.C.conjugate();
        rd.direction = bone.direction;
        m.skeleton.joints.push_back(j);
        if (bone.parent >= 0) readers[size_t(bone.parent)].length_targets.push_back(rd.joint);
        if (child_count[size_t(b)] == 0) {
            Joint e;
            e.name = bone.name + "_end";
            e.parent = rd.joint;
            e.offset = bone.direction * bone.length * scale;
            e.end_site = true;
            rd.length_targets.push_back(m.skeleton.size());
            m.skeleton.joints.push_back(e);
        }
    }
    const int J = m.joints();

    // Frames.
    LineReader r(text, name);
    bool degrees = asf.degrees;
    bool in_frames = false;
    long frame_number = 0, frame_line = 0;
    std::vector<std::vector<double>> values(size_t(B) + 1);  // [0] root, [b+1] bone b
    std::vector<char> seen(size_t(B) + 1, 0);
    auto reader_of = [&](int k) -> const Reader& { return k == 0 ? root : readers[size_t(k - 1)]; };
    auto dof_count = [&](int k) { return reader_of(k).what.size(); };

    // Turn the values of one frame into the root position and per-joint rotations.
    auto finish_frame = [&]() {
        for (int k = 0; k <= B; ++k)
            if (!seen[size_t(k)] && dof_count(k) > 0)
                throw ParseError(name, frame_line, "frame " + std::to_string(frame_number) + " has no line for " +
                                                       (k == 0 ? std::string("the root") : "bone '" + asf.bones[size_t(k - 1)].name + "'"));
        if (int64_t(m.frames() + 1) * int64_t(J) > limits().max_poses)
            throw ParseError(name, frame_line, "motion too large: more than the limit of " +
                                                   std::to_string(limits().max_poses) +
                                                   " joint poses, frames x joints (limits().max_poses)");
        const size_t base = m.rotation.size();
        m.rotation.resize(base + size_t(J), Quat::Identity());
        if (any_translation) m.translation.resize(base + size_t(J), Vec3::Zero());
        Vec3 root_pos = asf.root_position * scale;
        for (int k = 0; k <= B; ++k) {
            const Reader& rd = reader_of(k);
            Quat M = Quat::Identity();
            Vec3 t = Vec3::Zero();
            double l = 0;
            bool has_t = false;
            for (size_t i = 0; i < rd.what.size(); ++i) {
                double v = values[size_t(k)][i];
                int w = rd.what[i];
                if (w < 3) M = axis_rotation(w, to_rad(v, degrees)) * M;  // listed first, applied first
                else if (w < 6) { t[w - 3] = v * scale; has_t = true; }
                else l += v * scale;
            }
            m.rotation[base + size_t(rd.joint)] = (rd.C * M * rd.Cinv).normalized();
            if (k == 0) {
                for (size_t i = 0; i < rd.what.size(); ++i)
                    if (rd.what[i] >= 3) root_pos[rd.what[i] - 3] = t[rd.what[i] - 3];
                continue;
            }
            if (has_t) m.translation[base + size_t(rd.joint)] += rd.C * t;  // along the bone's C frame
            if (l != 0)
                for (int c : rd.length_targets) m.translation[base + size_t(c)] += rd.direction * l;
        }
        m.root_position.push_back(root_pos);
        std::fill(seen.begin(), seen.end(), 0);
    };

    while (r.next()) {
        const std::string_view head = r.tok[0];
        if (head[0] == ':') {
            if (in_frames) r.fail("keyword " + shown(head) + " after the first frame");
            std::string kw = upper(head);
            if (kw == ":DEGREES") degrees = true;
            else if (kw == ":RADIANS") degrees = false;
            // :FULLY-SPECIFIED and others: nothing to do
            continue;
        }
        if (head[0] >= '0' && head[0] <= '9') {  // a frame number
            if (r.tok.size() != 1) r.fail("a frame number line holds only the number, got " + std::to_string(r.tok.size()) + " values");
            long n = parse_integer(r, head, "the frame number");
            if (in_frames) {
                finish_frame();
                if (n != frame_number + 1)
                    r.fail("frame number " + std::to_string(n) + " follows frame " + std::to_string(frame_number) +
                           " (frames must increase by 1)");
            }
            if (m.frames() >= limits().max_frames)
                r.fail("more than " + std::to_string(limits().max_frames) + " frames (the limit, limits().max_frames)");
            in_frames = true;
            frame_number = n;
            frame_line = r.line();
            continue;
        }
        if (!in_frames) r.fail("expected a frame number before bone values, got " + shown(head));
        int k;
        if (head == "root") {
            k = 0;
        } else {
            auto it = bone_index.find(std::string(head));
            if (it == bone_index.end()) r.fail("bone " + shown(head) + " is not in the ASF skeleton");
            k = it->second + 1;
        }
        if (seen[size_t(k)]) r.fail("bone " + shown(head) + " appears twice in frame " + std::to_string(frame_number));
        const size_t n = dof_count(k);
        if (r.tok.size() - 1 != n)
            r.fail("bone " + shown(head) + " has " + std::to_string(n) + " dof but " +
                   std::to_string(r.tok.size() - 1) + " values");
        std::vector<double>& v = values[size_t(k)];
        v.resize(n);
        for (size_t i = 0; i < n; ++i) v[i] = parse_number(r, r.tok[i + 1], "bone '" + std::string(head) + "'");
        seen[size_t(k)] = 1;
    }
    if (!in_frames) r.fail("unexpected end of file: no frames");
    finish_frame();
    return m;
}

Motion load_asf_amc(const std::string& asf_path, const std::string& amc_path, const AmcOptions& opt) {
    AsfSkeleton asf = parse_asf(read_file(asf_path), asf_path);
    return parse_amc(read_file(amc_path), asf, amc_path, opt);
}

}  // namespace mograph
