#include "mograph/schedule.hpp"

#include <cmath>
#include <cstdio>
#include <cctype>
#include <cstdlib>

#include "mograph/error.hpp"
#include "mograph/limits.hpp"

namespace mograph {

namespace {

constexpr double kTwoPi = 2.0 * det::kPi;


bool same_angle(double a, double b) {
    double d = std::fabs(a - b);
    return d < 1e-9 || std::fabs(d - kTwoPi) < 1e-9;
}

std::string trim(const std::string& s, size_t& lead) {
    size_t b = 0, e = s.size();
    while (b < e && (s[b] == ' ' || s[b] == '\t')) ++b;
    while (e > b && (s[e - 1] == ' ' || s[e - 1] == '\t')) --e;
    lead = b;
    return s.substr(b, e - b);
}

// Strict number: the whole token must be a finite decimal number.
bool parse_number(const std::string& t, double& out) {
    if (t.empty()) return false;
    for (char c : t)
        if (!(std::isdigit((unsigned char)c) || c == '.' || c == '-' || c == '+' || c == 'e' || c == 'E'))
            return false;
    char* end = nullptr;
    out = std::strtod(t.c_str(), &end);
    return end == t.c_str() + t.size() && std::isfinite(out);
}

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

Schedule parse(const std::string& text, Kind kind) {
    Schedule s;
    size_t lead0;
    if (trim(text, lead0).empty()) throw InputError("schedule is empty: expected e.g. \"2500:+x,2500:+z\"");
    size_t start = 0;
    int segment = 0;
    bool have_unit = false;
    SegmentUnit replay_unit = SegmentUnit::Steps;
    double episodes = 0;  // running total, checked against limits().max_episodes
    while (start <= text.size()) {
        size_t comma = text.find(',', start);
        if (comma == std::string::npos) comma = text.size();
        ++segment;
        if (segment > limits().max_schedule_segments)
            fail(text, start, segment, "", "more than the limit of " + std::to_string(limits().max_schedule_segments) +
                                               " segments (limits().max_schedule_segments)");
        size_t lead;
        std::string tok = trim(text.substr(start, comma - start), lead);
        size_t pos = start + lead;
        if (tok.empty()) fail(text, pos, segment, tok, "empty segment (two commas or a trailing comma?)");
        size_t colon = tok.find(':');
        if (colon == std::string::npos)
            fail(text, pos, segment, tok, "expected COUNT:DIRECTION, e.g. 2500:+x");
        size_t l1, l2;
        std::string count = trim(tok.substr(0, colon), l1);
        std::string dir = trim(tok.substr(colon + 1), l2);
        ScheduleSegment seg;
        bool seconds = !count.empty() && count.back() == 's';
        if (seconds) count.pop_back();
        double amount;
        if (!parse_number(count, amount)) fail(text, pos, segment, tok, "'" + count + "' is not a number");
        if (kind == Kind::Training) {
            if (seconds) fail(text, pos, segment, tok, "training schedules count episodes, not seconds");
            seg.unit = SegmentUnit::Episodes;
        } else {
            SegmentUnit u = seconds ? SegmentUnit::Seconds : SegmentUnit::Steps;
            if (have_unit && u != replay_unit)
                fail(text, pos, segment, tok, "mixes steps and seconds; use one unit for the whole schedule");
            have_unit = true;
            replay_unit = u;
            seg.unit = u;
        }
        if (!(amount > 0)) {
            const char* what = seg.unit == SegmentUnit::Episodes ? "episodes" : seg.unit == SegmentUnit::Steps ? "steps" : "seconds";
            fail(text, pos, segment, tok, std::string("zero or negative ") + what + "; each segment needs a positive count");
        }
        // limits().max_schedule_count: far beyond any run; keeps sums and casts finite.
        if (amount > limits().max_schedule_count)
            fail(text, pos, segment, tok, "count is more than the limit of " + brief(limits().max_schedule_count) +
                                              " (limits().max_schedule_count)");
        if (seg.unit != SegmentUnit::Seconds && amount != std::floor(amount))
            fail(text, pos, segment, tok, "'" + count + "' must be a whole number");
        seg.amount = amount;
        try {
            seg.angle = parse_direction(dir);
        } catch (const InputError& e) {
            fail(text, pos + colon + 1, segment, tok, e.what());
        }
        seg.label = direction_label(seg.angle);
        s.segments.push_back(seg);
        episodes += seg.unit == SegmentUnit::Episodes ? amount : 0;
        if (episodes > double(limits().max_episodes))
            fail(text, pos, segment, tok, "the schedule has " + brief(episodes) + " episodes, more than the limit of " +
                                              std::to_string(limits().max_episodes) + " (limits().max_episodes)");
        start = comma + 1;
    }
    return s;
}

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
