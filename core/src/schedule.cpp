#include "mograph/schedule.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "mograph/error.hpp"
#include "mograph/limits.hpp"
#include "text_scan.hpp"

namespace mograph {

namespace {

constexpr double kTwoPi = 2.0 * det::kPi;


bool same_angle(double a, double b) {
    double d = std::fabs(a - b);
    return d < 1e-9 || std::fabs(d - kTwoPi) < 1e-9;
}

// Without the blanks around it (text_scan.hpp); `lead` gets how many were cut at the front.
std::string trim(std::string_view s, size_t& lead) {
    const std::string_view t = scan::trim(s);
    lead = t.empty() ? s.size() : size_t(t.data() - s.data());
    return std::string(t);
}

// Strict number: the whole token is a finite number of text_scan.hpp's grammar.
bool parse_number(const std::string& t, double& out) { return scan::parse_number(t, out) == scan::Number::Ok; }

[[noreturn]] void fail(const std::string& text, size_t pos, int segment, const std::string& token,
                       const std::string& why) {
    throw InputError("schedule \"" + text + "\": at character " + std::to_string(pos + 1) + " (segment " +
                     std::to_string(segment) + ", '" + token + "'): " + why);
}

std::string brief(double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.15g", v);
    return b;
}

enum class Kind { Training, Replay };

// Reads "COUNT:DIRECTION,..." one segment at a time; every error names the character position,
// the segment and its text.
class ScheduleParser {
public:
    ScheduleParser(const std::string& text, Kind kind) : text_(text), kind_(kind) {}

    Schedule parse() {
        size_t lead0;
        if (trim(text_, lead0).empty()) throw InputError("schedule is empty: expected e.g. \"2500:+x,2500:+z\"");
        size_t start = 0;
        while (start <= text_.size()) {
            size_t comma = text_.find(',', start);
            if (comma == std::string::npos) comma = text_.size();
            ++segment_;
            if (segment_ > limits().max_schedule_segments)
                fail(text_, start, segment_, "", "more than the limit of " + std::to_string(limits().max_schedule_segments) +
                                                     " segments (limits().max_schedule_segments)");
            size_t lead;
            tok_ = trim(std::string_view(text_).substr(start, comma - start), lead);
            pos_ = start + lead;
            s_.segments.push_back(segment());
            start = comma + 1;
        }
        return s_;
    }

private:
    [[noreturn]] void fail_here(const std::string& why) const { fail(text_, pos_, segment_, tok_, why); }

    SegmentUnit unit(bool seconds) {
        if (kind_ == Kind::Training) {
            if (seconds) fail_here("training schedules count episodes, not seconds");
            return SegmentUnit::Episodes;
        }
        SegmentUnit u = seconds ? SegmentUnit::Seconds : SegmentUnit::Steps;
        if (have_unit_ && u != replay_unit_) fail_here("mixes steps and seconds; use one unit for the whole schedule");
        have_unit_ = true;
        replay_unit_ = u;
        return u;
    }

    void check_amount(const ScheduleSegment& seg, double amount, const std::string& count) const {
        if (!(amount > 0)) {
            const char* what = seg.unit == SegmentUnit::Episodes ? "episodes" : seg.unit == SegmentUnit::Steps ? "steps" : "seconds";
            fail_here(std::string("zero or negative ") + what + "; each segment needs a positive count");
        }
        // limits().max_schedule_count: far beyond any run; keeps sums and casts finite.
        if (amount > limits().max_schedule_count)
            fail_here("count is more than the limit of " + brief(limits().max_schedule_count) + " (limits().max_schedule_count)");
        if (seg.unit != SegmentUnit::Seconds && amount != std::floor(amount))
            fail_here("'" + count + "' must be a whole number");
    }

    ScheduleSegment segment() {
        if (tok_.empty()) fail_here("empty segment (two commas or a trailing comma?)");
        const size_t colon = tok_.find(':');
        if (colon == std::string::npos) fail_here("expected COUNT:DIRECTION, e.g. 2500:+x");
        size_t l1, l2;
        std::string count = trim(std::string_view(tok_).substr(0, colon), l1);
        const std::string dir = trim(std::string_view(tok_).substr(colon + 1), l2);
        ScheduleSegment seg;
        const bool seconds = !count.empty() && count.back() == 's';
        if (seconds) count.pop_back();
        double amount;
        if (!parse_number(count, amount)) fail_here("'" + count + "' is not a number");
        seg.unit = unit(seconds);
        check_amount(seg, amount, count);
        seg.amount = amount;
        try {
            seg.angle = parse_direction(dir);
        } catch (const InputError& e) {
            fail(text_, pos_ + colon + 1, segment_, tok_, e.what());
        }
        seg.label = direction_label(seg.angle);
        episodes_ += seg.unit == SegmentUnit::Episodes ? amount : 0;
        if (episodes_ > double(limits().max_episodes))
            fail_here("the schedule has " + brief(episodes_) + " episodes, more than the limit of " +
                      std::to_string(limits().max_episodes) + " (limits().max_episodes)");
        return seg;
    }

    const std::string& text_;
    const Kind kind_;
    Schedule s_;
    int segment_ = 0;
    std::string tok_;  // the segment being read, trimmed
    size_t pos_ = 0;   // its position in text_
    bool have_unit_ = false;
    SegmentUnit replay_unit_ = SegmentUnit::Steps;
    double episodes_ = 0;  // running total, checked against limits().max_episodes
};

Schedule parse(const std::string& text, Kind kind) { return ScheduleParser(text, kind).parse(); }

}  // namespace

double parse_direction(const std::string& token) {
    std::string t = token;
    if (t == "+x" || t == "x") return 0.0;
    if (t == "+z" || t == "z") return det::kHalfPi;
    if (t == "-x") return det::kPi;
    if (t == "-z") return 3.0 * det::kHalfPi;
    auto ends = [&](const char* suf) {
        size_t n = std::string(suf).size();
        return t.size() > n && t.compare(t.size() - n, n, suf) == 0;
    };
    double v;
    if (ends("deg")) {
        std::string num = t.substr(0, t.size() - 3);
        if (!parse_number(num, v)) throw InputError("'" + token + "' is not an angle in degrees");
        double q = v / 90.0;
        if (q == std::floor(q) && std::fabs(q) < 1e6) return det::wrap_two_pi(std::fmod(q, 4.0) * det::kHalfPi);
        return det::wrap_two_pi(v * (det::kPi / 180.0));
    }
    if (ends("rad")) {
        std::string num = t.substr(0, t.size() - 3);
        if (!parse_number(num, v)) throw InputError("'" + token + "' is not an angle in radians");
        return det::wrap_two_pi(v);
    }
    throw InputError("unknown direction '" + token + "': use +x, -x, +z, -z, an angle like 30deg, or 0.5rad");
}

std::string direction_label(double angle) {
    angle = det::wrap_two_pi(angle);
    const char* axes[] = {"+x", "+z", "-x", "-z"};
    for (int k = 0; k < 4; ++k)
        if (same_angle(angle, k * det::kHalfPi)) return axes[k];
    char b[32];
    std::snprintf(b, sizeof b, "%.10gdeg", angle * (180.0 / det::kPi));
    return b;
}

std::vector<double> Schedule::directions() const {
    std::vector<double> d;
    for (const auto& s : segments) {
        bool seen = false;
        for (double a : d) seen = seen || same_angle(a, s.angle);
        if (!seen) d.push_back(s.angle);
    }
    return d;
}

int Schedule::direction_index(double angle) const {
    auto d = directions();
    for (size_t i = 0; i < d.size(); ++i)
        if (same_angle(d[i], det::wrap_two_pi(angle))) return int(i);
    return -1;
}

double Schedule::total() const {
    double t = 0;
    for (const auto& s : segments) t += s.amount;
    return t;
}

int Schedule::segment_of_episode(long e) const {
    double acc = 0;
    for (size_t i = 0; i < segments.size(); ++i) {
        acc += segments[i].amount;
        if (double(e) < acc) return int(i);
    }
    return segments.empty() ? -1 : int(segments.size()) - 1;
}

std::string Schedule::text() const {
    std::string t;
    for (const auto& s : segments) {
        if (!t.empty()) t += ',';
        char b[48];
        std::snprintf(b, sizeof b, "%.10g", s.amount);
        t += b;
        if (s.unit == SegmentUnit::Seconds) t += 's';
        t += ':' + s.label;
    }
    return t;
}

Schedule parse_training_schedule(const std::string& text) {
    for (const auto& p : preset_names())
        if (text == p) return training_preset(p);
    return parse(text, Kind::Training);
}

Schedule parse_replay_schedule(const std::string& text) { return parse(text, Kind::Replay); }

std::vector<std::string> preset_names() { return {"exp1", "exp2-1", "exp2-2"}; }

Schedule training_preset(const std::string& name) {
    if (name == "exp1") return parse("10000:+x", Kind::Training);
    if (name == "exp2-1")
        return parse("1250:+x,1250:+z,1250:-x,1250:-z,1250:-x,1250:+z,1250:+x,1250:-z", Kind::Training);
    if (name == "exp2-2") return parse("2500:+x,2500:+z,2500:-x,2500:-z", Kind::Training);
    std::string list;
    for (const auto& p : preset_names()) list += (list.empty() ? "" : ", ") + p;
    throw InputError("unknown preset '" + name + "': the presets are " + list);
}

Schedule scaled_to(const Schedule& s, long total_episodes) {
    if (total_episodes <= 0) throw InputError("episodes must be positive, got " + std::to_string(total_episodes));
    if (s.segments.empty()) throw InputError("schedule has no segments");
    double old_total = s.total();
    Schedule out = s;
    // Largest-remainder rounding of the proportional shares, so the counts sum exactly.
    long assigned = 0;
    double acc = 0;
    for (auto& seg : out.segments) {
        acc += seg.amount;
        long upto = long(std::floor(acc / old_total * double(total_episodes) + 0.5));
        long n = upto - assigned;
        if (n < 1) n = 1;
        seg.amount = double(n);
        assigned += n;
    }
    return out;
}

}  // namespace mograph
