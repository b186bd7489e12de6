// Acclaim ASF skeleton reader (asf_amc.hpp): sections :units, :root, :bonedata, :hierarchy (others
// are skipped), read line by line through text_scan.hpp; the bones come out parents first.
#include <cmath>
#include <unordered_map>

#include "mograph/asf_amc.hpp"
#include "mograph/error.hpp"
#include "mograph/file_io.hpp"
#include "mograph/limits.hpp"
#include "text_scan.hpp"

namespace mograph {
namespace {

using scan::lower;
using scan::shown;
using scan::upper;

// The dof names a bone may list.
bool valid_dof(const std::string& d) {
    return d == "rx" || d == "ry" || d == "rz" || d == "tx" || d == "ty" || d == "tz" || d == "l";
}

struct BoneDraft {
    AsfBone bone;
    long line = 0;          // line of its 'begin'
    bool has_direction = false, has_length = false, has_name = false;
    int parent = -2;        // -2: none yet, -1: root, else index into drafts
    long parent_line = 0;   // hierarchy line that gave the parent
    std::vector<int> children;
};

class AsfParser {
public:
    AsfParser(std::string_view text, const std::string& name) : name_(name), r_(text, name_) {}
    AsfSkeleton parse();

private:
    enum class Sec { None, Units, Skip, Root, Bonedata, Hierarchy };

    bool section_keyword();
    void units_line();
    void root_line(const std::string& key);
    void root_order();
    void bonedata_line(const std::string& key);
    void begin_bone();
    void finish_bone();
    void bone_entry(const std::string& key, BoneDraft& d);
    void bone_name(BoneDraft& d);
    void bone_dof(BoneDraft& d);
    void hierarchy_line(const std::string& key);
    int hierarchy_bone(std::string_view t) const;
    void check_complete() const;
    std::vector<int> parents_first(std::vector<int>& new_index) const;
    AsfSkeleton assemble(const std::vector<int>& order, const std::vector<int>& new_index);

    Vec3 vec3(size_t first, std::string_view what) const;
    void expect_count(size_t n, std::string_view what) const;
    std::string axis_order(std::string_view t) const;
    int limit_pairs(size_t first) const;

    std::string name_;
    scan::TokenLines r_;  // reports errors under name_
    AsfSkeleton asf_;
    Sec sec_ = Sec::None;
    bool seen_units_ = false, seen_root_ = false, seen_bonedata_ = false, seen_hierarchy_ = false;
    bool hierarchy_begun_ = false, hierarchy_done_ = false;
    bool in_bone_ = false, in_limits_ = false;
    int limit_pairs_ = 0;
    std::vector<BoneDraft> drafts_;
    std::unordered_map<std::string, int> index_;  // bone name -> draft index
    std::vector<int> root_children_;              // in the order :hierarchy lists them
};

// ---- tokens of the current line ------------------------------------------------------------

Vec3 AsfParser::vec3(size_t first, std::string_view what) const {
    const auto& tok = r_.tok;
    if (tok.size() < first + 3) r_.fail(std::string(what) + " needs 3 numbers, got " + std::to_string(tok.size() - first));
    return Vec3(r_.number(tok[first], what), r_.number(tok[first + 1], what), r_.number(tok[first + 2], what));
}

void AsfParser::expect_count(size_t n, std::string_view what) const {
    if (r_.tok.size() != n)
        r_.fail("'" + std::string(what) + "' takes " + std::to_string(n - 1) + " value(s), got " +
                std::to_string(r_.tok.size() - 1));
}

// "XYZ", "zyx", ...: a permutation of the three axes.
std::string AsfParser::axis_order(std::string_view t) const {
    std::string s = upper(t);
    if (s.size() != 3 || s.find('X') == std::string::npos || s.find('Y') == std::string::npos ||
        s.find('Z') == std::string::npos)
        r_.fail("axis order must be a permutation of XYZ, got " + shown(t));
    return s;
}

// Limits "(-160.0 20.0) (-70 70)" may be split across lines and around the parentheses; checks
// that each pair is two numbers (inf allowed) and returns how many pairs there were.
int AsfParser::limit_pairs(size_t first) const {
    std::string flat;
    for (size_t i = first; i < r_.tok.size(); ++i) {
        for (char c : r_.tok[i]) {
            if (c == '(' || c == ')') { flat += ' '; flat += c; flat += ' '; }
            else flat += c;
        }
        flat += ' ';
    }
    std::vector<std::string_view> parts;
    scan::split(flat, parts);
    int pairs = 0;
    for (size_t k = 0; k < parts.size(); k += 4) {
        if (k + 3 >= parts.size() || parts[k] != "(" || parts[k + 3] != ")") r_.fail("limits must be pairs like (-10.0 170.0)");
        r_.number(parts[k + 1], "a limit", true);
        r_.number(parts[k + 2], "a limit", true);
        ++pairs;
    }
    return pairs;
}

// ---- sections ------------------------------------------------------------------------------

// A ':' line: opens its section. True when the line holds nothing more to read.
bool AsfParser::section_keyword() {
    if (in_bone_) r_.fail("bone '" + drafts_.back().bone.name + "' is missing its 'end'");
    if (sec_ == Sec::Hierarchy && !hierarchy_done_) r_.fail(":hierarchy is missing its 'end'");
    const std::string kw = lower(r_.tok[0]);
    auto once = [&](bool& seen, Sec s) {
        if (seen) r_.fail("section " + kw + " appears twice");
        seen = true;
        sec_ = s;
    };
    if (kw == ":units") once(seen_units_, Sec::Units);
    else if (kw == ":root") once(seen_root_, Sec::Root);
    else if (kw == ":bonedata") once(seen_bonedata_, Sec::Bonedata);
    else if (kw == ":hierarchy") once(seen_hierarchy_, Sec::Hierarchy);
    else sec_ = Sec::Skip;  // :version, :name, :documentation, :skin ...: not needed
    return r_.tok.size() == 1 || sec_ == Sec::Skip;
}

void AsfParser::units_line() {
    const auto& tok = r_.tok;
    if (tok.size() % 2 != 0) r_.fail(":units entries are 'name value' pairs");
    for (size_t i = 0; i < tok.size(); i += 2) {
        const std::string k = lower(tok[i]);
        if (k == "mass") {
            r_.number(tok[i + 1], "mass");
        } else if (k == "length") {
            double v = r_.number(tok[i + 1], "length unit");
            if (!(v > 0)) r_.fail("the length unit must be positive, got " + shown(tok[i + 1]));
            asf_.length_unit = v;
        } else if (k == "angle") {
            const std::string a = lower(tok[i + 1]);
            if (a == "deg" || a == "degree" || a == "degrees") asf_.degrees = true;
            else if (a == "rad" || a == "radian" || a == "radians") asf_.degrees = false;
            else r_.fail("angle unit must be deg or rad, got " + shown(tok[i + 1]));
        } else {
            r_.fail("unknown :units entry " + shown(tok[i]));
        }
    }
}

void AsfParser::root_order() {
    asf_.root_order.clear();
    for (size_t i = 1; i < r_.tok.size(); ++i) {
        const std::string c = upper(r_.tok[i]);
        if (c != "TX" && c != "TY" && c != "TZ" && c != "RX" && c != "RY" && c != "RZ")
            r_.fail("root order channel must be one of TX TY TZ RX RY RZ, got " + shown(r_.tok[i]));
        for (const std::string& o : asf_.root_order)
            if (o == c) r_.fail("root order lists " + c + " twice");
        asf_.root_order.push_back(c);
    }
}

void AsfParser::root_line(const std::string& key) {
    if (key == "order") {
        root_order();
    } else if (key == "axis") {
        expect_count(2, "axis");
        asf_.root_axis = axis_order(r_.tok[1]);
    } else if (key == "position") {
        expect_count(4, "position");
        asf_.root_position = vec3(1, "root position");
    } else if (key == "orientation") {
        expect_count(4, "orientation");
        asf_.root_orientation = vec3(1, "root orientation");
    } else {
        r_.fail("unknown :root entry " + shown(r_.tok[0]));
    }
}

// ---- :bonedata -----------------------------------------------------------------------------

void AsfParser::begin_bone() {
    if (lower(r_.tok[0]) != "begin") r_.fail("expected 'begin' of a bone, got " + shown(r_.tok[0]));
    expect_count(1, "begin");
    if (int(drafts_.size()) >= limits().max_joints)
        r_.fail("more than " + std::to_string(limits().max_joints) + " bones (the limit, limits().max_joints)");
    drafts_.emplace_back();
    drafts_.back().line = r_.line();
    in_bone_ = true;
    limit_pairs_ = 0;
}

void AsfParser::finish_bone() {
    const BoneDraft& d = drafts_.back();
    if (!d.has_name) r_.fail("bone defined at line " + std::to_string(d.line) + " has no 'name'");
    if (!d.has_direction) r_.fail("bone '" + d.bone.name + "' has no 'direction'");
    if (!d.has_length) r_.fail("bone '" + d.bone.name + "' has no 'length'");
    if (limit_pairs_ > int(d.bone.dof.size()))
        r_.fail("bone '" + d.bone.name + "' has " + std::to_string(limit_pairs_) + " limits for " +
                std::to_string(d.bone.dof.size()) + " dof");
    in_bone_ = in_limits_ = false;
}

void AsfParser::bone_name(BoneDraft& d) {
    expect_count(2, "name");
    if (d.has_name) r_.fail("bone has two names");
    d.bone.name = std::string(r_.tok[1]);
    if (lower(d.bone.name) == "root") r_.fail("a bone may not be called 'root'");
    if (index_.count(d.bone.name)) r_.fail("bone " + shown(r_.tok[1]) + " is defined twice");
    index_[d.bone.name] = int(drafts_.size()) - 1;
    d.has_name = true;
}

void AsfParser::bone_dof(BoneDraft& d) {
    if (r_.tok.size() < 2 || r_.tok.size() > 8) r_.fail("'dof' takes 1 to 7 names");
    d.bone.dof.clear();
    for (size_t i = 1; i < r_.tok.size(); ++i) {
        std::string n = lower(r_.tok[i]);
        if (!valid_dof(n)) r_.fail("unknown dof " + shown(r_.tok[i]) + " (rx ry rz tx ty tz l)");
        for (const std::string& o : d.bone.dof)
            if (o == n) r_.fail("dof " + n + " listed twice");
        d.bone.dof.push_back(n);
    }
}

void AsfParser::bone_entry(const std::string& key, BoneDraft& d) {
    if (key == "id") {
        expect_count(2, "id");
        d.bone.id = int(r_.integer(r_.tok[1], "bone id"));
    } else if (key == "name") {
        bone_name(d);
    } else if (key == "direction") {
        expect_count(4, "direction");
        d.bone.direction = vec3(1, "direction");
        // Unit length by definition; the files print 6 digits, so renormalise to make bone
        // lengths exactly the ASF lengths.
        if (double n = d.bone.direction.norm(); n > 0) d.bone.direction /= n;
        d.has_direction = true;
    } else if (key == "length") {
        expect_count(2, "length");
        d.bone.length = r_.number(r_.tok[1], "length");
        if (d.bone.length < 0) r_.fail("bone length must not be negative");
        d.has_length = true;
    } else if (key == "axis") {
        if (r_.tok.size() != 4 && r_.tok.size() != 5) r_.fail("'axis' takes 3 angles and an order such as XYZ");
        d.bone.axis_deg = vec3(1, "axis");
        d.bone.axis_order = r_.tok.size() == 5 ? axis_order(r_.tok[4]) : "XYZ";
    } else if (key == "dof") {
        bone_dof(d);
    } else if (key == "limits") {
        limit_pairs_ += limit_pairs(1);
        in_limits_ = true;
    } else if (key == "bodymass" || key == "cofmass") {
        expect_count(2, key);
        r_.number(r_.tok[1], key);
    } else if (key == "begin") {
        r_.fail("bone '" + d.bone.name + "' is missing its 'end'");
    } else {
        r_.fail("unknown bone entry " + shown(r_.tok[0]));
    }
}

void AsfParser::bonedata_line(const std::string& key) {
    if (!in_bone_) return begin_bone();
    if (key == "end") {
        expect_count(1, "end");
        return finish_bone();
    }
    bone_entry(key, drafts_.back());
}

// ---- :hierarchy ----------------------------------------------------------------------------

int AsfParser::hierarchy_bone(std::string_view t) const {
    auto it = index_.find(std::string(t));
    if (it == index_.end()) r_.fail(":hierarchy names unknown bone " + shown(t));
    return it->second;
}

void AsfParser::hierarchy_line(const std::string& key) {
    const auto& tok = r_.tok;
    if (hierarchy_done_) r_.fail("unexpected " + shown(tok[0]) + " after the end of :hierarchy");
    if (!hierarchy_begun_) {
        if (key != "begin") r_.fail("expected 'begin' of :hierarchy, got " + shown(tok[0]));
        expect_count(1, "begin");
        hierarchy_begun_ = true;
        return;
    }
    if (key == "end" && tok.size() == 1) {
        hierarchy_done_ = true;
        return;
    }
    if (tok.size() < 2) r_.fail("a :hierarchy line names a parent and its children, got only " + shown(tok[0]));
    const int parent = tok[0] == "root" ? -1 : hierarchy_bone(tok[0]);
    for (size_t i = 1; i < tok.size(); ++i) {
        if (tok[i] == "root") r_.fail("the root cannot be a child in :hierarchy");
        const int child = hierarchy_bone(tok[i]);
        BoneDraft& c = drafts_[size_t(child)];
        if (c.parent != -2) r_.fail("bone " + shown(tok[i]) + " has two parents in :hierarchy");
        c.parent = parent;
        c.parent_line = r_.line();
        if (parent < 0) root_children_.push_back(child);
        else drafts_[size_t(parent)].children.push_back(child);
    }
}

// End of text: everything must be closed.
void AsfParser::check_complete() const {
    if (in_bone_) r_.fail("unexpected end of file: bone '" + drafts_.back().bone.name + "' is missing its 'end'");
    if (!seen_bonedata_) r_.fail("unexpected end of file: no :bonedata section");
    if (!seen_hierarchy_) r_.fail("unexpected end of file: no :hierarchy section");
    if (!hierarchy_done_) r_.fail("unexpected end of file: :hierarchy is missing its 'end'");
}

// The bones parents-first: depth-first from the root, children in listed order. A bone the walk
// does not reach is either not connected or on a cycle; both are errors at their line.
std::vector<int> AsfParser::parents_first(std::vector<int>& new_index) const {
    std::vector<int> order;
    new_index.assign(drafts_.size(), -1);
    std::vector<int> stack(root_children_.rbegin(), root_children_.rend());
    while (!stack.empty()) {
        int b = stack.back();
        stack.pop_back();
        new_index[size_t(b)] = int(order.size());
        order.push_back(b);
        const std::vector<int>& kids = drafts_[size_t(b)].children;
        stack.insert(stack.end(), kids.rbegin(), kids.rend());
    }
    for (size_t i = 0; i < drafts_.size(); ++i) {
        if (new_index[i] >= 0) continue;
        // Unreached: walk up its parents; either they end at a bone with no parent, or loop.
        size_t p = i;
        for (size_t steps = 0; steps <= drafts_.size() && drafts_[p].parent >= 0; ++steps) p = size_t(drafts_[p].parent);
        const BoneDraft& d = drafts_[p];
        if (d.parent == -2)
            throw ParseError(name_, d.line, "bone '" + d.bone.name + "' is not connected to the root in :hierarchy");
        throw ParseError(name_, d.parent_line, "cycle in :hierarchy through bone '" + d.bone.name + "'");
    }
    return order;
}

AsfSkeleton AsfParser::assemble(const std::vector<int>& order, const std::vector<int>& new_index) {
    const double to_deg = asf_.degrees ? 1.0 : 180.0 / M_PI;
    asf_.root_orientation *= to_deg;
    for (int b : order) {
        const BoneDraft& d = drafts_[size_t(b)];
        AsfBone bone = d.bone;
        bone.parent = d.parent < 0 ? -1 : new_index[size_t(d.parent)];
        bone.axis_deg *= to_deg;
        asf_.bones.push_back(std::move(bone));
    }
    return std::move(asf_);
}

AsfSkeleton AsfParser::parse() {
    asf_.name = base_name(name_);
    while (r_.next()) {
        if (in_limits_ && r_.tok[0][0] == '(') {  // continuation of a limits list
            limit_pairs_ += limit_pairs(0);
            continue;
        }
        in_limits_ = false;
        if (r_.tok[0][0] == ':') {
            if (section_keyword()) continue;
            r_.tok.erase(r_.tok.begin());  // from here on tok is this section's content
        }
        const std::string key = lower(r_.tok[0]);
        switch (sec_) {
            case Sec::None: r_.fail("expected a section keyword such as :units or :bonedata, got " + shown(r_.tok[0]));
            case Sec::Skip: break;
            case Sec::Units: units_line(); break;
            case Sec::Root: root_line(key); break;
            case Sec::Bonedata: bonedata_line(key); break;
            case Sec::Hierarchy: hierarchy_line(key); break;
        }
    }
    check_complete();
    std::vector<int> new_index;
    const std::vector<int> order = parents_first(new_index);
    return assemble(order, new_index);
}

}  // namespace

AsfSkeleton parse_asf(std::string_view text, const std::string& name) { return AsfParser(text, name).parse(); }

}  // namespace mograph
